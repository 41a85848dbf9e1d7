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
#ifndef itkMultiViewDRRImageToImageMetric_hxx
#define itkMultiViewDRRImageToImageMetric_hxx

#include "itkMultiViewDRRImageToImageMetric.h"
#include "itkLightFieldDRRCommon.h"

#include <cmath>
#include <exception>

namespace itk
{
template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::AddView(ViewMetricType *       metric,
                                                                   const FixedImageType * fixedImage,
                                                                   InterpolatorType * interpolator, double weight)
{
  if (!metric || !fixedImage || !interpolator)
  {
    lfdrrExceptionMacro("a view needs its metric, its radiograph and its interpolator");
  }
  if (!(weight > 0.0 && std::isfinite(weight)))
  {
    lfdrrExceptionMacro("the weight of a view must be a positive number, not " << weight);
  }
  if (m_Views.size() >= MaximumNumberOfViews)
  {
    lfdrrExceptionMacro("at most " << MaximumNumberOfViews << " views");
  }
  m_Views.push_back({ metric, fixedImage, interpolator, weight });
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::RemoveAllViews()
{
  m_Views.clear();
  m_LastViewValues.clear();
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetViewMetric(unsigned int view) const -> ViewMetricType *
{
  if (view >= m_Views.size())
  {
    lfdrrExceptionMacro("there is no view " << view << " (" << m_Views.size() << " views)");
  }
  return m_Views[view].metric;
}

template <typename TFixedImage, typename TMovingImage>
double
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetViewWeight(unsigned int view) const
{
  this->GetViewMetric(view);
  return m_Views[view].weight;
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetLastViewValue(unsigned int view) const -> MeasureType
{
  this->GetViewMetric(view);
  if (view >= m_LastViewValues.size())
  {
    lfdrrExceptionMacro("no value yet: Initialize() and GetValue() first");
  }
  return m_LastViewValues[view];
}

template <typename TFixedImage, typename TMovingImage>
double
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetSupremum() const
{
  double sum = 0.0, weights = 0.0;
  for (const auto & view : m_Views)
  {
    sum += view.weight * view.metric->GetSupremum();
    weights += view.weight;
  }
  return weights > 0.0 ? sum / weights : 0.0;
}

template <typename TFixedImage, typename TMovingImage>
SizeValueType
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetNumberOfEvaluations() const
{
  SizeValueType n = 0;
  for (const auto & view : m_Views)
  {
    n += view.metric->GetNumberOfEvaluations();
  }
  return n;
}

template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::Initialize()
{
  if (m_Views.empty())
  {
    lfdrrExceptionMacro("the multi-view metric has no view");
  }
  if (!this->m_Transform || !this->m_MovingImage)
  {
    lfdrrExceptionMacro("the transform and the moving image are required");
  }
  // ImageRegistrationMethod gives the metric one fixed image and one interpolator; they must be view 0's, or
  // the registration would silently compare another radiograph than the one it was given.
  if ((this->m_FixedImage && this->m_FixedImage != m_Views[0].fixedImage) ||
      (this->m_Interpolator && this->m_Interpolator != m_Views[0].interpolator))
  {
    lfdrrExceptionMacro("the fixed image and the interpolator of the registration must be those of view 0");
  }
  for (auto & view : m_Views)
  {
    auto & metric = *view.metric;
    metric.SetFixedImage(view.fixedImage);
    metric.SetFixedImageRegion(view.fixedImage->GetBufferedRegion());
    metric.SetMovingImage(this->m_MovingImage);
    metric.SetInterpolator(view.interpolator);
    // Each view sets its own transform's parameters: the views can then render at once.
    metric.SetTransform(this->m_Transform->Clone());
    metric.SetNumberOfThreads(m_ParallelViews ? 1 : m_NumberOfThreads);
    metric.Initialize();
  }
  m_LastViewValues.assign(m_Views.size(), 0.0);
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetValue(const ParametersType & parameters) const
  -> MeasureType
{
  const int n = static_cast<int>(m_Views.size());
  if (m_LastViewValues.size() != m_Views.size())
  {
    lfdrrExceptionMacro("Initialize() the multi-view metric before GetValue()");
  }
  if (m_ParallelViews && n > 1)
  {
    std::vector<std::exception_ptr> errors(n);
    const int                       threads = std::min(n, LightFieldDRRNumberOfThreads(m_NumberOfThreads));
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (int k = 0; k < n; ++k)
    {
      try
      {
        m_LastViewValues[k] = m_Views[k].metric->GetValue(parameters);
      }
      catch (...)
      {
        errors[k] = std::current_exception();
      }
    }
    for (const auto & error : errors)
    {
      if (error)
      {
        std::rethrow_exception(error);
      }
    }
  }
  else
  {
    for (int k = 0; k < n; ++k)
    {
      m_LastViewValues[k] = m_Views[k].metric->GetValue(parameters);
    }
  }
  double sum = 0.0, weights = 0.0;
  for (int k = 0; k < n; ++k)
  {
    sum += m_Views[k].weight * m_LastViewValues[k];
    weights += m_Views[k].weight;
  }
  return sum / weights;
}

template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetDerivative(const ParametersType &, DerivativeType &) const
{
  lfdrrExceptionMacro("MultiViewDRRImageToImageMetric provides values only (for PowellOptimizer)");
}

template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::GetValueAndDerivative(const ParametersType & parameters,
                                                                                 MeasureType &          value,
                                                                                 DerivativeType & derivative) const
{
  value = this->GetValue(parameters);
  this->GetDerivative(parameters, derivative);
}

template <typename TFixedImage, typename TMovingImage>
void
MultiViewDRRImageToImageMetric<TFixedImage, TMovingImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfViews: " << m_Views.size() << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "ParallelViews: " << (m_ParallelViews ? "On" : "Off") << std::endl;
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    os << indent << "View " << k << ": weight " << m_Views[k].weight;
    if (k < m_LastViewValues.size())
    {
      os << ", last value " << m_LastViewValues[k];
    }
    os << std::endl;
    m_Views[k].metric->Print(os, indent.GetNextIndent());
  }
}
} // namespace itk

#endif
