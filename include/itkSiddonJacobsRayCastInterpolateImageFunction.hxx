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
#ifndef itkSiddonJacobsRayCastInterpolateImageFunction_hxx
#define itkSiddonJacobsRayCastInterpolateImageFunction_hxx

#include "itkSiddonJacobsRayCastInterpolateImageFunction.h"
#include "itkImageRegionConstIterator.h"
#include "itkMath.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
template <typename TInputImage, typename TCoordRep>
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SiddonJacobsRayCastInterpolateImageFunction()
{
  m_FocalPoint.Fill(0.0);
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetThreshold(double threshold)
{
  if (threshold != m_Threshold)
  {
    m_Threshold = threshold;
    this->Initialize();
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetConvertHUToAttenuation(bool convert)
{
  if (convert != m_ConvertHUToAttenuation)
  {
    m_ConvertHUToAttenuation = convert;
    this->Initialize();
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetWaterAttenuation(double mu)
{
  if (mu != m_WaterAttenuation)
  {
    m_WaterAttenuation = mu;
    this->Initialize();
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetInputImage(const InputImageType * image)
{
  Superclass::SetInputImage(image);
  this->Initialize();
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::Initialize()
{
  const InputImageType * image = this->GetInputImage();
  if (image == nullptr)
  {
    m_Weights.clear();
    return;
  }
  const auto & region = image->GetBufferedRegion();
  const auto & size = region.GetSize();
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_GridSize[d] = static_cast<int>(size[d]);
  }

  // Grid coordinates g = (D S)^-1 (p - origin) + 1/2 of the buffered region's first voxel.
  const auto  toIndex = image->GetInverseDirection();
  const auto & spacing = image->GetSpacing();
  const auto & origin = image->GetOrigin();
  const auto & start = region.GetIndex();
  for (unsigned int r = 0; r < 3; ++r)
  {
    double offset = 0.5 - static_cast<double>(start[r]);
    for (unsigned int c = 0; c < 3; ++c)
    {
      m_WorldToGrid[r][c] = toIndex[r][c] / spacing[r];
      offset -= m_WorldToGrid[r][c] * origin[c];
    }
    m_GridOffset[r] = offset;
  }

  m_Weights.resize(region.GetNumberOfPixels());
  const double                             threshold = m_Threshold;
  const double                             muWater = m_WaterAttenuation;
  const bool                               convert = m_ConvertHUToAttenuation;
  const bool                               sumAsStored = threshold == -std::numeric_limits<double>::infinity();
  ImageRegionConstIterator<InputImageType> it(image, region);
  for (auto & w : m_Weights)
  {
    double v = static_cast<double>(it.Get());
    if (convert)
    {
      v = std::max(0.0, muWater * (1.0 + v / 1000.0));
    }
    if (sumAsStored)
    {
      w = static_cast<float>(v);
    }
    else
    {
      w = v > threshold ? static_cast<float>(v - threshold) : 0.0f;
    }
    ++it;
  }
}

template <typename TInputImage, typename TCoordRep>
auto
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::GetRadius() const -> SizeType
{
  const InputImageType * input = this->GetInputImage();
  if (!input)
  {
    itkExceptionMacro("Input image required!");
  }
  return input->GetLargestPossibleRegion().GetSize();
}

template <typename TInputImage, typename TCoordRep>
auto
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::Evaluate(const PointType & point) const
  -> OutputType
{
  const InputPointType source = m_Transform ? m_Transform->TransformPoint(m_FocalPoint) : m_FocalPoint;
  return static_cast<OutputType>(this->IntegrateRay(source, point));
}

template <typename TInputImage, typename TCoordRep>
auto
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::EvaluateAtContinuousIndex(
  const ContinuousIndexType & index) const -> OutputType
{
  PointType point;
  this->GetInputImage()->TransformContinuousIndexToPhysicalPoint(index, point);
  return this->Evaluate(point);
}

template <typename TInputImage, typename TCoordRep>
bool
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IsInsideVolume(const InputPointType & p) const
{
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double g = m_WorldToGrid[r][0] * p[0] + m_WorldToGrid[r][1] * p[1] + m_WorldToGrid[r][2] * p[2] +
                     m_GridOffset[r];
    if (!(g >= 0.0 && g <= static_cast<double>(m_GridSize[r])))
    {
      return false;
    }
  }
  return true;
}

template <typename TInputImage, typename TCoordRep>
double
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IntegrateRay(const InputPointType & source,
                                                                                const InputPointType & target) const
{
  if (m_Weights.empty())
  {
    return 0.0;
  }
  constexpr double infinity = std::numeric_limits<double>::infinity();
  const double     d[3] = { target[0] - source[0], target[1] - source[1], target[2] - source[2] };
  double           g0[3];
  double           dg[3];
  for (unsigned int r = 0; r < 3; ++r)
  {
    g0[r] = m_WorldToGrid[r][0] * source[0] + m_WorldToGrid[r][1] * source[1] + m_WorldToGrid[r][2] * source[2] +
            m_GridOffset[r];
    dg[r] = m_WorldToGrid[r][0] * d[0] + m_WorldToGrid[r][1] * d[1] + m_WorldToGrid[r][2] * d[2];
  }

  // Clip the half-line g0 + a dg, a >= 0, to the grid box [0, N).
  double aMin = 0.0;
  double aMax = infinity;
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double n = static_cast<double>(m_GridSize[r]);
    if (dg[r] == 0.0)
    {
      if (!(g0[r] >= 0.0 && g0[r] < n))
      {
        return 0.0;
      }
      continue;
    }
    double a0 = -g0[r] / dg[r];
    double a1 = (n - g0[r]) / dg[r];
    if (a0 > a1)
    {
      std::swap(a0, a1);
    }
    aMin = std::max(aMin, a0);
    aMax = std::min(aMax, a1);
  }
  if (!(aMin < aMax))
  {
    return 0.0;
  }

  // Jacobs: the voxel at the entry point, then the parameter of the next plane crossing per axis.
  int       index[3];
  int       step[3];
  long long stride[3];
  double    aNext[3];
  double    aStep[3];
  long long offset = 0;
  long long unit = 1;
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double g = g0[r] + aMin * dg[r];
    index[r] = std::min(std::max(static_cast<int>(std::floor(g)), 0), m_GridSize[r] - 1);
    if (dg[r] > 0.0)
    {
      step[r] = 1;
      aStep[r] = 1.0 / dg[r];
      aNext[r] = (index[r] + 1 - g0[r]) / dg[r];
    }
    else if (dg[r] < 0.0)
    {
      step[r] = -1;
      aStep[r] = -1.0 / dg[r];
      aNext[r] = (index[r] - g0[r]) / dg[r];
    }
    else
    {
      step[r] = 0;
      aStep[r] = infinity;
      aNext[r] = infinity;
    }
    aNext[r] = std::max(aNext[r], aMin);
    stride[r] = unit * step[r];
    offset += unit * index[r];
    unit *= m_GridSize[r];
  }

  const float * w = m_Weights.data();
  double        a = aMin;
  double        sum = 0.0;
  for (;;)
  {
    const unsigned int r = aNext[0] < aNext[1] ? (aNext[0] < aNext[2] ? 0 : 2) : (aNext[1] < aNext[2] ? 1 : 2);
    const double       an = aNext[r];
    if (an >= aMax)
    {
      sum += (aMax - a) * w[offset];
      break;
    }
    sum += (an - a) * w[offset];
    a = an;
    index[r] += step[r];
    if (static_cast<unsigned int>(index[r]) >= static_cast<unsigned int>(m_GridSize[r]))
    {
      break;
    }
    offset += stride[r];
    aNext[r] += aStep[r];
  }
  return sum * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::PrintSelf(std::ostream & os,
                                                                             Indent         indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Transform);
  os << indent << "FocalPoint: " << m_FocalPoint << std::endl;
  os << indent << "Threshold: " << m_Threshold << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "GridSize: [" << m_GridSize[0] << ", " << m_GridSize[1] << ", " << m_GridSize[2] << "]"
     << std::endl;
}
} // namespace itk

#endif
