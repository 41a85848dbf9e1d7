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
#ifndef itkMutualInformationMeasure_h
#define itkMutualInformationMeasure_h

#include "itkSimilarityMeasure.h"

#include <cstdint>
#include <vector>

namespace itk
{
/** \class MutualInformationMeasure
 * \brief The negated mutual information \f$-(H(f) + H(g) - H(f, g))\f$ (nats) of the used pixels, from a joint
 * histogram of NumberOfHistogramBins per axis filled by bilinear (partial-volume) weights: the radiograph binned
 * over its own range, the DRR over the range Evaluate() is given (Maes et al., "Multimodality image registration
 * by maximization of mutual information", IEEE TMI 16(2), 1997). At most 0.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT MutualInformationMeasure : public SimilarityMeasure
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MutualInformationMeasure);

  using Self = MutualInformationMeasure;
  using Superclass = SimilarityMeasure;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(MutualInformationMeasure, SimilarityMeasure);

  /** Also bins the radiograph's used pixels once (the same bins Evaluate() would give them), so that Evaluate()
   * bins the DRR alone. */
  void
  SetRadiograph(const float * a, std::size_t width, std::size_t height, const unsigned char * used) override;
  double
  Evaluate(const float * b, double bLow, double bHigh) const override;
  double
  GetSupremum() const override
  {
    return 0.0;
  }
  /** nats; measured on simulated detector radiographs of the chest: right fits 1.70-1.78, mirrored, upside-down or
   * the other view 0.38-0.70 (docs/RELIABILITY.md). */
  double
  GetWeakSimilarity() const override
  {
    return 1.0;
  }

protected:
  MutualInformationMeasure() = default;
  ~MutualInformationMeasure() override = default;

private:
  // The radiograph's side of the joint histogram, which no DRR changes (SetRadiograph): per used pixel, in pixel
  // order, its index, its bin's first cell (bin times the bins) and its weight towards the next bin.
  std::vector<std::uint32_t> m_Pixels;
  std::vector<std::uint32_t> m_Cells;
  std::vector<double>        m_Weights;
  unsigned int               m_BinnedWith{ 0 }; //!< the bins they were made for (0: none)
};
} // namespace itk

#endif
