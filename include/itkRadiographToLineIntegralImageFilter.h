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
#ifndef itkRadiographToLineIntegralImageFilter_h
#define itkRadiographToLineIntegralImageFilter_h

#include "itkImageToImageFilter.h"

namespace itk
{
/** \class RadiographToLineIntegralImageFilter
 * \brief Converts a detector intensity image I into line integrals \f$p = -\ln(I / I_0)\f$ (Beer-Lambert law),
 * the quantity a DRR holds.
 *
 * \f$I_0\f$ is the unattenuated intensity (SetI0). When it is 0, the default, it is estimated as the
 * I0Percentile-th percentile (99.5 by default) of the positive pixel values: the brightest pixels are the ones
 * the beam reaches through air, and a high percentile rather than the maximum ignores noise and hot pixels. The
 * percentile is the value of rank \f$\lfloor q (n - 1) \rfloor\f$ (q = percentile / 100) among the n positive
 * values sorted ascending. An \f$I_0\f$ off by a factor c only adds the constant \f$\ln c\f$ to every p,
 * which the similarity measures of DRRImageToImageMetric (MI, CC, gradient correlation) ignore, so the estimate
 * need not be exact.
 *
 * Zero and negative counts (noise, dead pixels, an offset correction) have no logarithm: I is clamped from
 * below to a floor of half the smallest positive pixel value (for photon counts, half a photon), so that every
 * output is finite and such pixels read as the most attenuated ones. GetFloor() returns it.
 *
 * An input with a NaN or infinite pixel, or no positive pixel, or a given \f$I_0\f$ that is negative or not
 * finite, is refused with a one-line ExceptionObject. The filter is a single deterministic pass over the whole
 * image (the estimate needs every pixel), so the output does not depend on threads.
 *
 * \ingroup LightFieldDRR
 * \ingroup ImageIntensityFilters
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class ITK_TEMPLATE_EXPORT RadiographToLineIntegralImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RadiographToLineIntegralImageFilter);

  using Self = RadiographToLineIntegralImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RadiographToLineIntegralImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;

  /** The unattenuated intensity; 0 (the default) estimates it from the image. */
  itkSetMacro(I0, double);
  itkGetConstMacro(I0, double);

  /** The percentile of the positive pixel values taken as I0 when I0 is 0 (50 to 100; 99.5 by default). */
  itkSetClampMacro(I0Percentile, double, 50.0, 100.0);
  itkGetConstMacro(I0Percentile, double);

  /** The I0 the last Update() used: the one given, or the estimate. */
  itkGetConstMacro(UsedI0, double);

  /** The estimate the last Update() made (0 when I0 was given). */
  itkGetConstMacro(EstimatedI0, double);

  /** The floor the last Update() clamped the intensities to: half the smallest positive pixel value. */
  itkGetConstMacro(Floor, double);

protected:
  RadiographToLineIntegralImageFilter() = default;
  ~RadiographToLineIntegralImageFilter() override = default;

  /** The estimate of I0 needs the whole image. */
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(DataObject * output) override;

  void
  GenerateData() override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  double m_I0{ 0.0 };
  double m_I0Percentile{ 99.5 };
  double m_UsedI0{ 0.0 };
  double m_EstimatedI0{ 0.0 };
  double m_Floor{ 0.0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRadiographToLineIntegralImageFilter.hxx"
#endif

#endif
