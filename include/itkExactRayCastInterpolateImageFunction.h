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
#ifndef itkExactRayCastInterpolateImageFunction_h
#define itkExactRayCastInterpolateImageFunction_h

#include "itkAttenuationVolume.h"
#include "itkCTRegion.h"
#include "itkDRRImageSource.h"
#include "itkDRRInterpolateImageFunction.h"
#include "itkLightFieldDRRMemory.h"
#include "itkTransform.h"

#include <cstdlib>
#include <memory>
#include <vector>

namespace itk
{
/** \class ExactRayCastInterpolateImageFunction
 * \brief The exact radiological path of a ray through a voxelised volume, as an ITK interpolator.
 *
 * For the ray from the (transformed) focal point \f$S\f$ through a point \f$P\f$ it returns
 * \f$d = \sum_{ijk} l(i,j,k)\,w(i,j,k)\f$, with \f$l\f$ the length (mm) of the ray inside voxel \f$(i,j,k)\f$
 * and \f$w\f$ the voxel's weight: the stored value \f$f\f$, or, with ConvertHUToAttenuation on,
 * \f$\mu = \mu_{water}(1 + f/1000)\f$ clamped at 0; values at or below the threshold count 0 and others count
 * \f$w - \mathrm{threshold}\f$, as in ITK's RayCastInterpolateImageFunction.
 *
 * The ray is the half-line from \f$S\f$ through \f$P\f$; it is clipped to the volume first and then walked
 * voxel by voxel with Jacobs' incremental form of Siddon's algorithm: the parametric distances to the next
 * crossing of each family of voxel planes are updated by constant steps, and voxel indices change by
 * \f$\pm 1\f$. Voxel boundaries come from the image's origin, spacing *and direction*: the walk runs in
 * continuous-index space, where the volume is a grid of unit cubes, which keeps it exact for any direction
 * matrix. Air around the patient is skipped: rays are clipped to the bounding box of the voxels whose weight
 * is not zero (the sum is unchanged). A voxel is the half-open cell \f$[k - \frac12, k +
 * \frac12)\f$ in index units, so a ray lying exactly in a plane of voxel faces counts the voxels on the upper side of
 * that plane.
 *
 * The interface is the one of RayCastInterpolateImageFunction (Transform, FocalPoint, Threshold), so that it
 * drops into ResampleImageFilter and ImageRegistrationMethod: Evaluate(p) integrates along the ray from
 * Transform(FocalPoint) through p, and the caller (ResampleImageFilter) has already transformed p.
 *
 * SetInputImage() precomputes the voxel weights; after that, Evaluate() and IntegrateRay() are const, free of
 * side effects, and may be called from any number of threads at once. Changing an option re-initialises
 * the weights at once.
 *
 * References: R. L. Siddon, "Fast calculation of the exact radiological path for a three-dimensional CT
 * array", Med. Phys. 12(2), 1985; F. Jacobs, E. Sundermann, B. De Sutter, M. Christiaens, I. Lemahieu,
 * "A fast algorithm to calculate the exact radiological path through a pixel or voxel space", J. Comput.
 * Inf. Technol. 6(1), 1998.
 *
 * \warning 3-D images only.
 * \sa RayCastInterpolateImageFunction, RayCastDRRImageFilter
 * \ingroup LightFieldDRR
 * \ingroup ImageFunctions
 */
template <typename TInputImage, typename TCoordRep = double>
class ITK_TEMPLATE_EXPORT ExactRayCastInterpolateImageFunction
  : public DRRInterpolateImageFunction<TInputImage, TCoordRep>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ExactRayCastInterpolateImageFunction);

  using Self = ExactRayCastInterpolateImageFunction;
  using Superclass = DRRInterpolateImageFunction<TInputImage, TCoordRep>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkTypeMacro(ExactRayCastInterpolateImageFunction, DRRInterpolateImageFunction);
  itkNewMacro(Self);

  static constexpr unsigned int InputImageDimension = TInputImage::ImageDimension;
  static_assert(InputImageDimension == 3, "ExactRayCastInterpolateImageFunction needs 3-D images");

  using TransformType = typename Superclass::TransformType;
  using TransformPointer = typename Superclass::TransformPointer;
  using InputPointType = typename Superclass::InputPointType;
  using ProjectorType = DRRProjectorFactory::ProjectorType;
  using OutputType = typename Superclass::OutputType;
  using InputImageType = typename Superclass::InputImageType;
  using PointType = typename Superclass::PointType;
  using IndexType = typename Superclass::IndexType;
  using ContinuousIndexType = typename Superclass::ContinuousIndexType;
  using SizeType = typename InputImageType::SizeType;

  /** Voxel weights at or below this value are ignored, and the threshold is subtracted from the others (as in
   * RayCastInterpolateImageFunction; default 0). Ignored when SumStoredValues is on. */
  void
  SetThreshold(double threshold);
  itkGetConstMacro(Threshold, double);

  /** Integrates every voxel value without a threshold (the HU conversion still applies when it is on): for
   * volumes that hold attenuation already, or to compare with other ray casters on raw values. Off by default;
   * a threshold of minus infinity means the same. */
  void
  SetSumStoredValues(bool sum);
  itkGetConstMacro(SumStoredValues, bool);
  itkBooleanMacro(SumStoredValues);

  /** Converts Hounsfield units to linear attenuation (1/mm) before integrating; off by default, as ITK's. */
  void
  SetConvertHUToAttenuation(bool convert);
  itkGetConstMacro(ConvertHUToAttenuation, bool);
  itkBooleanMacro(ConvertHUToAttenuation);

  /** \f$\mu_{water}\f$ in 1/mm, used by the HU conversion (default 0.02). */
  void
  SetWaterAttenuation(double mu);
  itkGetConstMacro(WaterAttenuation, double);

  /** The part of the CT the rays integrate (CTRegion): voxels whose stored value lies outside the HU window, and
   * with a box in BoxMode Inside voxels whose centre lies outside the box, weigh 0. Baked into the weights once
   * (no per-sample test in the walk); default: the whole CT. Throws (CTRegion::Verify) for a bad window or box,
   * and, once an input image is set, for a box that holds none of its voxels. */
  void
  SetCTRegion(const CTRegion & region);
  const CTRegion &
  GetCTRegion() const
  {
    return m_CTRegion;
  }

  /** Sets the volume and precomputes the voxel weights. */
  void
  SetInputImage(const InputImageType * image) override;

  /** The path integral along the ray from Transform(FocalPoint) through `point`. */
  OutputType
  Evaluate(const PointType & point) const override;

  OutputType
  EvaluateAtContinuousIndex(const ContinuousIndexType & index) const override;

  /** The exact path integral along the half-line from `source` through `target`, both in world coordinates.
   * The core of Evaluate(); thread-safe. */
  double
  IntegrateRay(const InputPointType & source, const InputPointType & target) const;

  /** IntegrateRay() from one source to n targets, written to out[0 .. n-1]: neighbouring rays go through the
   * volume together in SIMD lanes (AttenuationVolume::IntegratePacket), with the same bits as one by one.
   * Thread-safe. */
  void
  IntegrateRays(const InputPointType & source, const InputPointType * targets, unsigned int n, double * out) const;

  /** Whether IntegrateRays() walks its rays in SIMD lanes where the processor allows (default on); the bits are
   * the same either way (AttenuationVolume::SetVectorised): off is for benchmarks and tests. */
  void
  SetVectorised(bool on);
  itkGetConstMacro(Vectorised, bool);

  /** The weights, as stored (nullptr before an input image is set). */
  const AttenuationVolume *
  GetAttenuationVolume() const
  {
    return m_Volume.GetPointer();
  }

  /** A RayCastDRRImageFilter of this interpolator's image, with its HU conversion, threshold and raw setting
   * (DRRProjectorFactory); throws without an input image. */
  ProjectorType::Pointer
  CreateDRRProjector(const DataObject * moving) const override;

  /** Whether the point lies inside the volume's bounding box (voxel faces included). */
  bool
  IsInsideVolume(const InputPointType & point) const;

  /** Rays are evaluated for any point: the point only fixes the ray's direction. */
  bool
  IsInsideBuffer(const PointType &) const override
  {
    return true;
  }
  bool
  IsInsideBuffer(const ContinuousIndexType &) const override
  {
    return true;
  }
  bool
  IsInsideBuffer(const IndexType &) const override
  {
    return true;
  }

  /** A ray reads the whole volume. */
  SizeType
  GetRadius() const override;

