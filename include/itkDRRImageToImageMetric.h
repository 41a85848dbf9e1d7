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
#ifndef itkDRRImageToImageMetric_h
#define itkDRRImageToImageMetric_h

#include "itkImageToImageMetric.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightFieldInterpolateImageFunction.h"
#include "itkRayCastDRRImageFilter.h"
#include "itkSimilarityMeasure.h"
#include "LightFieldDRRExport.h"

#include <array>
#include <string>
#include <vector>

namespace itk
{
/** \class DRRImageToImageMetricEnums
 * \brief The similarity measures of DRRImageToImageMetric (ITK 5 style enums, printable): correlation
 * coefficient, mutual information, gradient correlation.
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT DRRImageToImageMetricEnums
{
public:
  enum class Similarity : uint8_t
  {
    CorrelationCoefficient,
    MutualInformation,
    GradientCorrelation
  };

  /** The short names users type: "cc", "mi", "gc"; and back (throws for another name). */
  static std::string
  ToShortName(Similarity similarity);
  static Similarity
  FromShortName(const std::string & name);
};
extern LightFieldDRR_EXPORT std::ostream &
                            operator<<(std::ostream & out, const DRRImageToImageMetricEnums::Similarity value);

/** \class DRRImageToImageMetric
 * \brief Similarity of a radiograph and the DRR of the CT at the transform's pose: the DRR is rendered in
 * parallel, then compared, behind ITK's ImageToImageMetric interface.
 *
 * ITK's metrics sample the moving image through the interpolator one pixel at a time on one thread, and
 * Mattes MI bins the moving values over the *CT's* intensity range, which is not the range of path
 * integrals. This metric instead renders the whole DRR with RayCastDRRImageFilter or LightFieldImageFilter
 * (OpenMP), the projector (a DRRImageSource) that the interpolator given to ImageRegistrationMethod makes
 * (DRRProjectorFactory): a LightFieldInterpolateImageFunction renders from its slab, an
 * ExactRayCastInterpolateImageFunction casts rays through the moving image (the CT) with its HU settings. Then it
 * returns, for minimisation, the similarity measure's value (a SimilarityMeasure, chosen by its registered name,
 * SetSimilarityName: "cc" CorrelationCoefficientMeasure, "mi" MutualInformationMeasure, "gc"
 * GradientCorrelationMeasure, or any measure a program registers). The DRR's value range the measures bin over is
 * its range at the first evaluation, widened by 10 %.
 *
 * A fixed-image mask (ImageToImageMetric::SetFixedImageMask, e.g. an ImageMaskSpatialObject<3> on the fixed
 * image's grid, such as CollimatorMaskImageFilter's mask) is evaluated once per pixel, at the pixel's physical
 * point, in Initialize(): the pixels outside it enter none of the measures, nor the radiograph's MI range or
 * the DRR's first-evaluation range. A mask that leaves no pixel is refused. Without a mask every pixel is used,
 * with the same arithmetic as before masks existed (bit-identical values).
 *
 * The fixed image is the radiograph as a one-slice 3-D image on the detector plane (pixel (i, j) at index
 * (i, j, 0)); the transform maps it into the CT (T = G^-1, G the pose motion), so the DRR is rendered for the
 * motion T^-1. Its supremum is 1 for CC and GC and 0 for MI (for PenalisedImageToImageMetric). GetValue renders
 * into internal filters: one optimiser at a time.
 *
 * \ingroup LightFieldDRR
 * \ingroup RegistrationMetrics
 */
