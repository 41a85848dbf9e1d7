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
#ifndef itkLightSlab_h
#define itkLightSlab_h

#include "LightFieldDRRExport.h"
#include "itkDataObject.h"
#include "itkImage.h"
#include "itkLightSlabGeometry.h"

#include <algorithm>
#include <mutex>

namespace itk
{
class MappedFile;

/** \class LightSlab
 * \brief A light slab: the radiological paths of the rays through a grid of (u, v, s, t) samples, and its
 * LightSlabGeometry.
 *
 * Evaluate() is the quadrilinear interpolation of the 16 samples around a continuous index (the paper's
 * DRR rendering step), shared by LightFieldImageFilter and LightFieldInterpolateImageFunction. A ray whose
 * index falls outside the sampled slab is reported (inside = false) and never read out of bounds.
 *
 * The slab knows no files: LightSlabFileIO reads and writes them (a NRRD file with the geometry in its header)
 * and holds every check of them.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT LightSlab : public DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LightSlab);

  using Self = LightSlab;
  using Superclass = DataObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LightSlab, DataObject);

  using DataType = Image<float, 4>;
  using GeometryType = LightSlabGeometry;
  using PointType = GeometryType::PointType;
  using ContinuousIndexType = GeometryType::ContinuousIndexType;

  /** Sets the geometry and the samples; throws unless the image's size is ns x nt x nu x nv. */
  void
  SetGeometryAndData(const GeometryType * geometry, DataType * data);
  itkGetConstObjectMacro(Geometry, GeometryType);
  itkGetConstObjectMacro(Data, DataType);

  /** Quadrilinear interpolation at a continuous sample index (u, v, s, t); 0 and inside = false outside.
   * Inline: it is the inner step of every light-field DRR pixel. */
  double
  Evaluate(const ContinuousIndexType & c, bool & inside) const
  {
    constexpr double tolerance = 1e-9;
    int              base[4];
    double           f[4];
    for (int k = 0; k < 4; ++k)
    {
      const double upper = m_Size[k] - 1.0;
      if (!(c[k] >= -tolerance && c[k] <= upper + tolerance))
      {
        inside = false;
        return 0.0;
      }
      const double x = std::min(std::max(c[k], 0.0), upper);
      base[k] = std::min(static_cast<int>(x), m_Size[k] - 2);
      f[k] = x - base[k];
    }
    inside = true;
    // Bilinear in (s, t) on the four (u, v) corners, then bilinear in (u, v).
    const float *   p = m_Buffer + base[2] + m_Stride[3] * base[3] + m_Stride[0] * base[0] + m_Stride[1] * base[1];
    const long long ns = m_Stride[3];
    auto            st = [&](const float * q) {
      return (1.0 - f[3]) * ((1.0 - f[2]) * q[0] + f[2] * q[1]) + f[3] * ((1.0 - f[2]) * q[ns] + f[2] * q[ns + 1]);
    };
    const double v00 = st(p);
    const double v10 = st(p + m_Stride[0]);
    const double v01 = st(p + m_Stride[1]);
    const double v11 = st(p + m_Stride[0] + m_Stride[1]);
    return (1.0 - f[1]) * ((1.0 - f[0]) * v00 + f[0] * v10) + f[1] * ((1.0 - f[0]) * v01 + f[0] * v11);
  }

  /** A line of rays whose sample indices are projective in the pixel number i: with
   * x(i) = (x0 + i dx) / (z0 + i dz) and y(i) = (y0 + i dy) / (z0 + i dz), ray i has the continuous index
   * (offset[0] + scale[0] x, offset[1] + scale[1] y, offset[2] + scale[2] x, offset[3] + scale[3] y).
   * A detector row seen from one source under a linear pose is such a line. */
  struct RayLine
  {
    double x0, dx, y0, dy, z0, dz;
    double offset[4], scale[4];
  };

