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
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::ExactRayCastInterpolateImageFunction() = default;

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
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetCTRegion(const CTRegion & region)
{
  region.Verify(this->GetInputImage());
  if (region != m_CTRegion)
  {
    m_CTRegion = region;
    this->Initialize();
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetVectorised(bool on)
{
  if (on != m_Vectorised)
  {
    m_Vectorised = on;
    if (m_Volume)
    {
      m_Volume->SetVectorised(on);
    }
    this->Modified();
  }
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::SetInputImage(const InputImageType * image)
{
  if (image)
  {
    m_CTRegion.Verify(image);
  }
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
    m_Volume = nullptr;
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

  // The weights, then the box of the non-zero ones (rays are clipped to it), which alone is stored. The region's
  // window and box are applied here, once: a voxel outside them weighs 0, and the walk tests nothing per sample.
  const double   threshold = m_Threshold;
  const double   muWater = m_WaterAttenuation;
  const bool     convert = m_ConvertHUToAttenuation;
  const bool     sumAsStored = m_SumStoredValues || threshold == -std::numeric_limits<double>::infinity();
  const CTRegion ctRegion = m_CTRegion;
  const bool     window = ctRegion.HasWindow();
  const bool     boxed = ctRegion.HasBox && ctRegion.BoxMode == CTRegion::BoxModeEnum::Inside;
  auto           valueOf = [=](double v) {
    if (window && !ctRegion.InWindow(v))
    {
      return 0.0f;
    }
    if (convert)
    {
      v = std::max(0.0, muWater * (1.0 + v / 1000.0));
    }
    if (sumAsStored)
    {
      return static_cast<float>(v);
    }
    return v > threshold ? static_cast<float>(v - threshold) : 0.0f;
  };
  // The world centre of voxel (x, y, z) of the buffered region: base + x cx + y cy + z cz.
  double base[3], column[3][3];
  {
    const auto & direction = image->GetDirection();
    for (unsigned int r = 0; r < 3; ++r)
    {
      base[r] = origin[r];
      for (unsigned int c = 0; c < 3; ++c)
      {
        column[c][r] = direction[r][c] * spacing[c];
        base[r] += column[c][r] * static_cast<double>(start[c]);
      }
    }
  }
  auto weightOf = [&](double v, int x, int y, int z) {
    if (boxed)
    {
      double p[3];
      for (unsigned int r = 0; r < 3; ++r)
      {
        p[r] = base[r] + column[0][r] * x + column[1][r] * y + column[2][r] * z;
      }
      const double w = ctRegion.Weight(p);
      if (w != 1.0)
      {
        return static_cast<float>(w * valueOf(v));
      }
    }
    return valueOf(v);
  };
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_OccupiedLow[d] = m_GridSize[d];
    m_OccupiedHigh[d] = 0;
  }
  {
    ImageRegionConstIterator<InputImageType> it(image, region);
    for (int z = 0; z < m_GridSize[2]; ++z)
    {
      for (int y = 0; y < m_GridSize[1]; ++y)
      {
        for (int x = 0; x < m_GridSize[0]; ++x, ++it)
        {
          if (weightOf(static_cast<double>(it.Get()), x, y, z) != 0.0f)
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
  int boxSize[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    boxSize[d] = std::max(0, m_OccupiedHigh[d] - m_OccupiedLow[d]);
  }
  m_Volume = AttenuationVolume::New();
  m_Volume->SetVectorised(m_Vectorised);
  m_Volume->Allocate(m_OccupiedLow, boxSize);
  if (boxSize[0] > 0 && boxSize[1] > 0 && boxSize[2] > 0)
  {
    typename InputImageType::RegionType box;
    for (unsigned int d = 0; d < 3; ++d)
    {
      box.SetIndex(d, start[d] + m_OccupiedLow[d]);
      box.SetSize(d, static_cast<SizeValueType>(boxSize[d]));
    }
    ImageRegionConstIterator<InputImageType> it(image, box);
    for (int z = 0; z < boxSize[2]; ++z)
    {
      for (int y = 0; y < boxSize[1]; ++y)
      {
        float * w = m_Volume->GetRow(y, z);
        for (int x = 0; x < boxSize[0]; ++x, ++it)
        {
          w[x] =
            weightOf(static_cast<double>(it.Get()), m_OccupiedLow[0] + x, m_OccupiedLow[1] + y, m_OccupiedLow[2] + z);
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
  const InputPointType source = this->GetMovedFocalPoint();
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
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::ToGrid(const InputPointType & source,
                                                                     const InputPointType & target, double g0[3],
                                                                     double dg[3]) const
{
  const double d[3] = { target[0] - source[0], target[1] - source[1], target[2] - source[2] };
  for (unsigned int r = 0; r < 3; ++r)
  {
    g0[r] = m_WorldToGrid[r][0] * source[0] + m_WorldToGrid[r][1] * source[1] + m_WorldToGrid[r][2] * source[2] +
            m_GridOffset[r];
    dg[r] = m_WorldToGrid[r][0] * d[0] + m_WorldToGrid[r][1] * d[1] + m_WorldToGrid[r][2] * d[2];
  }
}

template <typename TInputImage, typename TCoordRep>
double
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IntegrateRay(const InputPointType & source,
                                                                           const InputPointType & target) const
{
  if (!m_Volume)
  {
    return 0.0;
  }
  double g0[3], dg[3];
  this->ToGrid(source, target, g0, dg);
  const double d[3] = { target[0] - source[0], target[1] - source[1], target[2] - source[2] };
  return m_Volume->Integrate(g0, dg) * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::IntegrateRays(const InputPointType & source,
                                                                            const InputPointType * targets,
                                                                            unsigned int n, double * out) const
{
  if (!m_Volume)
  {
    std::fill(out, out + n, 0.0);
    return;
  }
  constexpr unsigned int chunk = 64;
  double                 g0[3 * chunk], dg[3 * chunk], length[chunk];
  for (unsigned int first = 0; first < n; first += chunk)
  {
    const unsigned int count = std::min(chunk, n - first);
    for (unsigned int i = 0; i < count; ++i)
    {
      const InputPointType & target = targets[first + i];
      this->ToGrid(source, target, g0 + 3 * i, dg + 3 * i);
      const double d[3] = { target[0] - source[0], target[1] - source[1], target[2] - source[2] };
      length[i] = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    }
    m_Volume->IntegratePacket(g0, dg, count, out + first);
    for (unsigned int i = 0; i < count; ++i)
    {
      out[first + i] *= length[i];
    }
  }
}

template <typename TInputImage, typename TCoordRep>
void
ExactRayCastInterpolateImageFunction<TInputImage, TCoordRep>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Threshold: " << m_Threshold << std::endl;
  os << indent << "SumStoredValues: " << (m_SumStoredValues ? "On" : "Off") << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "CTRegion: " << m_CTRegion.Describe() << std::endl;
  os << indent << "Vectorised: " << (m_Vectorised ? "On" : "Off")
     << (AttenuationVolume::ProcessorHasPacketWalk() ? "" : " (no AVX-512 here: scalar walk)") << std::endl;
  os << indent << "GridSize: [" << m_GridSize[0] << ", " << m_GridSize[1] << ", " << m_GridSize[2] << "]" << std::endl;
  os << indent << "OccupiedBox: [" << m_OccupiedLow[0] << ", " << m_OccupiedLow[1] << ", " << m_OccupiedLow[2]
     << "] to [" << m_OccupiedHigh[0] << ", " << m_OccupiedHigh[1] << ", " << m_OccupiedHigh[2] << ")" << std::endl;
}
} // namespace itk

#endif
