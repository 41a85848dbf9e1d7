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
#ifndef itkRayCastDRRImageFilter_h
#define itkRayCastDRRImageFilter_h

#include "itkCTRegion.h"
#include "itkDRRImageSource.h"
#include "itkProjectionGeometry.h"

namespace itk
{
// The ray caster the filter holds: declared here, included by the .hxx, so that the interpolator's header (which
// makes this filter as its projector) and this one do not include each other.
template <typename TInputImage, typename TCoordRep>
class ExactRayCastInterpolateImageFunction;

/** \class RayCastDRRImageFilter
 * \brief Renders a DRR from a CT by casting one exact Siddon-Jacobs ray per detector pixel.
 *
 * Input 0 is the 3-D CT; the output is a 2-D image with the detector's pixel grid (pixel (i, j) at index
 * [i, j], spacing \f$(s_u, s_v)\f$, origin chosen so that the detector centre is at (0, 0)). Each pixel holds
 * the radiological path of the ray from the source to the pixel centre, computed by
 * ExactRayCastInterpolateImageFunction::IntegrateRay().
 *
 * The pose (SetTransform) is the motion \f$G\f$ of the CT (docs/CONVENTIONS.md §2:
 * ProjectionGeometry::MakePoseTransform()); the rays are moved by \f$G^{-1}\f$ instead of the volume, so the CT is
 * never resampled.
 *
 * Pixels are rendered in parallel with OpenMP, tile by tile (16 x 16 rays share cache lines), with
 * NumberOfThreads threads (0: all cores), or serially when Serial is on; the paper calls the two PRC and RC.
 * Every pixel is computed on its own, so the image is bit-identical whatever the thread count.
 *
 * \sa ExactRayCastInterpolateImageFunction, ProjectionGeometry
 * \ingroup LightFieldDRR
 */
template <typename TInputImage, typename TOutputImage = Image<float, 2>>
class ITK_TEMPLATE_EXPORT RayCastDRRImageFilter : public DRRImageSource<TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RayCastDRRImageFilter);

  using Self = RayCastDRRImageFilter;
  using Superclass = DRRImageSource<TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RayCastDRRImageFilter, DRRImageSource);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using OutputPixelType = typename OutputImageType::PixelType;
  using GeometryType = ProjectionGeometry;
  using TransformType = typename Superclass::TransformType;
  using InterpolatorType = ExactRayCastInterpolateImageFunction<InputImageType, double>;

  static_assert(TInputImage::ImageDimension == 3, "the CT must be 3-D");

  /** The CT (pipeline input 0). */
  void
  SetInput(const InputImageType * ct);
  const InputImageType *
  GetInput() const;

  /** HU to attenuation, see ExactRayCastInterpolateImageFunction. Off by default. */
  itkSetMacro(ConvertHUToAttenuation, bool);
  itkGetConstMacro(ConvertHUToAttenuation, bool);
  itkBooleanMacro(ConvertHUToAttenuation);
  itkSetMacro(WaterAttenuation, double);
  itkGetConstMacro(WaterAttenuation, double);
  itkSetMacro(Threshold, double);
  itkGetConstMacro(Threshold, double);
  /** Sum the stored values, no threshold: see ExactRayCastInterpolateImageFunction::SetSumStoredValues. */
  itkSetMacro(SumStoredValues, bool);
  itkGetConstMacro(SumStoredValues, bool);
  itkBooleanMacro(SumStoredValues);

  /** The part of the CT the rays integrate: HU window and box (ExactRayCastInterpolateImageFunction::SetCTRegion).
   * Throws (CTRegion::Verify) for a bad window or box; a box outside the CT is refused at Update(). */
  void
  SetCTRegion(const CTRegion & region)
  {
    region.Verify();
    if (region != m_CTRegion)
    {
      m_CTRegion = region;
      this->Modified();
    }
  }
  itkGetConstReferenceMacro(CTRegion, CTRegion);

  /** The ray caster, once the filter has run. */
  itkGetConstObjectMacro(Interpolator, InterpolatorType);

protected:
  RayCastDRRImageFilter() = default;
  ~RayCastDRRImageFilter() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;

private:
  SmartPointer<InterpolatorType> m_Interpolator;
  bool                           m_ConvertHUToAttenuation{ false };
  double                         m_WaterAttenuation{ 0.02 };
  double                         m_Threshold{ 0.0 };
  bool                           m_SumStoredValues{ false };
  CTRegion                       m_CTRegion;
  ModifiedTimeType               m_InterpolatorTime{ 0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRayCastDRRImageFilter.hxx"
#endif

#endif
