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
#include "itkGradientCorrelationMeasure.h"
#include "itkLightFieldDRRCommon.h"
#include "itkTargetClones.h"

#include <algorithm>
#include <cmath>

namespace itk
{
namespace
{
constexpr int Lanes = 8; // the sums' lanes: pixel k of a run goes to lane k % 8

// Pixel *c's terms added to lane l of the sums (s[q][l]: q = b_i, b_j, a_i b_i, a_j b_j, b_i^2, b_j^2).
inline __attribute__((always_inline)) void
AddPixel(double (&s)[6][Lanes], int l, const float * c, std::ptrdiff_t w, double ai, double aj)
{
  double bi, bj;
  GradientCorrelationMeasure::Sobel(c, w, bi, bj);
  s[0][l] += bi;
  s[1][l] += bj;
  s[2][l] += ai * bi;
  s[3][l] += aj * bj;
  s[4][l] += bi * bi;
  s[5][l] += bj * bj;
}

// The DRR's sums along one run of n pixels from *c (ai, aj the radiograph's derivatives there) added to the
// lanes' sums. Eight lanes whatever the clone, and compiled without contraction (src/CMakeLists.txt): the
// AVX-512, AVX2 and baseline clones give the same bits.
LFDRR_TARGET_CLONES void
AddRunSums(const float * c, std::ptrdiff_t w, const double * ai, const double * aj, std::ptrdiff_t n,
           double (&sums)[6][Lanes])
{
  double s[6][Lanes];
  std::copy(&sums[0][0], &sums[0][0] + 6 * Lanes, &s[0][0]);
  std::ptrdiff_t k = 0;
  for (; k + Lanes <= n; k += Lanes)
  {
#pragma omp simd
    for (int l = 0; l < Lanes; ++l)
    {
      AddPixel(s, l, c + k + l, w, ai[k + l], aj[k + l]);
    }
  }
  for (int l = 0; k + l < n; ++l)
  {
    AddPixel(s, l, c + k + l, w, ai[k + l], aj[k + l]);
  }
  std::copy(&s[0][0], &s[0][0] + 6 * Lanes, &sums[0][0]);
}
} // namespace

std::vector<std::size_t>
GradientCorrelationMeasure::FindPixels(std::size_t width, std::size_t height, const unsigned char * used)
{
  std::vector<std::size_t> pixels;
  if (width < 3 || height < 3)
  {
    return pixels;
  }
  pixels.reserve((width - 2) * (height - 2));
  std::vector<unsigned char> column(width, 1); // column i of rows j-1, j, j+1 all used
  for (std::size_t j = 1; j + 1 < height; ++j)
  {
    if (used)
    {
      const unsigned char * above = used + (j - 1) * width;
      for (std::size_t i = 0; i < width; ++i)
      {
        column[i] = (above[i] != 0) & (above[i + width] != 0) & (above[i + 2 * width] != 0);
      }
    }
    for (std::size_t i = 1; i + 1 < width; ++i)
    {
      if (column[i - 1] && column[i] && column[i + 1])
      {
        pixels.push_back(i + j * width);
      }
    }
  }
  return pixels;
}

void
GradientCorrelationMeasure::SetRadiograph(const float * a, std::size_t width, std::size_t height,
                                          const unsigned char * used)
{
  if (width < 3 || height < 3)
  {
    lfdrrExceptionMacro("gradient correlation needs images of at least 3x3 pixels, not " << width << "x" << height);
  }
  Superclass::SetRadiograph(a, width, height, used);
  m_Pixels = FindPixels(width, height, used);
  if (m_Pixels.empty())
  {
    lfdrrExceptionMacro("gradient correlation needs a pixel whose 3x3 neighbourhood is in the radiograph and in "
                        "the mask; there is none");
  }
  m_RadiographI.resize(m_Pixels.size());
  m_RadiographJ.resize(m_Pixels.size());
  GradientSums sums;
  m_Runs.clear();
  for (std::size_t m = 0; m < m_Pixels.size(); ++m)
  {
    Sobel(a + m_Pixels[m], static_cast<std::ptrdiff_t>(width), m_RadiographI[m], m_RadiographJ[m]);
    const double x[2] = { m_RadiographI[m], m_RadiographJ[m] };
    sums.Add(x, x);
    if (m > 0 && m_Pixels[m] == m_Pixels[m - 1] + 1) // FindPixels never joins two rows: a row's last and first
    {                                                // columns are not gradient pixels
      ++m_Runs.back().second;
    }
    else
    {
      m_Runs.emplace_back(m, 1);
    }
  }
  for (int d = 0; d < 2; ++d)
  {
    m_RadiographSum[d] = sums.sa[d];
    m_RadiographSumOfSquares[d] = sums.saa[d];
  }
}

double
GradientCorrelationMeasure::Evaluate(const float * b, double, double) const
{
  // One pass over the pixels, no allocation: the DRR's derivatives are summed as they are computed (this runs
  // at every evaluation; the radiograph's derivatives and sums were computed once). Along a run the loads are
  // contiguous and the sums go to eight SIMD lanes, added in a fixed order: the same value on every run, thread
  // count and processor.
  const auto w = static_cast<std::ptrdiff_t>(m_Width);
  double     lanes[6][Lanes] = {};
  for (const auto & run : m_Runs)
  {
    AddRunSums(b + m_Pixels[run.first],
               w,
               m_RadiographI.data() + run.first,
               m_RadiographJ.data() + run.first,
               static_cast<std::ptrdiff_t>(run.second),
               lanes);
  }
  double total[6] = {};
  for (int q = 0; q < 6; ++q)
  {
    for (int l = 0; l < Lanes; ++l)
    {
      total[q] += lanes[q][l];
    }
  }
  GradientSums sums;
  for (int d = 0; d < 2; ++d)
  {
    sums.sa[d] = m_RadiographSum[d];
    sums.saa[d] = m_RadiographSumOfSquares[d];
    sums.sb[d] = total[d];
    sums.sab[d] = total[2 + d];
    sums.sbb[d] = total[4 + d];
  }
  // NCC with the means subtracted; an image without variance correlates with nothing.
  return -sums.Correlation(static_cast<double>(m_Pixels.size()));
}

void
GradientCorrelationMeasure::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfGradientPixels: " << m_Pixels.size() << std::endl;
}
} // namespace itk
