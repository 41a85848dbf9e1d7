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
#include "itkPatchGradientCorrelationMeasure.h"
#include "itkGradientCorrelationMeasure.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace itk
{
void
PatchGradientCorrelationMeasure::Smooth(const float * image, std::vector<float> & out) const
{
  const std::size_t w = m_X1 - m_X0, h = m_Y1 - m_Y0;
  const auto        r = static_cast<std::ptrdiff_t>(m_Kernel.size()) - 1;
  // The image times the used mask on the box (zero outside it: nothing there is used), then rows, then columns.
  std::vector<float> masked(w * h), rows(w * h);
  for (std::size_t y = 0; y < h; ++y)
  {
    const std::size_t row = (y + m_Y0) * m_Width + m_X0;
    for (std::size_t x = 0; x < w; ++x)
    {
      masked[x + y * w] = (!m_Used || m_Used[row + x]) ? image[row + x] : 0.0f;
    }
  }
  const auto W = static_cast<std::ptrdiff_t>(w), H = static_cast<std::ptrdiff_t>(h);
  for (std::ptrdiff_t y = 0; y < H; ++y)
  {
    const float * in = masked.data() + y * W;
    for (std::ptrdiff_t x = 0; x < W; ++x)
    {
      double s = m_Kernel[0] * in[x];
      for (std::ptrdiff_t k = 1; k <= r; ++k)
      {
        s += m_Kernel[k] * ((x - k >= 0 ? in[x - k] : 0.0f) + (x + k < W ? in[x + k] : 0.0f));
      }
      rows[x + y * W] = static_cast<float>(s);
    }
  }
  out.assign(w * h, 0.0f);
  for (std::ptrdiff_t y = 0; y < H; ++y)
  {
    for (std::ptrdiff_t x = 0; x < W; ++x)
    {
      double s = m_Kernel[0] * rows[x + y * W];
      for (std::ptrdiff_t k = 1; k <= r; ++k)
      {
        s += m_Kernel[k] * ((y - k >= 0 ? rows[x + (y - k) * W] : 0.0f) + (y + k < H ? rows[x + (y + k) * W] : 0.0f));
      }
      const float weight = m_Weight.empty() ? 1.0f : m_Weight[x + y * W];
      out[x + y * W] = weight > 0.0f ? static_cast<float>(s / weight) : 0.0f;
    }
  }
}

void
PatchGradientCorrelationMeasure::SetRadiograph(const float * a, std::size_t width, std::size_t height,
                                               const unsigned char * used)
{
  if (width < 3 || height < 3)
  {
    lfdrrExceptionMacro("patch gradient correlation needs images of at least 3x3 pixels, not " << width << "x"
                                                                                               << height);
  }
  Superclass::SetRadiograph(a, width, height, used);
  const auto pixels = GradientCorrelationMeasure::FindPixels(width, height, used);
  if (pixels.empty())
  {
    lfdrrExceptionMacro("patch gradient correlation needs a pixel whose 3x3 neighbourhood is in the radiograph and "
                        "in the mask; there is none");
  }
  // The box of the pixels compared and their neighbours.
  m_X0 = width;
  m_Y0 = height;
  m_X1 = m_Y1 = 0;
  for (const std::size_t p : pixels)
  {
    m_X0 = std::min(m_X0, p % width - 1);
    m_X1 = std::max(m_X1, p % width + 2);
    m_Y0 = std::min(m_Y0, p / width - 1);
    m_Y1 = std::max(m_Y1, p / width + 2);
  }
  const std::size_t boxWidth = m_X1 - m_X0;
  // The Gaussian's half and the smoothed mask, the normalised convolution's denominator.
  m_Kernel.assign(1, 1.0);
  m_Weight.clear();
  if (m_Sigma > 0.0)
  {
    const int r = static_cast<int>(std::ceil(3.0 * m_Sigma));
    m_Kernel.resize(r + 1);
    double sum = 0.0;
    for (int k = 0; k <= r; ++k)
    {
      m_Kernel[k] = std::exp(-0.5 * k * k / (m_Sigma * m_Sigma));
      sum += (k ? 2.0 : 1.0) * m_Kernel[k];
    }
    for (auto & k : m_Kernel)
    {
      k /= sum;
    }
    std::vector<float> ones(width * height, 1.0f);
    std::vector<float> weight;
    Smooth(ones.data(), weight); // m_Weight empty: divides by nothing
    m_Weight = weight;
  }
  // The patches, on a grid from the box's corner; a patch counts with a quarter of its pixels or more.
  const std::size_t                               side = m_PatchSize;
  std::map<std::size_t, std::vector<std::size_t>> patches; // patch index (row-major on the grid) -> box offsets
  const std::size_t                               columns = (boxWidth + side - 1) / side;
  for (const std::size_t p : pixels)
  {
    const std::size_t x = p % width - m_X0, y = p / width - m_Y0;
    patches[(x / side) + (y / side) * columns].push_back(x + y * boxWidth);
  }
  const std::size_t least = std::max<std::size_t>(9, side * side / 4);
  m_Pixels.clear();
  m_PatchStart.assign(1, 0);
  for (const auto & patch : patches)
  {
    if (patch.second.size() >= least)
    {
      m_Pixels.insert(m_Pixels.end(), patch.second.begin(), patch.second.end());
      m_PatchStart.push_back(m_Pixels.size());
    }
  }
  if (m_Pixels.empty())
  {
    // No patch holds enough pixels (a narrow shadow on a coarse pyramid level): the pixels are one patch, GC of
    // the smoothed images.
    m_Pixels.clear();
    for (const auto & patch : patches)
    {
      m_Pixels.insert(m_Pixels.end(), patch.second.begin(), patch.second.end());
    }
    m_PatchStart = { 0, m_Pixels.size() };
  }
  std::vector<float> smooth;
  Smooth(a, smooth);
  m_RadiographI.resize(m_Pixels.size());
  m_RadiographJ.resize(m_Pixels.size());
  for (std::size_t m = 0; m < m_Pixels.size(); ++m)
  {
    GradientCorrelationMeasure::Sobel(
      smooth.data() + m_Pixels[m], static_cast<std::ptrdiff_t>(boxWidth), m_RadiographI[m], m_RadiographJ[m]);
  }
}

std::vector<double>
PatchGradientCorrelationMeasure::EvaluatePatches(const float * b) const
{
  std::vector<float> smooth;
  Smooth(b, smooth);
  const auto          w = static_cast<std::ptrdiff_t>(m_X1 - m_X0);
  std::vector<double> values(this->GetNumberOfPatches());
  for (std::size_t p = 0; p < values.size(); ++p)
  {
    GradientCorrelationMeasure::GradientSums sums;
    for (std::size_t m = m_PatchStart[p]; m < m_PatchStart[p + 1]; ++m)
    {
      double bi, bj;
      GradientCorrelationMeasure::Sobel(smooth.data() + m_Pixels[m], w, bi, bj);
      const double x[2] = { m_RadiographI[m], m_RadiographJ[m] }, y[2] = { bi, bj };
      sums.Add(x, y);
    }
    values[p] = sums.Correlation(static_cast<double>(m_PatchStart[p + 1] - m_PatchStart[p]));
  }
  return values;
}

double
PatchGradientCorrelationMeasure::Evaluate(const float * b, double, double) const
{
  auto              values = this->EvaluatePatches(b);
  const std::size_t n = values.size();
  if (n == 0)
  {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const auto drop = static_cast<std::size_t>(std::floor(m_TrimFraction * n));
  double     sum = 0.0;
  for (std::size_t k = drop; k < n - drop; ++k)
  {
    sum += values[k];
  }
  return -sum / static_cast<double>(n - 2 * drop);
}

SizeValueType
PatchGradientCorrelationMeasure::GetNumberOfComparedPixels() const
{
  return static_cast<SizeValueType>(m_Pixels.size());
}

void
PatchGradientCorrelationMeasure::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "PatchSize: " << m_PatchSize << std::endl;
  os << indent << "Sigma: " << m_Sigma << std::endl;
  os << indent << "TrimFraction: " << m_TrimFraction << std::endl;
  os << indent << "NumberOfPatches: " << this->GetNumberOfPatches() << std::endl;
}
} // namespace itk
