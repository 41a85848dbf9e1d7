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
#ifndef itkGradientCorrelationMeasure_h
#define itkGradientCorrelationMeasure_h

#include "itkSimilarityMeasure.h"

#include <cmath>
#include <utility>
#include <vector>

namespace itk
{
/** \class GradientCorrelationMeasure
 * \brief The negated gradient correlation \f$-\frac{1}{2}(\mathrm{NCC}(\partial_i f, \partial_i g) +
 * \mathrm{NCC}(\partial_j f, \partial_j g))\f$ of the 3 x 3 Sobel derivatives, at the pixels whose whole 3 x 3
 * neighbourhood is in the image and used (Penney et al. 1998). It compares edges, so what the CT lacks (a couch, a
 * table, scatter) weighs little. The radiograph's derivatives and their sums are computed once, in SetRadiograph();
 * each evaluation sums the DRR's as they are computed, along runs of a row's pixels in SIMD lanes (a fixed order:
 * the same value on every run and thread count), without allocating. In [-1, 1].
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT GradientCorrelationMeasure : public SimilarityMeasure
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(GradientCorrelationMeasure);

  using Self = GradientCorrelationMeasure;
  using Superclass = SimilarityMeasure;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(GradientCorrelationMeasure, SimilarityMeasure);

  void
  SetRadiograph(const float * a, std::size_t width, std::size_t height, const unsigned char * used) override;
  double
  Evaluate(const float * b, double bLow, double bHigh) const override;
  double
  GetSupremum() const override
  {
    return 1.0;
  }
  /** right fits 0.66-0.78, wrong images 0.10-0.17 (docs/RELIABILITY.md). */
  double
  GetWeakSimilarity() const override
  {
    return 0.35;
  }
  SizeValueType
  GetNumberOfComparedPixels() const override
  {
    return static_cast<SizeValueType>(m_Pixels.size());
  }
  bool
  NeedsRows() const override
  {
    return true;
  }

  /** The pixels whose whole 3 x 3 neighbourhood is in a width x height image and used (nullptr: every pixel). */
  static std::vector<std::size_t>
  FindPixels(std::size_t width, std::size_t height, const unsigned char * used);

  /** The 3 x 3 Sobel derivatives along i and j at the pixel *c of an image `w` pixels wide. */
  static void
  Sobel(const float * c, std::ptrdiff_t w, double & di, double & dj)
  {
    di = (c[1 - w] + 2.0 * c[1] + c[1 + w]) - (c[-1 - w] + 2.0 * c[-1] + c[w - 1]);
    dj = (c[w - 1] + 2.0 * c[w] + c[w + 1]) - (c[-1 - w] + 2.0 * c[-w] + c[1 - w]);
  }

  /** The running sums of the normalised cross-correlation of two images' derivatives along i and along j: Add()
   * each pixel's gradients, x of the radiograph and y of the DRR; Correlation() their mean over the two axes (an
   * axis without variance counts 0). */
  struct GradientSums
  {
    double sa[2] = { 0, 0 }, sb[2] = { 0, 0 }, sab[2] = { 0, 0 }, saa[2] = { 0, 0 }, sbb[2] = { 0, 0 };
    void
    Add(const double x[2], const double y[2])
    {
      for (int d = 0; d < 2; ++d)
      {
        sa[d] += x[d];
        sb[d] += y[d];
        sab[d] += x[d] * y[d];
        saa[d] += x[d] * x[d];
        sbb[d] += y[d] * y[d];
      }
    }
    /** Over n pixels, the means subtracted. */
    double
    Correlation(double n) const
    {
      double c = 0.0;
      for (int d = 0; d < 2; ++d)
      {
        const double cov = sab[d] - sa[d] * sb[d] / n;
        const double va = saa[d] - sa[d] * sa[d] / n;
        const double vb = sbb[d] - sb[d] * sb[d] / n;
        c += va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
      }
      return 0.5 * c;
    }
  };

protected:
  GradientCorrelationMeasure() = default;
  ~GradientCorrelationMeasure() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  std::vector<std::size_t> m_Pixels;
  std::vector<double>      m_RadiographI;
  std::vector<double>      m_RadiographJ;
  // m_Pixels as runs of consecutive pixels of a row (first pixel's index into m_Pixels, length): each run's
  // derivatives are contiguous loads, summed in SIMD lanes.
  std::vector<std::pair<std::size_t, std::size_t>> m_Runs;
  // The radiograph's sums of its derivatives and of their squares (i, j), which no DRR changes.
  double m_RadiographSum[2]{ 0, 0 };
  double m_RadiographSumOfSquares[2]{ 0, 0 };
};
} // namespace itk

#endif
