/*=========================================================================
 *
 *  Copyright LightFieldDRR contributors
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/
#ifndef itkLightSlabGeometry_h
#define itkLightSlabGeometry_h

#include "LightFieldDRRExport.h"
#include "itkCTRegion.h"
#include "itkImageBase.h"
#include "itkProjectionGeometry.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace itk
{
/** \class LightSlabGeometry
 * \brief The two planes of a light slab (Levoy and Hanrahan's two-plane parameterisation) in CT coordinates.
 *
 * A ray is identified by its crossing \f$(u, v)\f$ with the focal plane and \f$(s, t)\f$ with the virtual
 * image plane. Both planes are normal to the nominal beam axis \f$\mathbf{n}\f$ (source to detector centre)
 * and share the in-plane axes \f$\mathbf{e}_1\f$ (the detector's u made orthogonal to \f$\mathbf{n}\f$) and
 * \f$\mathbf{e}_2 = \mathbf{n}\times\mathbf{e}_1\f$:
 * - the focal plane passes through the nominal source; sample (a, b) is at
 *   \f$S + (u_0 + a\,\Delta u)\mathbf{e}_1 + (v_0 + b\,\Delta v)\mathbf{e}_2\f$;
 * - the virtual image plane lies at distance \f$L\f$ along \f$\mathbf{n}\f$, by default through the
 *   isocenter: sample (c, d) is at \f$S + L\mathbf{n} + (s_0 + c\,\Delta s)\mathbf{e}_1 + (t_0 + d\,\Delta
 * t)\mathbf{e}_2\f$;
 * - the effective image plane is the plane beyond the CT where the slab's rays end (informative: rays are
 *   integrated until they leave the CT).
 *
 * Fit() sizes both planes so that every ray of every DRR of the ProjectionGeometry, for every pose in the
 * range \f$\pm\varepsilon\f$, crosses them inside the sampled rectangles: it moves the source and the four
 * detector corners by the inverse of many poses (the 64 corners of the pose box, its 12 axis extremes and
 * 512 seeded random poses), intersects those rays with both planes, and pads the bounds by 5 % (at least
 * 1 mm). Why the virtual plane goes through the isocenter: for a fixed (s, t) the rays of neighbouring focal
 * samples pivot about the virtual plane, so a structure at depth z from it is blurred by about
 * \f$z\,\Delta u / L\f$ when interpolating in u and v; through the middle of the CT the largest depth, and so
 * the interpolation error, is smallest. The paper allows any plane between the focal and the effective
 * image plane; SetVirtualPlaneDistance() moves it.
 *
 * The data of a slab are stored with s fastest, then t, u and v: index \f$s + n_s(t + n_t(u + n_u v))\f$.
 *
 * \sa LightSlab, LightSlabImageFilter, LightFieldImageFilter
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT LightSlabGeometry : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LightSlabGeometry);

  using Self = LightSlabGeometry;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LightSlabGeometry, Object);

  using PointType = ProjectionGeometry::PointType;
  using VectorType = ProjectionGeometry::VectorType;
  using RangeType = std::array<double, 6>;
  using ContinuousIndexType = std::array<double, 4>;
  using SizeType = std::array<unsigned int, 4>; // nu, nv, ns, nt
  using PoseType = ProjectionGeometry::PoseType;

  /** The default resolution: 32 x 32 focal samples, 256 x 256 virtual-plane samples (256 MiB). */
  static constexpr unsigned int DefaultFocalSize = 32;
  static constexpr unsigned int DefaultImageSize = 256;
  /** A focal size of 0 asks Fit() for enough samples that their spacing is at most this (mm), from
   * DefaultFocalSize to MaximumAutomaticFocalSize per axis: DefaultFocalSize for the paper's +/-5 mm / +/-5 deg,
   * more for wider ranges, where the source moves farther (the interpolation blur grows with the spacing). */
  static constexpr double       AutomaticFocalSpacing = 12.0;
  static constexpr unsigned int MaximumAutomaticFocalSize = 64;
  /** The farthest a virtual image plane may lie from the source (mm), as the geometry's own bound on distances. */
  static constexpr double MaximumPlaneDistance = 1e6;

  /** Fits the planes to a projection geometry, the 8 corners of the CT's bounding box (world, mm) and a pose
   * range (+/- per axis: mm, mm, mm, degrees, degrees, degrees); a focal size of 0 is chosen (AutomaticFocalSpacing).
   * `virtualPlaneDistance` (mm from the source, at most MaximumPlaneDistance) moves the virtual image plane; 0
   * puts it through the isocenter. Throws if the CT reaches the focal plane or for another distance. */
  void
  Fit(const ProjectionGeometry & geometry, const std::array<PointType, 8> & ctCorners, const RangeType & range,
      unsigned int focalSizeU, unsigned int focalSizeV, unsigned int imageSizeS, unsigned int imageSizeT,
      double virtualPlaneDistance = 0.0);

  /** Fit() to a CT image (the corners of its voxels' bounding box), after checking that the geometry's source
   * lies outside it (ProjectionGeometry::VerifySourceOutside). */
  void
  Fit(const ProjectionGeometry & geometry, const ImageBase<3> * ct, const RangeType & range, unsigned int focalSizeU,
      unsigned int focalSizeV, unsigned int imageSizeS, unsigned int imageSizeT, double virtualPlaneDistance = 0.0);

  /** Throws unless |pose_k| <= range_k on every axis (to 1e-9): the light field is exact to its interpolation
   * only for the poses the slab was fitted to. */
  void
  VerifyPose(const PoseType & pose) const;
  /** The largest value of a pose range on any axis (mm, degrees). */
  static constexpr double MaximumPoseRange = 90.0;
  /** The one rule for a pose range, of a slab and of a registration alike: six finite values above 0 and at most
   * MaximumPoseRange (mm, degrees). A registration's penalty box and its error xi divide by the range, and a slab
   * of range 0 on an axis serves no registration, so 0 is refused. Throws "<what>: ..." (`what` names the option or
   * argument). */
  static void
  VerifyPoseRange(const RangeType & range, const std::string & what);
  /** Throws unless |pose_k| <= range_k on every axis; `rangeName` names the range in the message. */
  static void
  VerifyPoseInRange(const PoseType & pose, const RangeType & range, const std::string & rangeName = "the range");

  /** Throws unless a pose range (of a registration) lies within the slab's. */
  void
  VerifyRange(const RangeType & range) const;

  /** Throws unless the slab was computed at the CT scale a ray caster of its CT uses (the HU conversion `convert`
   * and mu_water `waterAttenuation`): a ray-cast correction of the light field at another scale corrects towards
   * other values. The message names the slab and the CT (`ctName`; empty: "the CT"). */
  void
  VerifyCTScale(bool convert, double waterAttenuation, const std::string & slabName, const std::string & ctName) const;

  /** Throws unless the slab was fitted to this geometry's source and beam axis: the sources within
   * SourceTolerance (mm), the unit beam axes (source to detector centre) within NormalTolerance. Geometry files
   * written with fewer digits (3 decimals of a mm) pass; another gantry angle or source does not.
   * `slabName` names the slab in the message. */
  void
  VerifyProjectionGeometry(const ProjectionGeometry & geometry, const std::string & slabName) const;
  static constexpr double SourceTolerance = 1e-3;
  static constexpr double NormalTolerance = 1e-6;

  /** What identifies a CT: its size and a 64-bit FNV-1a hash of its voxels, spacing, origin and direction (the
   * latter three rounded to 1e-6), e.g. "128x128x64 fnv1a64:0123456789abcdef". */
  template <typename TImage>
  static std::string
  ComputeCTFingerprint(const TImage * ct);

  /** Throws when the slab records a CT fingerprint other than `fingerprint` (slabs that record none pass);
   * the names name the slab and the CT in the message. */
  void
  VerifyCTFingerprint(const std::string & fingerprint, const std::string & slabName, const std::string & ctName) const;

  /** The continuous sample index (u, v, s, t) of the line through p0 and p1; false if the line is parallel
   * to the planes. */
  bool
  RayToSlab(const PointType & p0, const PointType & p1, ContinuousIndexType & index) const;

  /** World position of focal sample (a, b) and of virtual-plane sample (c, d). */
  PointType
  FocalPoint(double a, double b) const;
  PointType
  VirtualPoint(double c, double d) const;

  /** Number of samples and bytes of the slab's data. */
  unsigned long long
  GetNumberOfSamples() const;
  unsigned long long
  GetNumberOfBytes() const
  {
    return this->GetNumberOfSamples() * sizeof(float);
  }

  itkGetConstReferenceMacro(Source, PointType);
  itkGetConstReferenceMacro(Normal, VectorType);
  itkGetConstReferenceMacro(Axis1, VectorType);
  itkGetConstReferenceMacro(Axis2, VectorType);
  itkGetConstMacro(VirtualPlaneDistance, double);
  itkGetConstMacro(EffectivePlaneDistance, double);
  itkGetConstReferenceMacro(Size, SizeType);
  /** Plane coordinates (mm along e1, e2) of sample 0 and the sample spacings: u0, v0, s0, t0; du, dv, ds, dt. */
  itkGetConstReferenceMacro(Start, ContinuousIndexType);
  itkGetConstReferenceMacro(Spacing, ContinuousIndexType);
  itkGetConstReferenceMacro(Range, RangeType);
  /** Whether the CT used by Fit() was converted from HU (recorded with the slab). */
  itkSetMacro(ConvertHUToAttenuation, bool);
  itkGetConstMacro(ConvertHUToAttenuation, bool);
  itkSetMacro(WaterAttenuation, double);
  itkGetConstMacro(WaterAttenuation, double);
  /** What identifies the CT the samples were computed from (LightSlabImageFilter::CTFingerprint; empty:
   * unknown, as in slabs written before it was recorded), so that a slab is not used with another CT. */
  itkSetStringMacro(CTFingerprint);
  itkGetStringMacro(CTFingerprint);

  /** The part of the CT the samples integrate (CTRegion: HU window and box), recorded in the slab's header
   * ("ct_region") and at the end of its CT fingerprint. Default: the whole CT. */
  void
  SetCTRegion(const CTRegion & region)
  {
    m_CTRegion = region;
    this->Modified();
  }
  const CTRegion &
  GetCTRegion() const
  {
    return m_CTRegion;
  }
  /** Throws one line unless the slab was computed with this region: a bone-only slab does not serve a registration
   * of the whole CT, nor a slab of one box another box. `user` says where `region` comes from (e.g. "the
   * registration's --hu-min/--hu-max/--ct-box"). */
  void
  VerifyCTRegion(const CTRegion & region, const std::string & slabName, const std::string & user) const;

  /** Throws if a value is non-finite, a size below 2, a spacing not positive or the axes not orthonormal. */
  void
  Validate() const;

  /** One-line JSON (stored in the slab file); FromJSONString validates. */
  std::string
  ToJSONString() const;
  void
  FromJSONString(const std::string & text, const std::string & sourceName);

  /** A human-readable summary of the planes, spacings and memory (lfdrr slab --dry-run). */
  std::string
  Describe() const;

