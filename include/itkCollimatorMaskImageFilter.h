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
#ifndef itkCollimatorMaskImageFilter_h
#define itkCollimatorMaskImageFilter_h

#include "itkImageToImageFilter.h"

#include <array>
#include <vector>

namespace itk
{
/** \class CollimatorMaskImageFilter
 * \brief Finds the collimated borders of a radiograph given as line integrals and outputs a mask: 1 in the open
 * field, 0 in the borders.
 *
 * A collimator blade is a straight plate along an image edge that passes a small fraction t of the beam: in
 * the line integrals \f$p = -\ln(I / I_0)\f$ (RadiographToLineIntegralImageFilter) the band it shadows is the
 * anatomy plus \f$-\ln t\f$, a step up of the same height along the whole edge. The filter looks for that step
 * on each of the four sides (left = first columns, right = last columns, top = first rows, bottom = last
 * rows), within the outer SearchFraction (a third) of the image:
 * - the profile \f$m(k)\f$ is the median of the line (column or row) at depth k from the edge, taken over the
 *   lines across the open field of the other sides: a median ignores the noise and the anatomy that crosses a
 *   few lines;
 * - the candidate is the depth \f$k^*\f$ of the largest inward drop over two pixels,
 *   \f$D = m(k^*) - m(k^*+2)\f$, which a blur of the edge over a pixel or two keeps whole;
 * - it is a collimator edge only if
 *   (1) \f$D \ge\f$ MinimumStep (0.5: a blade passes less than 61 % of the beam);
 *   (2) \f$D >\f$ NoiseFactor (8) times the median absolute difference of consecutive profile values, the
 *   noise of the profile;
 *   (3) it is a step, not a slope: over the two pixels on either side of it the profile falls by at most
 *   D / MinimumSharpness (2); a blade's shadow ends within the pixel or two of its penumbra, an anatomical
 *   edge (the chest wall seen from the side) keeps falling (a rise beside it, a bright structure under the
 *   blade, is no slope);
 *   (4) the beam is blocked from the image edge to the step: every \f$m(j)\f$, \f$j \le k^*\f$, is at least
 *   D / 4. The shadow of a blade over air reads the whole step, while air beside a bright rim (a skull seen
 *   tangentially) or beyond the end of the CT reads 0, the unattenuated beam; so a lower band outside is never
 *   taken for a blade. The suggestion of bounding the band by the field's level just inside (every
 *   \f$m(j) \ge m(k^*+2) + D/2\f$) is not used: the anatomy under a blade is often thinner than the field's
 *   (a blade over the air beside the patient), and a quarter of the step still holds when I0 was estimated
 *   from anatomy alone (which lowers every p);
 *   (5) the step is there along the whole edge, as a straight blade makes it: on at least MinimumLineFraction
 *   (75 %) of the lines, \f$p(k^*) - p(k^*+2) > D/2\f$, which an anatomical edge (the spine beside the lungs,
 *   the diaphragm) is not over a whole side;
 * - the edge is placed where the profile crosses, in intensities \f$e^{-m}\f$, half-way between the band and
 *   the field: detector blur and scatter mix intensities, not line integrals, so the half-intensity point is
 *   where the blade's shadow ends.
 * The first profiles are taken across the middle lines only (those between the outer SearchFraction of the
 * other two sides, which no border found can reach: wide bands across would otherwise decide the medians); the
 * four sides are then found again with each profile taken across the open field the other sides leave, which
 * holds more of the anatomy to average, until the borders no longer change (at most 5 rounds).
 *
 * Margin more pixels (2 by default) are left out inside each detected edge, for the blur of the penumbra.
 * GetBorders() returns the four widths (left, right, top, bottom, pixels, margin included; 0 where no blade was
 * found). The mask has the input's grid. An input with a non-finite pixel, or borders that leave less than 25 %
 * of the pixels open, is refused with a one-line ExceptionObject.
 *
 * The detection rules use what collimation-edge detectors of digital radiography rely on (a collimated
 * border is a straight, high-contrast, image-wide edge near the image border, brighter in line integrals outside
 * than inside), simplified to blades parallel to the detector's axes whose penumbra spans a
 * pixel or two. On the exact DRRs of the module's test CTs (chest, head, abdomen; AP, lateral, 45 degrees)
 * rules (3) to (5) alone reject every anatomical candidate, without MinimumStep (itkDetectorImageRealDataGTest).
 *
 * \sa RadiographToLineIntegralImageFilter, DRRImageToImageMetric (SetFixedImageMask)
 *
 * \ingroup LightFieldDRR
 * \ingroup ImageSegmentation
 */
template <typename TInputImage, typename TMaskImage = Image<unsigned char, 2>>
class ITK_TEMPLATE_EXPORT CollimatorMaskImageFilter : public ImageToImageFilter<TInputImage, TMaskImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CollimatorMaskImageFilter);

  using Self = CollimatorMaskImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TMaskImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CollimatorMaskImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using MaskImageType = TMaskImage;
  using InputPixelType = typename InputImageType::PixelType;
  using MaskPixelType = typename MaskImageType::PixelType;

  static_assert(TInputImage::ImageDimension == 2 && TMaskImage::ImageDimension == 2, "radiographs are 2-D");

  /** Widths of the borders: left, right, top (first rows), bottom (last rows). */
  using BordersType = std::array<unsigned int, 4>;

  /** Pixels left out inside each detected edge (the penumbra). */
  itkSetMacro(Margin, unsigned int);
  itkGetConstMacro(Margin, unsigned int);

  /** The smallest step in line integral a blade makes (0.5: a transmission below 61 %). */
  itkSetClampMacro(MinimumStep, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(MinimumStep, double);

  /** How many times the profile's noise the step must exceed. */
  itkSetClampMacro(NoiseFactor, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(NoiseFactor, double);

  /** How many times the profile's fall over the two pixels on either side of the step the step must be. */
  itkSetClampMacro(MinimumSharpness, double, 1.0, NumericTraits<double>::max());
  itkGetConstMacro(MinimumSharpness, double);

  /** The fraction of the lines along an edge on which the step must be seen. */
  itkSetClampMacro(MinimumLineFraction, double, 0.0, 1.0);
  itkGetConstMacro(MinimumLineFraction, double);

  /** The outer fraction of the image searched on each side. */
  itkSetClampMacro(SearchFraction, double, 0.05, 0.45);
  itkGetConstMacro(SearchFraction, double);

  /** The widths the last Update() found, margin included. */
  const BordersType &
  GetBorders() const
  {
    return m_Borders;
  }

protected:
  CollimatorMaskImageFilter() = default;
  ~CollimatorMaskImageFilter() override = default;

  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(DataObject * output) override;

  void
  GenerateData() override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** The width of the band on one side (0: none), without the margin; lines [lineBegin, lineEnd) across. */
  unsigned int
  FindEdge(const std::vector<double> & p, unsigned int side, unsigned int lineBegin, unsigned int lineEnd) const;

  unsigned int m_Margin{ 2 };
  double       m_MinimumStep{ 0.5 };
  double       m_NoiseFactor{ 8.0 };
  double       m_MinimumLineFraction{ 0.75 };
  double       m_MinimumSharpness{ 2.0 };
  double       m_SearchFraction{ 1.0 / 3.0 };
  BordersType  m_Borders{ { 0, 0, 0, 0 } };
  unsigned int m_Width{ 0 };
  unsigned int m_Height{ 0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkCollimatorMaskImageFilter.hxx"
#endif

#endif
