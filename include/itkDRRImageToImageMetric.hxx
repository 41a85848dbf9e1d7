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
#ifndef itkDRRImageToImageMetric_hxx
#define itkDRRImageToImageMetric_hxx

#include "itkDRRImageToImageMetric.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>

namespace itk
{
template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::Initialize()
{
  if (!m_Geometry || !this->m_FixedImage || !this->m_Transform || !this->m_Interpolator)
  {
    lfdrrExceptionMacro("the geometry, the radiograph (fixed image), the transform and the interpolator are required");
  }
  const auto & size = m_Geometry->GetDetectorSize();
  const auto & fixedSize = this->m_FixedImage->GetBufferedRegion().GetSize();
  if (fixedSize[0] != size[0] || fixedSize[1] != size[1] || fixedSize[2] != 1)
  {
    lfdrrExceptionMacro("the radiograph is " << fixedSize[0] << "x" << fixedSize[1] << "x" << fixedSize[2]
                                             << " pixels but the detector is " << size[0] << "x" << size[1]);
  }
  const auto * fixed = this->m_FixedImage->GetBufferPointer();
  m_Radiograph.assign(fixed, fixed + size[0] * size[1]);

  // The interpolator chooses the renderer: it makes the projector the metric holds.
  const auto * factory = dynamic_cast<const DRRProjectorFactory *>(this->m_Interpolator.GetPointer());
  if (!factory)
  {
    lfdrrExceptionMacro("the interpolator must render DRRs (a LightFieldInterpolateImageFunction or an "
                        "ExactRayCastInterpolateImageFunction)");
  }
  m_Projector = factory->CreateDRRProjector(this->m_MovingImage);
  m_Projector->SetGeometry(m_Geometry);
  m_Projector->SetNumberOfThreads(m_NumberOfThreads);
  // The DRR's bins: its range at the starting pose, widened by 10 %.
  const DRRType * first = this->Render(this->m_Transform->GetParameters());
  const float *   p = first->GetBufferPointer();
  const auto      range = std::minmax_element(p, p + m_Radiograph.size());
  const double    width = std::max(1e-12, static_cast<double>(*range.second - *range.first));
  m_MovingLow = *range.first - 0.1 * width;
  m_MovingHigh = *range.second + 0.1 * width;
  m_NumberOfEvaluations = 0;
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Render(const ParametersType & parameters) const -> const DRRType *
{
  this->m_Transform->SetParameters(parameters);
  // The transform maps the detector into the CT (G^-1); the filters take the motion G of the CT.
  const auto motion = this->m_Transform->GetInverseTransform();
  if (!motion)
  {
    lfdrrExceptionMacro("the transform is not invertible");
  }
  m_Projector->SetTransform(motion);
  m_Projector->Update();
  ++m_NumberOfEvaluations;
  m_LastDRR = m_Projector->GetOutput();
  if (m_Correction)
  {
    const float * drr = m_LastDRR->GetBufferPointer();
    const float * correction = m_Correction->GetBufferPointer();
    float *       corrected = m_CorrectedDRR->GetBufferPointer();
    for (std::size_t k = 0; k < m_Radiograph.size(); ++k)
    {
      corrected[k] = drr[k] + correction[k];
    }
    m_LastDRR = m_CorrectedDRR;
  }
  return m_LastDRR;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::SetCorrection(const DRRType * correction)
{
  if (correction)
  {
    if (!m_Geometry)
    {
      lfdrrExceptionMacro("set the geometry before the correction");
    }
    const auto & size = m_Geometry->GetDetectorSize();
    const auto & given = correction->GetBufferedRegion().GetSize();
    if (given[0] != size[0] || given[1] != size[1])
    {
      lfdrrExceptionMacro("the correction is " << given[0] << "x" << given[1] << " pixels but the detector is "
                                               << size[0] << "x" << size[1]);
    }
    m_CorrectedDRR = DRRType::New();
    m_CorrectedDRR->CopyInformation(correction);
    m_CorrectedDRR->SetRegions(correction->GetBufferedRegion());
    m_CorrectedDRR->Allocate();
  }
  m_Correction = correction;
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetValue(const ParametersType & parameters) const -> MeasureType
{
  const DRRType * drr = this->Render(parameters);
  return this->Compare(m_Radiograph.data(), drr->GetBufferPointer(), m_Radiograph.size(), m_MovingLow, m_MovingHigh);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Compare(const float * a, const float * b, std::size_t n, double bLow,
                                                          double bHigh) const -> MeasureType
{
  if (m_Similarity == SimilarityEnum::CorrelationCoefficient)
  {
    double ma = 0, mb = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      ma += a[k];
      mb += b[k];
    }
    ma /= n;
    mb /= n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      const double x = a[k] - ma, y = b[k] - mb;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
    }
    return saa > 0 && sbb > 0 ? -sab / std::sqrt(saa * sbb) : 0.0;
  }
  const auto   range = std::minmax_element(a, a + n);
  const double aLow = *range.first;
  const double aScale = (m_NumberOfHistogramBins - 1) / std::max(1e-12, static_cast<double>(*range.second) - aLow);
  const double bScale = (m_NumberOfHistogramBins - 1) / std::max(1e-12, bHigh - bLow);
  const unsigned int  bins = m_NumberOfHistogramBins;
  std::vector<double> joint(bins * bins, 0.0);
  auto                place = [bins](double x, unsigned int & index, double & weight) {
    x = std::min(std::max(x, 0.0), bins - 1.0);
    index = std::min(static_cast<unsigned int>(x), bins - 2);
    weight = x - index;
  };
  for (std::size_t k = 0; k < n; ++k)
  {
    unsigned int ia, ib;
    double       wa, wb;
    place((a[k] - aLow) * aScale, ia, wa);
    place((b[k] - bLow) * bScale, ib, wb);
    double * row = &joint[ia * bins + ib];
    row[0] += (1 - wa) * (1 - wb);
    row[1] += (1 - wa) * wb;
    row[bins] += wa * (1 - wb);
    row[bins + 1] += wa * wb;
  }
  std::vector<double> pa(bins, 0.0), pb(bins, 0.0);
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      joint[i * bins + j] /= n;
      pa[i] += joint[i * bins + j];
      pb[j] += joint[i * bins + j];
    }
  }
  double mi = 0.0;
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      const double p = joint[i * bins + j];
      if (p > 0.0)
      {
        mi += p * std::log(p / (pa[i] * pb[j]));
      }
    }
  }
  return -mi;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetDerivative(const ParametersType &, DerivativeType &) const
{
  lfdrrExceptionMacro("DRRImageToImageMetric provides values only (for PowellOptimizer)");
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetValueAndDerivative(const ParametersType & parameters,
                                                                        MeasureType &          value,
                                                                        DerivativeType &       derivative) const
{
  value = this->GetValue(parameters);
  this->GetDerivative(parameters, derivative);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetLastDRR() const -> const DRRType *
{
  return m_LastDRR;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  os << indent << "Similarity: " << m_Similarity << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << std::endl;
  os << indent << "Correction: " << (m_Correction ? "set" : "none") << std::endl;
  itkPrintSelfObjectMacro(Projector);
  os << indent << "RadiographPixels: " << m_Radiograph.size() << std::endl;
  os << indent << "DRR bins: [" << m_MovingLow << ", " << m_MovingHigh << "]" << std::endl;
}
} // namespace itk

#endif
