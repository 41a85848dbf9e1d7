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
  for (std::size_t j = 1; j + 1 < height; ++j)
  {
    for (std::size_t i = 1; i + 1 < width; ++i)
    {
      bool inside = true;
      if (used)
      {
        for (std::size_t k = 0; k < 9 && inside; ++k)
        {
          inside = used[(i + k % 3 - 1) + (j + k / 3 - 1) * width] != 0;
        }
      }
      if (inside)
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
  for (std::size_t m = 0; m < m_Pixels.size(); ++m)
  {
    Sobel(a + m_Pixels[m], static_cast<std::ptrdiff_t>(width), m_RadiographI[m], m_RadiographJ[m]);
  }
}

double
GradientCorrelationMeasure::Evaluate(const float * b, double, double) const
{
  // One pass over the pixels, no allocation: the DRR's derivatives are summed as they are computed (this runs
  // at every evaluation; the radiograph's derivatives were computed once).
  const std::size_t n = m_Pixels.size();
  GradientSums      sums;
  for (std::size_t m = 0; m < n; ++m)
  {
    double bi, bj;
    Sobel(b + m_Pixels[m], static_cast<std::ptrdiff_t>(m_Width), bi, bj);
    const double x[2] = { m_RadiographI[m], m_RadiographJ[m] }, y[2] = { bi, bj };
    sums.Add(x, y);
  }
  // NCC with the means subtracted; an image without variance correlates with nothing.
  return -sums.Correlation(static_cast<double>(n));
}

void
GradientCorrelationMeasure::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfGradientPixels: " << m_Pixels.size() << std::endl;
}
} // namespace itk