protected:
  ExactRayCastInterpolateImageFunction();
  ~ExactRayCastInterpolateImageFunction() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  /** Recomputes the voxel weights and the world-to-grid mapping from the current image and options. */
  void
  Initialize();

private:
  /** The ray from source towards target in grid coordinates. */
  void
  ToGrid(const InputPointType & source, const InputPointType & target, double g0[3], double dg[3]) const;

  double   m_Threshold{ 0.0 };
  bool     m_SumStoredValues{ false };
  bool     m_ConvertHUToAttenuation{ false };
  double   m_WaterAttenuation{ 0.02 };
  bool     m_Vectorised{ true };
  CTRegion m_CTRegion;


  // The weights of the box of non-zero voxels, and the affine map from world points to grid coordinates in
  // which voxel (i, j, k) is the unit cube [i, i+1) x [j, j+1) x [k, k+1).
  AttenuationVolume::Pointer m_Volume;
  double                     m_WorldToGrid[3][3]{};
  double                     m_GridOffset[3]{};
  int                        m_GridSize[3]{ 0, 0, 0 };
  int                        m_OccupiedLow[3]{ 0, 0, 0 };
  int                        m_OccupiedHigh[3]{ 0, 0, 0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkExactRayCastInterpolateImageFunction.hxx"
#endif

// The projector it makes. The filter's header does not include this one (it declares the interpolator it holds;
// its .hxx includes it), so the two headers do not include each other.
#include "itkRayCastDRRImageFilter.h"

namespace itk
{
template <typename TInputImage, typename TCoordRep>
auto
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::CreateDRRProjector(const DataObject * moving) const
  -> ProjectorType::Pointer
{
  const auto * ct = moving ? dynamic_cast<const TInputImage *>(moving) : this->GetInputImage();
  if (!ct)
  {
    lfdrrExceptionMacro("ray casting needs the CT as the moving image");
  }
  auto projector = RayCastDRRImageFilter<TInputImage, Image<float, 2>>::New();
  projector->SetInput(ct);
  projector->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
  projector->SetWaterAttenuation(m_WaterAttenuation);
  projector->SetThreshold(m_Threshold);
  projector->SetSumStoredValues(m_SumStoredValues);
  projector->SetCTRegion(m_CTRegion);
  return projector.GetPointer();
}
} // namespace itk

#endif
