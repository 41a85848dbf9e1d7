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
#include <cstdlib>
#include <limits>
#include <new>
#include <sys/mman.h>

namespace itk {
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
  // where the system allows: far fewer TLB misses than with 4 KiB pages.
  m_NumberOfWeights = region.GetNumberOfPixels();
  {
    constexpr std::size_t hugePage = std::size_t{ 1 } << 21;
    const std::size_t     bytes = (m_NumberOfWeights * sizeof(float) + hugePage - 1) / hugePage * hugePage;
    void *                memory = nullptr;
    if (posix_memalign(&memory, hugePage, bytes) != 0)
    {
      throw std::bad_alloc();
    }
#if defined(MADV_HUGEPAGE)
    madvise(memory, bytes, MADV_HUGEPAGE);
#endif
    m_Weights.reset(static_cast<float *>(memory));
  }
  const double                             threshold = m_Threshold;
  const double                             muWater = m_WaterAttenuation;
  const bool                               convert = m_ConvertHUToAttenuation;
  const bool                               sumAsStored = threshold == -std::numeric_limits<double>::infinity();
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

  // Which blocks of BlockSize^3 voxels hold any non-zero weight (air converts to 0 and is skipped).
  long long unit = 1;
  long long blockUnit = 1;
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_BlockGridSize[d] = (m_GridSize[d] + static_cast<int>(BlockSize) - 1) / static_cast<int>(BlockSize);
    m_VoxelStride[d] = unit;
    m_BlockStride[d] = blockUnit;
    unit *= m_GridSize[d];
    blockUnit *= m_BlockGridSize[d];
  }
  m_BlockOccupied.assign(static_cast<std::size_t>(blockUnit), 0);
  std::size_t k = 0;
  for (int z = 0; z < m_GridSize[2]; ++z)
  {
    for (int y = 0; y < m_GridSize[1]; ++y)
    {
      const long long row = (z / BlockSize) * m_BlockStride[2] + (y / BlockSize) * m_BlockStride[1];
      for (int x = 0; x < m_GridSize[0]; ++x, ++k)
      {
        if (m_Weights[k] != 0.0f)
        {
          m_BlockOccupied[row + x / BlockSize] = 1;
        }
      }
    }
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
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::WalkCells(const double    g0[3],
                                                                               const double    dg[3],
                                                                               const double    inverse[3],
                                                                               double          aIn,
                                                                               double          aOut,
                                                                               const int       lo[3],
                                                                               const int       hi[3],
                                                                               const long long stride[3],
                                                                               TVisitor &&     visit)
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
  double          ax = aNext[0], ay = aNext[1], az = aNext[2];
  const double    sx = aStep[0], sy = aStep[1], sz = aStep[2];
  const long long ox = offsetStep[0], oy = offsetStep[1], oz = offsetStep[2];
  int             nx = left[0], ny = left[1], nz = left[2];
  double          a = aIn;
  for (;;)
  {
    if (ax <= ay && ax <= az)
    {
      if (ax >= aOut)
      {
        break;
      }
      visit(offset, a, ax);
      if (nx-- == 0)
      {
        return;
      }
      a = ax;
      ax += sx;
      offset += ox;
    }
    else if (ay <= az)
    {
      if (ay >= aOut)
      {
        break;
      }
      visit(offset, a, ay);
      if (ny-- == 0)
      {
        return;
      }
      a = ay;
      ay += sy;
      offset += oy;
    }
    else
    {
      if (az >= aOut)
      {
        break;
      }
      visit(offset, a, az);
      if (nz-- == 0)
      {
        return;
      }
      a = az;
      az += sz;
      offset += oz;
    }
  }
  visit(offset, a, aOut);
}

template <typename TInputImage, typename TCoordRep>
double
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IntegrateRay(const InputPointType & source,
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

  double inverse[3];
  for (unsigned int r = 0; r < 3; ++r)
  {
    inverse[r] = dg[r] != 0.0 ? 1.0 / dg[r] : 0.0;
  }
  // Air before the first and after the last occupied block of BlockSize^3 voxels is skipped: a walk on the
  // block grid finds that span, and the voxel walk covers it exactly, so the sum is unchanged.
  const double b = static_cast<double>(BlockSize);
  const double h0[3] = { g0[0] / b, g0[1] / b, g0[2] / b };
  const double dh[3] = { dg[0] / b, dg[1] / b, dg[2] / b };
  const double hInverse[3] = { inverse[0] * b, inverse[1] * b, inverse[2] * b };
  const int    zero[3] = { 0, 0, 0 };
  double       aFirst = aMax;
  double       aLast = aMin;
  WalkCells(
    h0, dh, hInverse, aMin, aMax, zero, m_BlockGridSize, m_BlockStride, [&](long long block, double a0, double a1) {
      if (m_BlockOccupied[block])
      {
        aFirst = std::min(aFirst, a0);
        aLast = a1;
      }
    });
  if (!(aFirst < aLast))
  {
    return 0.0;
  }
  const float * w = m_Weights.get();
  double        sum = 0.0;
  WalkCells(
    g0, dg, inverse, aFirst, aLast, zero, m_GridSize, m_VoxelStride, [&](long long voxel, double a0, double a1) {
      sum += (a1 - a0) * w[voxel];
    });
  return sum * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

template <typename TInputImage, typename TCoordRep>
void
SiddonJacobsRayCastInterpolateImageFunction<TInputImage, TCoordRep>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Transform);
  os << indent << "FocalPoint: " << m_FocalPoint << std::endl;
  os << indent << "Threshold: " << m_Threshold << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "GridSize: [" << m_GridSize[0] << ", " << m_GridSize[1] << ", " << m_GridSize[2] << "]" << std::endl;
}
} // namespace itk

#endif
