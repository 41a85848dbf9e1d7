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
#include "LightFieldDRRExport.h"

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
 * returns, for minimisation,
 * - CorrelationCoefficient: \f$-\sum ab / \sqrt{\sum a^2 \sum b^2}\f$, a and b the images less their means;
 * - MutualInformation: \f$-(H(f) + H(g) - H(f, g))\f$ from a joint histogram of NumberOfHistogramBins per
 *   axis, filled with linear (partial-volume) weights so that it varies smoothly with the pose; the bins span
 *   the radiograph's range and the DRR's range at the first evaluation, widened by 10 %;
 * - GradientCorrelation: \f$-\frac{1}{2}(\mathrm{NCC}(\partial_i f, \partial_i g) + \mathrm{NCC}(\partial_j f,
 *   \partial_j g))\f$, the NCCs (means subtracted, as CC) of the 3 x 3 Sobel derivatives along the rows and
 *   down the columns (Penney et al., "A comparison of similarity measures for use in 2-D-3-D medical image
 *   registration", IEEE TMI 17(4), 1998), over the pixels whose whole 3 x 3 neighbourhood is in the image and
 *   in the mask. Derivatives ignore the constant a wrong I0 adds to a radiograph's line integrals and the soft
 *   background, and weigh the edges of bone. The radiograph's derivatives are computed once, in Initialize().
 *   An NCC whose image has no variance counts as 0.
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
  itkSetEnumMacro(Similarity, SimilarityEnum);
  itkGetEnumMacro(Similarity, SimilarityEnum);
  itkSetClampMacro(NumberOfHistogramBins, unsigned int, 4, 1024);
  itkGetConstMacro(NumberOfHistogramBins, unsigned int);
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);

  /** The largest value GetValue can return (1 for CC and GC, 0 for MI). */
  double
  GetSupremum() const
  {
    return m_Similarity == SimilarityEnum::MutualInformation ? 0.0 : 1.0;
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
    return static_cast<SizeValueType>(m_GradientPixels.size());
  }

  /** Number of DRRs rendered since Initialize(). */
  SizeValueType
  GetNumberOfEvaluations() const
  {
    return m_NumberOfEvaluations;
  }

  /** The DRR of the last evaluation (with the correction added, if one is set). */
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

  /** -CC, -MI or -GC of two equally sized pixel arrays, every pixel used (the mask is not applied); MI bins
   * b over [bLow, bHigh]. GC needs the rows: n must then be the detector's pixel count of the geometry set. */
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

  const DRRType *
  Render(const ParametersType & parameters) const;

  /** -CC or -MI over the n pixels k with used(k) (count of them); the one arithmetic, masked or not. */
  template <typename TUsed>
  MeasureType
  CompareValues(const float * a, const float * b, std::size_t n, TUsed used, std::size_t count, double bLow,
                double bHigh) const;

  /** The 3 x 3 Sobel derivatives along i and j at the pixel *c of an image `w` pixels wide. */
  static void
  Sobel(const float * c, std::ptrdiff_t w, double & di, double & dj);

  /** -GC given a's Sobel derivatives at the pixels `pixels` of b, an image `width` pixels wide. */
  static MeasureType
  CompareGradients(const std::vector<double> & aI, const std::vector<double> & aJ, const float * b, std::size_t width,
                   const std::vector<std::size_t> & pixels);

  ProjectionGeometry::ConstPointer m_Geometry;
  SimilarityEnum                   m_Similarity{ SimilarityEnum::MutualInformation };
  unsigned int                     m_NumberOfHistogramBins{ 32 };
  int                              m_NumberOfThreads{ 0 };
  typename ProjectorType::Pointer  m_Projector;
  std::vector<float>               m_Radiograph;
  std::vector<unsigned char>       m_Used; // empty: no mask, every pixel used
  SizeValueType                    m_NumberOfUsedPixels{ 0 };
  std::size_t                      m_Width{ 0 };
  std::vector<std::size_t>         m_GradientPixels;
  std::vector<double>              m_RadiographGradientI;
  std::vector<double>              m_RadiographGradientJ;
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
