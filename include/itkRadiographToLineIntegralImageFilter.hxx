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
#ifndef itkRadiographToLineIntegralImageFilter_hxx
#define itkRadiographToLineIntegralImageFilter_hxx

#include "itkRadiographToLineIntegralImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace itk
{
template <typename TInputImage, typename TOutputImage>
void
RadiographToLineIntegralImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<InputImageType *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
RadiographToLineIntegralImageFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage, typename TOutputImage>
void
RadiographToLineIntegralImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  const InputImageType * input = this->GetInput();
  OutputImageType *      output = this->GetOutput();
  if (!std::isfinite(m_I0) || m_I0 < 0.0)
  {
    lfdrrExceptionMacro("the unattenuated intensity I0 must be positive and finite (or 0 to estimate it), not "
                        << m_I0);
  }
  const auto region = output->GetRequestedRegion();
  output->SetBufferedRegion(region);
  output->Allocate();

  std::vector<double>                      positive;
  ImageRegionConstIterator<InputImageType> in(input, region);
  for (; !in.IsAtEnd(); ++in)
  {
    const double value = static_cast<double>(in.Get());
    if (!std::isfinite(value))
    {
      lfdrrExceptionMacro("the radiograph has a non-finite pixel at " << in.GetIndex());
    }
    if (value > 0.0)
    {
      positive.push_back(value);
    }
  }
  if (positive.empty())
  {
    lfdrrExceptionMacro("the radiograph has no positive pixel: no line integral can be computed");
  }
  m_Floor = 0.5 * *std::min_element(positive.begin(), positive.end());
  m_EstimatedI0 = 0.0;
  if (m_I0 > 0.0)
  {
    m_UsedI0 = m_I0;
  }
  else
  {
    const auto rank =
      static_cast<std::size_t>(std::floor(m_I0Percentile / 100.0 * static_cast<double>(positive.size() - 1)));
    std::nth_element(positive.begin(), positive.begin() + rank, positive.end());
    m_EstimatedI0 = positive[rank];
    m_UsedI0 = m_EstimatedI0;
  }

  const double                         logI0 = std::log(m_UsedI0);
  ImageRegionIterator<OutputImageType> out(output, region);
  for (in.GoToBegin(); !in.IsAtEnd(); ++in, ++out)
  {
    const double value = std::max(static_cast<double>(in.Get()), m_Floor);
    out.Set(static_cast<OutputPixelType>(logI0 - std::log(value)));
  }
}

template <typename TInputImage, typename TOutputImage>
void
RadiographToLineIntegralImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "I0: " << m_I0 << (m_I0 == 0.0 ? " (estimate)" : "") << std::endl;
  os << indent << "I0Percentile: " << m_I0Percentile << std::endl;
  os << indent << "UsedI0: " << m_UsedI0 << std::endl;
  os << indent << "EstimatedI0: " << m_EstimatedI0 << std::endl;
  os << indent << "Floor: " << m_Floor << std::endl;
}
} // namespace itk

#endif
