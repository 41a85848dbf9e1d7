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

#include <cmath>

namespace itk
{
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
  // contiguous and the sums go to SIMD lanes, added in a fixed order: the same value on every run.
  const auto w = static_cast<std::ptrdiff_t>(m_Width);
  double     sbi = 0, sbj = 0, sabi = 0, sabj = 0, sbbi = 0, sbbj = 0;
  for (const auto & run : m_Runs)
  {
    const float *  c = b + m_Pixels[run.first];
    const double * ai = m_RadiographI.data() + run.first;
    const double * aj = m_RadiographJ.data() + run.first;
    const auto     n = static_cast<std::ptrdiff_t>(run.second);
#pragma omp simd reduction(+ : sbi, sbj, sabi, sabj, sbbi, sbbj)
    for (std::ptrdiff_t k = 0; k < n; ++k)
    {
      double bi, bj;
      Sobel(c + k, w, bi, bj);
      sbi += bi;
      sbj += bj;
      sabi += ai[k] * bi;
      sabj += aj[k] * bj;
      sbbi += bi * bi;
      sbbj += bj * bj;
    }
  }
  GradientSums sums;
  for (int d = 0; d < 2; ++d)
  {
    sums.sa[d] = m_RadiographSum[d];
    sums.saa[d] = m_RadiographSumOfSquares[d];
  }
  sums.sb[0] = sbi;
  sums.sb[1] = sbj;
  sums.sab[0] = sabi;
  sums.sab[1] = sabj;
  sums.sbb[0] = sbbi;
  sums.sbb[1] = sbbj;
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
