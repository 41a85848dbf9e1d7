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
#include "itkMutualInformationMeasure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace itk
{
namespace
{
// A value's bin (the lower of the two it is shared by) and its weight towards the upper one.
inline void
Place(double x, unsigned int bins, unsigned int & index, double & weight)
{
  x = std::min(std::max(x, 0.0), bins - 1.0);
  index = std::min(static_cast<unsigned int>(x), bins - 2);
  weight = x - index;
}

// The radiograph's range over the used pixels: its bins start at aLow, aScale bins a unit.
template <typename TUsed>
void
RadiographBins(const float * a, std::size_t n, TUsed used, unsigned int bins, double & aLow, double & aScale)
{
  float aMin = std::numeric_limits<float>::max(), aMax = std::numeric_limits<float>::lowest();
  for (std::size_t k = 0; k < n; ++k)
  {
    if (used(k))
    {
      aMin = std::min(aMin, a[k]);
      aMax = std::max(aMax, a[k]);
    }
  }
  aLow = aMin;
  aScale = (bins - 1) / std::max(1e-12, static_cast<double>(aMax) - aLow);
}

// -MI of the joint histogram (counts over `count` pixels).
double
NegatedMutualInformationOf(std::vector<double> & joint, std::size_t count, unsigned int bins)
{
  std::vector<double> pa(bins, 0.0), pb(bins, 0.0);
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      joint[i * bins + j] /= count;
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

template <typename TUsed>
double
NegatedMutualInformation(const float * a, const float * b, std::size_t n, TUsed used, std::size_t count, double bLow,
                         double bHigh, unsigned int bins)
{
  double aLow, aScale;
  RadiographBins(a, n, used, bins, aLow, aScale);
  const double        bScale = (bins - 1) / std::max(1e-12, bHigh - bLow);
  std::vector<double> joint(bins * bins, 0.0);
  for (std::size_t k = 0; k < n; ++k)
  {
    if (!used(k))
    {
      continue;
    }
    unsigned int ia, ib;
    double       wa, wb;
    Place((a[k] - aLow) * aScale, bins, ia, wa);
    Place((b[k] - bLow) * bScale, bins, ib, wb);
    double * row = &joint[ia * bins + ib];
    row[0] += (1 - wa) * (1 - wb);
    row[1] += (1 - wa) * wb;
    row[bins] += wa * (1 - wb);
    row[bins + 1] += wa * wb;
  }
  return NegatedMutualInformationOf(joint, count, bins);
}
} // namespace

void
MutualInformationMeasure::SetRadiograph(const float * a, std::size_t width, std::size_t height,
                                        const unsigned char * used)
{
  Superclass::SetRadiograph(a, width, height, used);
  // The same bins and weights as the radiograph's in NegatedMutualInformation, made once.
  const std::size_t  n = width * height;
  const unsigned int bins = this->GetNumberOfHistogramBins();
  const auto         isUsed = [used](std::size_t k) { return !used || used[k] != 0; };
  double             aLow, aScale;
  RadiographBins(a, n, isUsed, bins, aLow, aScale);
  m_Pixels.clear();
  m_Cells.clear();
  m_Weights.clear();
  m_Pixels.reserve(m_NumberOfUsedPixels);
  m_Cells.reserve(m_NumberOfUsedPixels);
  m_Weights.reserve(m_NumberOfUsedPixels);
  for (std::size_t k = 0; k < n; ++k)
  {
    if (isUsed(k))
    {
      unsigned int ia;
      double       wa;
      Place((a[k] - aLow) * aScale, bins, ia, wa);
      m_Pixels.push_back(static_cast<std::uint32_t>(k));
      m_Cells.push_back(ia * bins);
      m_Weights.push_back(wa);
    }
  }
  m_BinnedWith = bins;
}

double
MutualInformationMeasure::Evaluate(const float * b, double bLow, double bHigh) const
{
  const std::size_t  n = m_Width * m_Height;
  const unsigned int bins = this->GetNumberOfHistogramBins();
  if (bins == m_BinnedWith)
  {
    // The radiograph binned once (SetRadiograph): the same sums in the same order, the DRR binned here.
    const double        bScale = (bins - 1) / std::max(1e-12, bHigh - bLow);
    std::vector<double> joint(bins * bins, 0.0);
    const std::size_t   count = m_Pixels.size();
    for (std::size_t p = 0; p < count; ++p)
    {
      const double wa = m_Weights[p];
      unsigned int ib;
      double       wb;
      Place((b[m_Pixels[p]] - bLow) * bScale, bins, ib, wb);
      double * row = &joint[m_Cells[p] + ib];
      row[0] += (1 - wa) * (1 - wb);
      row[1] += (1 - wa) * wb;
      row[bins] += wa * (1 - wb);
      row[bins + 1] += wa * wb;
    }
    return NegatedMutualInformationOf(joint, m_NumberOfUsedPixels, bins);
  }
  if (!m_Used)
  {
    return NegatedMutualInformation(
      m_Radiograph, b, n, [](std::size_t) { return true; }, n, bLow, bHigh, bins);
  }
  const unsigned char * used = m_Used;
  return NegatedMutualInformation(
    m_Radiograph, b, n, [used](std::size_t k) { return used[k] != 0; }, m_NumberOfUsedPixels, bLow, bHigh, bins);
}
} // namespace itk