template <typename TFixedImage, typename TMovingImage>
class ITK_TEMPLATE_EXPORT DRRImageToImageMetric : public ImageToImageMetric<TFixedImage, TMovingImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(DRRImageToImageMetric);

  using Self = DRRImageToImageMetric;
  using Superclass = ImageToImageMetric<TFixedImage, TMovingImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(DRRImageToImageMetric, ImageToImageMetric);

  using MeasureType = typename Superclass::MeasureType;
  using DerivativeType = typename Superclass::DerivativeType;
  using ParametersType = typename Superclass::ParametersType;
  using DRRType = Image<float, 2>;

  using SimilarityEnum = DRRImageToImageMetricEnums::Similarity;

  /** The projection geometry of the radiograph. Required. */
  itkSetConstObjectMacro(Geometry, ProjectionGeometry);
  itkGetConstObjectMacro(Geometry, ProjectionGeometry);
  /** The similarity measure by its registered name (SimilarityMeasure::GetRegisteredNames()); default "mi". After
   * Initialize() the new measure is given the radiograph at once (a refinement may change the measure). */
  void
  SetSimilarityName(const std::string & name);
  std::string
  GetSimilarityName() const
  {
    return m_Measure->GetName();
  }
  /** The built-in measures by their enum: SetSimilarityName(ToShortName(similarity)). */
  void
  SetSimilarity(SimilarityEnum similarity)
  {
    this->SetSimilarityName(DRRImageToImageMetricEnums::ToShortName(similarity));
  }
  SimilarityEnum
  GetSimilarity() const
  {
    return DRRImageToImageMetricEnums::FromShortName(this->GetSimilarityName());
  }
  /** The measure itself (what it compares: GetNumberOfComparedPixels()). */
  const SimilarityMeasure *
  GetSimilarityMeasure() const
  {
    return m_Measure;
  }
  /** The bins per axis of the measures that histogram values (MI). */
  void
  SetNumberOfHistogramBins(unsigned int bins);
  itkGetConstMacro(NumberOfHistogramBins, unsigned int);
  /** The value range the measures bin a DRR's values over: the range of its n values (those with used[k] != 0;
   * nullptr: all), widened by 10 % of its width on each side. Initialize() sets it from the first DRR. */
  static std::array<double, 2>
  ComputeDRRRange(const float * values, std::size_t n, const unsigned char * used = nullptr);
  /** The DRR's value range the measures bin over (set by Initialize(): ComputeDRRRange of the first DRR). */
  double
  GetDRRRangeLow() const
  {
    return m_MovingLow;
  }
  double
  GetDRRRangeHigh() const
  {
    return m_MovingHigh;
  }
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);

  /** The largest value GetValue can return (the measure's: 1 for CC and GC, 0 for MI). */
  double
  GetSupremum() const
  {
    return m_Measure->GetSupremum();
  }

  /** The radiograph's pixels inside the mask (all without one), counted by Initialize(): those CC and MI
   * use. */
  SizeValueType
  GetNumberOfUsedPixels() const
  {
    return m_NumberOfUsedPixels;
  }

  /** The pixels whose 3 x 3 neighbourhood is in the image and in the mask, counted by Initialize(): those GC
   * uses. */
  SizeValueType
  GetNumberOfGradientPixels() const
  {
    return m_NumberOfGradientPixels;
  }

  /** Number of DRRs rendered since Initialize(). */
  SizeValueType
  GetNumberOfEvaluations() const
  {
    return m_NumberOfEvaluations;
  }

  /** The bounding box of the pixels inside the mask (on the detector's index grid), set by Initialize(); empty
   * without a mask (every pixel used). */
  const ImageRegion<2> &
  GetUsedWindow() const
  {
    return m_UsedWindow;
  }
  /** Whether the DRRs are rendered over GetUsedWindow() only (default on): the measures read no other pixel, so
   * their values are those of the whole DRRs, bit for bit, for less rendering (a collimator's borders, masks).
   * The pixels outside the window then hold 0 in GetLastDRR(); turn it off to render an answer's whole DRR. */
  void
  SetRenderUsedPixelsOnly(bool on);
  itkGetConstMacro(RenderUsedPixelsOnly, bool);
  itkBooleanMacro(RenderUsedPixelsOnly);
  /** The DRR of the last evaluation (with the correction added, if one is set); see SetRenderUsedPixelsOnly(). */
  const DRRType *
  GetLastDRR() const;

  /** An image added to every rendered DRR before the comparison (nullptr: none), the same size as the
   * detector. RadiographRegistration sets it to the difference between the exact ray-cast DRR and the
   * light-field DRR at a pose (defect correction): the light field's interpolation error changes little over
   * the small moves of a refinement, so the corrected DRRs are the exact ones near that pose. Kept across
   * Initialize(). */
  void
  SetCorrection(const DRRType * correction);
  const DRRType *
  GetCorrection() const
  {
    return m_Correction;
  }

  MeasureType
  GetValue(const ParametersType & parameters) const override;
  void
  GetDerivative(const ParametersType & parameters, DerivativeType & derivative) const override;
  void
  GetValueAndDerivative(const ParametersType & parameters, MeasureType & value,
                        DerivativeType & derivative) const override;
  void
  Initialize() override;

  /** The measure of two equally sized pixel arrays, every pixel used (the mask is not applied); MI bins b over
   * [bLow, bHigh]. A measure that needs the rows (GC) needs n to be the detector's pixel count of the geometry. */
  MeasureType
  Compare(const float * a, const float * b, std::size_t n, double bLow, double bHigh) const;

  /** The same for two images of width x height pixels (row after row), for any similarity. */
  MeasureType
  Compare(const float * a, const float * b, std::size_t width, std::size_t height, double bLow, double bHigh) const;

protected:
  DRRImageToImageMetric() = default;
  ~DRRImageToImageMetric() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  using ProjectorType = DRRProjectorFactory::ProjectorType;
  using MaskType = typename Superclass::FixedImageMaskType;
  using MaskImageType = Image<unsigned char, 3>;

  const DRRType *
  Render(const ParametersType & parameters) const;
  /** The mask's image where the mask is an ImageMaskSpatialObject on the fixed image's grid (no transform, no
   * children): its pixels are the mask's answers; nullptr otherwise. */
  static const MaskImageType *
  SameGridMask(const MaskType * mask, const TFixedImage * fixed);

  ProjectionGeometry::ConstPointer m_Geometry;
  SimilarityMeasure::Pointer       m_Measure{ SimilarityMeasure::Create("mi") };
  bool                             m_Initialized{ false };
  unsigned int                     m_NumberOfHistogramBins{ 32 };
  int                              m_NumberOfThreads{ 0 };
  typename ProjectorType::Pointer  m_Projector;
  std::vector<float>               m_Radiograph;
  std::vector<unsigned char>       m_Used;       // empty: no mask, every pixel used
  ImageRegion<2>                   m_UsedWindow; // the used pixels' bounding box; empty: no mask
  bool                             m_RenderUsedPixelsOnly{ true };
  SizeValueType                    m_NumberOfUsedPixels{ 0 };
  std::size_t                      m_Width{ 0 };
  SizeValueType                    m_NumberOfGradientPixels{ 0 };
  double                           m_MovingLow{ 0.0 };
  double                           m_MovingHigh{ 1.0 };
  mutable SizeValueType            m_NumberOfEvaluations{ 0 };
  mutable const DRRType *          m_LastDRR{ nullptr };
  typename DRRType::ConstPointer   m_Correction;
  typename DRRType::Pointer        m_CorrectedDRR;
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkDRRImageToImageMetric.hxx"
#endif

#endif
