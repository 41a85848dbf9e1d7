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
#ifndef itkPenalisedImageToImageMetric_hxx
#define itkPenalisedImageToImageMetric_hxx

#include "itkPenalisedImageToImageMetric.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>

namespace itk
{
template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::SetBox(const ParametersType & nominal,
                                                               const ParametersType & halfWidths)
{
  if (nominal.Size() != halfWidths.Size())
  {
    lfdrrExceptionMacro("the box centre has " << nominal.Size() << " parameters but its half-widths "
                                              << halfWidths.Size());
  }
  for (unsigned int i = 0; i < halfWidths.Size(); ++i)
  {
    if (!(halfWidths[i] > 0.0) || !std::isfinite(halfWidths[i]) || !std::isfinite(nominal[i]))
    {
      lfdrrExceptionMacro("the box half-widths must be positive and finite");
    }
  }
  m_NominalParameters = nominal;
  m_HalfWidths = halfWidths;
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
double
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::DistanceFromBox(const ParametersType & x) const
{
  if (x.Size() != m_HalfWidths.Size())
  {
    lfdrrExceptionMacro("expected " << m_HalfWidths.Size() << " parameters, got " << x.Size());
  }
  const ParametersType y = m_ToBox ? m_ToBox(x) : x;
  double               d = 0.0;
  for (unsigned int i = 0; i < y.Size(); ++i)
  {
    d += std::max(0.0, std::abs(y[i] - m_NominalParameters[i]) - m_HalfWidths[i]) / m_HalfWidths[i];
  }
  return d;
}

template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::SetBoxCoordinates(CoordinateMapType toBox,
                                                                          CoordinateMapType fromBox)
{
  if (!toBox != !fromBox)
  {
    lfdrrExceptionMacro("the box coordinates need both maps, or neither");
  }
  m_ToBox = std::move(toBox);
  m_FromBox = std::move(fromBox);
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
auto
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::GetValue(const ParametersType & x) const -> MeasureType
{
  if (!m_Metric)
  {
    lfdrrExceptionMacro("no metric to penalise is set");
  }
  const double d = this->DistanceFromBox(x);
  if (d == 0.0)
  {
    return m_Metric->GetValue(x);
  }
  ParametersType nearest = m_ToBox ? m_ToBox(x) : x;
  for (unsigned int i = 0; i < nearest.Size(); ++i)
  {
    nearest[i] = std::min(std::max(nearest[i], m_NominalParameters[i] - m_HalfWidths[i]),
                          m_NominalParameters[i] + m_HalfWidths[i]);
  }
  const double boundary = m_Metric->GetValue(m_FromBox ? m_FromBox(nearest) : nearest);
  return boundary + (m_SupremumOfMetric - boundary) * std::min(1.0, d / m_TransitionWidth) + d;
}

template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::GetDerivative(const ParametersType &, DerivativeType &) const
{
  lfdrrExceptionMacro("PenalisedImageToImageMetric provides values only (for PowellOptimizer)");
}

template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::GetValueAndDerivative(const ParametersType & x,
                                                                              MeasureType &          value,
                                                                              DerivativeType &       derivative) const
{
  value = this->GetValue(x);
  this->GetDerivative(x, derivative);
}

template <typename TFixedImage, typename TMovingImage>
unsigned int
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::GetNumberOfParameters() const
{
  return m_Metric ? m_Metric->GetNumberOfParameters() : Superclass::GetNumberOfParameters();
}

template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::Initialize()
{
  if (!m_Metric)
  {
    lfdrrExceptionMacro("no metric to penalise is set");
  }
  m_Metric->SetFixedImage(this->GetFixedImage());
  m_Metric->SetMovingImage(this->GetMovingImage());
  m_Metric->SetTransform(this->GetModifiableTransform());
  m_Metric->SetInterpolator(this->GetModifiableInterpolator());
  m_Metric->SetFixedImageRegion(this->GetFixedImageRegion());
  m_Metric->Initialize();
  if (m_HalfWidths.Size() != m_Metric->GetNumberOfParameters())
  {
    lfdrrExceptionMacro("the box has " << m_HalfWidths.Size() << " parameters but the transform "
                                       << m_Metric->GetNumberOfParameters());
  }
}

template <typename TFixedImage, typename TMovingImage>
void
PenalisedImageToImageMetric<TFixedImage, TMovingImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Metric);
  os << indent << "NominalParameters: " << m_NominalParameters << std::endl;
  os << indent << "HalfWidths: " << m_HalfWidths << std::endl;
  os << indent << "SupremumOfMetric: " << m_SupremumOfMetric << std::endl;
  os << indent << "TransitionWidth: " << m_TransitionWidth << std::endl;
  os << indent << "BoxCoordinates: " << (m_ToBox ? "mapped (SetBoxCoordinates)" : "the transform parameters")
     << std::endl;
}
} // namespace itk

#endif
