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
#ifndef itkExactRayCastInterpolateImageFunction_hxx
#define itkExactRayCastInterpolateImageFunction_hxx

#include "itkExactRayCastInterpolateImageFunction.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include "itkImageRegionConstIterator.h"
#include "itkMath.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace itk
{
template <typename TInputImage, typename TCoordRep>
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::ExactRayCastInterpolateImageFunction()
{
  m_FocalPoint.Fill(0.0);
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetSumStoredValues(bool sum)
{
  if (sum != m_SumStoredValues)
  {
    m_SumStoredValues = sum;
    this->Initialize();
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetThreshold(double threshold)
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
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetConvertHUToAttenuation(bool convert)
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
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetWaterAttenuation(double mu)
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
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetInputImage(const InputImageType * image)
{
  Superclass::SetInputImage(image);
  this->Initialize();
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::Initialize()
{
  const InputImageType * image = this->GetInputImage();
  if (image == nullptr)
  {
    m_Weights.reset();
    m_NumberOfWeights = 0;
    return;
  }
  const auto & region = image->GetBufferedRegion();
  const auto & size = region.GetSize();
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_GridSize[d] = static_cast<int>(size[d]);
  }

  // Grid coordinates g = (D S)^-1 (p - origin) + 1/2 of the buffered region's first voxel.
  const auto   toIndex = image->GetInverseDirection();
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

  // Rays stride through memory (a step along y or z jumps a row or a slice), so the weights sit on 2 MiB pages
  // where the system allows: far fewer TLB misses than with 4 KiB pages (AllocateLargeFloatBuffer).
  m_NumberOfWeights = region.GetNumberOfPixels();
  m_Weights.reset(AllocateLargeFloatBuffer(m_NumberOfWeights));
  const double threshold = m_Threshold;
  const double muWater = m_WaterAttenuation;
  const bool   convert = m_ConvertHUToAttenuation;
  const bool   sumAsStored = m_SumStoredValues || threshold == -std::numeric_limits<double>::infinity();
  ImageRegionConstIterator<InputImageType> it(image, region);
  for (float * w = m_Weights.get(); w != m_Weights.get() + m_NumberOfWeights; ++w)
  {
    double v = static_cast<double>(it.Get());
    if (convert)
    {
      v = std::max(0.0, muWater * (1.0 + v / 1000.0));
    }
    if (sumAsStored)
    {
      *w = static_cast<float>(v);
    }
    else
    {
      *w = v > threshold ? static_cast<float>(v - threshold) : 0.0f;
    }
    ++it;
  }

  // The bounding box [low, high) of the voxels with a non-zero weight: rays are clipped to it, which skips
  // the air around the patient (0 after the HU conversion) at no cost per voxel.
  long long unit = 1;
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_VoxelStride[d] = unit;
    unit *= m_GridSize[d];
    m_OccupiedLow[d] = m_GridSize[d];
    m_OccupiedHigh[d] = 0;
  }
  const float * weight = m_Weights.get();
  for (int z = 0; z < m_GridSize[2]; ++z)
  {
    for (int y = 0; y < m_GridSize[1]; ++y)
    {
      for (int x = 0; x < m_GridSize[0]; ++x, ++weight)
      {
        if (*weight != 0.0f)
        {
          const int index[3] = { x, y, z };
          for (unsigned int d = 0; d < 3; ++d)
          {
            m_OccupiedLow[d] = std::min(m_OccupiedLow[d], index[d]);
            m_OccupiedHigh[d] = std::max(m_OccupiedHigh[d], index[d] + 1);
          }
        }
      }
    }
  }
}

template <typename TInputImage, typename TCoordRep>
auto
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::GetRadius() const -> SizeType
{
  const InputImageType * input = this->GetInputImage();
  if (!input)
  {
    lfdrrExceptionMacro("Input image required!");
  }
  return input->GetLargestPossibleRegion().GetSize();
}

template <typename TInputImage, typename TCoordRep>
auto
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::Evaluate(const PointType & point) const -> OutputType
{
  const InputPointType source = m_Transform ? m_Transform->TransformPoint(m_FocalPoint) : m_FocalPoint;
  return static_cast<OutputType>(this->IntegrateRay(source, point));
}

template <typename TInputImage, typename TCoordRep>
auto
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::EvaluateAtContinuousIndex(
  const ContinuousIndexType & index) const -> OutputType
{
  PointType point;
  this->GetInputImage()->TransformContinuousIndexToPhysicalPoint(index, point);
  return this->Evaluate(point);
}

template <typename TInputImage, typename TCoordRep>
bool
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IsInsideVolume(const InputPointType & p) const
{
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double g =
      m_WorldToGrid[r][0] * p[0] + m_WorldToGrid[r][1] * p[1] + m_WorldToGrid[r][2] * p[2] + m_GridOffset[r];
    if (!(g >= 0.0 && g <= static_cast<double>(m_GridSize[r])))
    {
      return false;
    }
  }
  return true;
}

template <typename TInputImage, typename TCoordRep>
template <typename TVisitor>
inline void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::WalkCells(const double g0[3], const double dg[3],
                                                                        const double inverse[3], double aIn,
                                                                        double aOut, const int lo[3], const int hi[3],
                                                                        const long long stride[3], TVisitor && visit)
{
  constexpr double infinity = std::numeric_limits<double>::infinity();
  // Per axis: the parameter of the next plane crossing, its increment, the offset step and how many more cells
  // the ray may enter. Plain scalars, so that the loop below runs in registers.
  double    aNext[3];
  double    aStep[3];
  long long offsetStep[3];
  int       left[3];
  long long offset = 0;
  for (unsigned int r = 0; r < 3; ++r)
  {
    // The cell at the entry point; clamping settles entry points that rounding put on a neighbour's face.
    const double g = g0[r] + aIn * dg[r];
    const int    index = std::min(std::max(static_cast<int>(std::floor(g)), lo[r]), hi[r] - 1);
    if (dg[r] > 0.0)
    {
      aStep[r] = inverse[r];
      aNext[r] = (index + 1 - g0[r]) * inverse[r];
      offsetStep[r] = stride[r];
      left[r] = hi[r] - 1 - index;
    }
    else if (dg[r] < 0.0)
    {
      aStep[r] = -inverse[r];
      aNext[r] = (index - g0[r]) * inverse[r];
      offsetStep[r] = -stride[r];
      left[r] = index - lo[r];
    }
    else
    {
      aStep[r] = infinity;
      aNext[r] = infinity;
      offsetStep[r] = 0;
      left[r] = 0;
    }
    aNext[r] = std::max(aNext[r], aIn);
    offset += stride[r] * index;
  }
  // The axis the ray runs most along (the smallest parameter step) crosses most planes: its crossings are
  // walked in a tight inner loop until the next crossing of one of the two other axes.
  const unsigned int d = aStep[0] <= aStep[1] ? (aStep[0] <= aStep[2] ? 0 : 2) : (aStep[1] <= aStep[2] ? 1 : 2);
  const unsigned int m1 = d == 0 ? 1 : 0;
  const unsigned int m2 = d == 2 ? 1 : 2;
  double             ad = aNext[d], a1 = aNext[m1], a2 = aNext[m2];
  const double       sd = aStep[d], s1 = aStep[m1], s2 = aStep[m2];
  const long long    od = offsetStep[d], o1 = offsetStep[m1], o2 = offsetStep[m2];
  int                nd = left[d], n1 = left[m1], n2 = left[m2];
  double             a = aIn;
  for (;;)
  {
    const double limit = std::min(std::min(a1, a2), aOut);
    while (ad < limit)
    {
      visit(offset, a, ad);
      if (nd-- == 0)
      {
        return;
      }
      a = ad;
      ad += sd;
      offset += od;
    }
    if (limit >= aOut)
    {
      break;
    }
    if (a1 <= a2)
    {
      visit(offset, a, a1);
      if (n1-- == 0)
      {
        return;
      }
      a = a1;
      a1 += s1;
      offset += o1;
    }
    else
    {
      visit(offset, a, a2);
      if (n2-- == 0)
      {
        return;
      }
      a = a2;
      a2 += s2;
      offset += o2;
    }
  }
  visit(offset, a, aOut);
}

template <typename TInputImage, typename TCoordRep>
double
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IntegrateRay(const InputPointType & source,
                                                                           const InputPointType & target) const
{
  if (!m_Weights)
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

  // Clip the half-line g0 + a dg, a >= 0, to the box of the non-zero weights (outside it every weight is 0).
  double aMin = 0.0;
  double aMax = infinity;
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double lo = static_cast<double>(m_OccupiedLow[r]);
    const double hi = static_cast<double>(m_OccupiedHigh[r]);
    if (dg[r] == 0.0)
    {
      if (!(g0[r] >= lo && g0[r] < hi))
      {
        return 0.0;
      }
      continue;
    }
    double a0 = (lo - g0[r]) / dg[r];
    double a1 = (hi - g0[r]) / dg[r];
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

  double inverse[3];
  for (unsigned int r = 0; r < 3; ++r)
  {
    inverse[r] = dg[r] != 0.0 ? 1.0 / dg[r] : 0.0;
  }
  const int     zero[3] = { 0, 0, 0 };
  const float * w = m_Weights.get();
  // Two sums taken in turn halve the chain of dependent additions; the order is fixed, so results are too.
  double sum = 0.0;
  double other = 0.0;
  WalkCells(g0, dg, inverse, aMin, aMax, zero, m_GridSize, m_VoxelStride, [&](long long voxel, double a0, double a1) {
    sum += (a1 - a0) * w[voxel];
    std::swap(sum, other);
  });
  return (sum + other) * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Transform);
  os << indent << "FocalPoint: " << m_FocalPoint << std::endl;
  os << indent << "Threshold: " << m_Threshold << std::endl;
  os << indent << "SumStoredValues: " << (m_SumStoredValues ? "On" : "Off") << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "GridSize: [" << m_GridSize[0] << ", " << m_GridSize[1] << ", " << m_GridSize[2] << "]" << std::endl;
  os << indent << "NumberOfWeights: " << m_NumberOfWeights << std::endl;
  os << indent << "OccupiedBox: [" << m_OccupiedLow[0] << ", " << m_OccupiedLow[1] << ", " << m_OccupiedLow[2]
     << "] to [" << m_OccupiedHigh[0] << ", " << m_OccupiedHigh[1] << ", " << m_OccupiedHigh[2] << ")" << std::endl;
}
} // namespace itk

#endif