  /** Evaluate() for the count rays of a line, written to out (outside for rays outside the slab); returns
   * how many were outside. The fast path of LightFieldImageFilter: sample indices in double, the blend in
   * float, vectorised by AVX-512 or AVX2 where the processor has them (chosen at run time; a portable
   * kernel otherwise). Rays that the line's geometry places inside the slab by 1e-4 cells skip the per-ray
   * test; where their indices change by at most 1.5 cells a ray (a detector row), they are computed in
   * float from the double centre of each block of eight rays, to within 2e-6 cells. Every kernel gives the
   * same bits, and the result does not depend on how the rows are shared among threads. The kernels are
   * compiled apart (src/itkLightSlabLineKernels.cxx); this chooses one and calls it. */
  enum class LineKernel
  {
    Automatic, //!< the fastest this processor runs
    Portable,
    AVX2,
    AVX512
  };
  SizeValueType
  EvaluateLine(const RayLine & line, int count, float * out, float outside,
               LineKernel kernel = LineKernel::Automatic) const
  {
    return this->EvaluateLine(line, count, 0, count, out, outside, kernel);
  }
  /** The same for the rays first <= i < last of the line's count only (a render window): out[first], ...,
   * out[last - 1] get the bits the whole line's render gives them, nothing else of out is written; returns how
   * many of those rays were outside. */
  SizeValueType
  EvaluateLine(const RayLine & line, int count, int first, int last, float * out, float outside,
               LineKernel kernel = LineKernel::Automatic) const;

  /** Whether this build and processor can run a kernel of EvaluateLine(). */
  static bool
  IsLineKernelAvailable(LineKernel kernel);

  /** The interpolated path integral of the line through p0 and p1 (world points). */
  double
  EvaluateRay(const PointType & p0, const PointType & p1, bool & inside) const;

  /** Throws unless the slab was computed for this geometry's source and beam axis. */
  void
  VerifyGeometry(const ProjectionGeometry & geometry, const std::string & slabName) const;

  /** Throws unless the slab was computed from this CT (slabs that record no CT fingerprint pass) and with this
   * CTRegion (LightSlabGeometry::VerifyCTRegion: its HU window and box; `regionUser` names where `region` comes from).
   * The CT last found to match is remembered (its address and modification time), so that the many registrations
   * of one slab and one CT hash the voxels once. Thread-safe. */
  template <typename TImage>
  void
  VerifyCT(const TImage * ct, const std::string & slabName, const std::string & ctName,
           const CTRegion & region = CTRegion(), const std::string & regionUser = "the CT's settings") const
  {
    m_Geometry->VerifyCTRegion(region, slabName, regionUser);
    if (this->IsVerifiedCT(ct, ct->GetMTime()))
    {
      return;
    }
    const std::string suffix = region.IsSet() ? " " + region.ToString() : std::string();
    this->VerifyCTFingerprint(GeometryType::ComputeCTFingerprint(ct) + suffix, slabName, ctName);
    this->SetVerifiedCT(ct, ct->GetMTime());
  }
  void
  VerifyCTFingerprint(const std::string & fingerprint, const std::string & slabName, const std::string & ctName) const;

  /** Whether the samples are the slab file itself, mapped read-only into memory (LightSlabFileIO::Read() maps
   * the files it can: shared by every process that reads the file, and opened without a copy). */
  bool
  IsMapped() const;
  /** Throws, naming the file, if the mapped slab file was cut while in use: its missing samples then read as
   * zeros. The light-field renderers call it after each DRR (the interpolator after each ray), so that such a
   * DRR is refused, never used.
   * Does nothing for samples in memory. */
  void
  VerifyMapping() const;
  /** VerifyMapping(), and throws, naming the file, if the mapped slab file changed since it was read (its size,
   * modification time, header, or first or last samples: MappedFile::HasChanged(), O(1) in the slab's size): a
   * DRR rendered from it may mix two slabs. LightFieldImageFilter calls it after each DRR and each pose of a
   * batch, so that such a DRR is refused. Does nothing for samples in memory. */
  void
  VerifyFile() const;

  /** Bytes of memory the system can give now (MemAvailable), or 0 if unknown. A one-line forwarder to
   * AvailableSystemMemory() (itkLightFieldDRRMemory.h). */
  static unsigned long long
  AvailableMemory();

  void
  Initialize() override;

protected:
  LightSlab() = default;
  ~LightSlab() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  bool
  IsVerifiedCT(const void * ct, ModifiedTimeType time) const;
  void
  SetVerifiedCT(const void * ct, ModifiedTimeType time) const;

  GeometryType::ConstPointer m_Geometry;
  mutable std::mutex         m_VerifiedMutex;
  mutable const void *       m_VerifiedCT{ nullptr };
  mutable ModifiedTimeType   m_VerifiedCTTime{ 0 };
  DataType::Pointer          m_Data;
  const MappedFile *         m_Mapping{ nullptr }; // held by m_Data's pixel container
  // Cached from the geometry and the data for Evaluate(): sizes (u, v, s, t) and strides of u, v, s, t.
  int           m_Size[4]{ 0, 0, 0, 0 };
  long long     m_Stride[4]{ 0, 0, 0, 0 };
  const float * m_Buffer{ nullptr };
};
} // namespace itk

#endif