protected:
  LightSlabGeometry();
  ~LightSlabGeometry() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  PointType           m_Source;
  VectorType          m_Normal;
  VectorType          m_Axis1;
  VectorType          m_Axis2;
  double              m_VirtualPlaneDistance{ 1.0 };
  double              m_EffectivePlaneDistance{ 2.0 };
  SizeType            m_Size{ { 2, 2, 2, 2 } };
  ContinuousIndexType m_Start{ { 0, 0, 0, 0 } };
  ContinuousIndexType m_Spacing{ { 1, 1, 1, 1 } };
  RangeType           m_Range{ { 0, 0, 0, 0, 0, 0 } };
  bool                m_ConvertHUToAttenuation{ true };
  double              m_WaterAttenuation{ 0.02 };
  std::string         m_CTFingerprint;
  CTRegion            m_CTRegion;
};

template <typename TImage>
std::string
LightSlabGeometry::ComputeCTFingerprint(const TImage * ct)
{
  std::uint64_t hash = 14695981039346656037ull;
  auto          mix = [&hash](const void * data, std::size_t bytes) {
    const auto * p = static_cast<const unsigned char *>(data);
    for (std::size_t k = 0; k < bytes; ++k)
    {
      hash = (hash ^ p[k]) * 1099511628211ull;
    }
  };
  auto rounded = [&mix](double x) {
    const long long r = std::llround(x * 1e6);
    mix(&r, sizeof(r));
  };
  const auto & size = ct->GetBufferedRegion().GetSize();
  for (unsigned int d = 0; d < 3; ++d)
  {
    const unsigned long long n = size[d];
    mix(&n, sizeof(n));
    rounded(ct->GetSpacing()[d]);
    rounded(ct->GetOrigin()[d]);
    for (unsigned int e = 0; e < 3; ++e)
    {
      rounded(ct->GetDirection()[d][e]);
    }
  }
  mix(ct->GetBufferPointer(), ct->GetBufferedRegion().GetNumberOfPixels() * sizeof(typename TImage::PixelType));
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(hash));
  return std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" + std::to_string(size[2]) + " fnv1a64:" + hex;
}
} // namespace itk

#endif
