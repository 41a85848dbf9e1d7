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
#ifndef itkCorrelationCoefficientMeasure_h
#define itkCorrelationCoefficientMeasure_h

#include "itkSimilarityMeasure.h"

namespace itk
{
/** \class CorrelationCoefficientMeasure
 * \brief The negated correlation coefficient \f$-\sum ab / \sqrt{\sum a^2 \sum b^2}\f$ of the used pixels, a and b
 * less their means (Penney et al., "A comparison of similarity measures for use in 2-D-3-D medical image
 * registration", IEEE TMI 17(4), 1998); 0 when either image has no variance. In [-1, 1].
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT CorrelationCoefficientMeasure : public SimilarityMeasure
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CorrelationCoefficientMeasure);

  using Self = CorrelationCoefficientMeasure;
  using Superclass = SimilarityMeasure;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(CorrelationCoefficientMeasure, SimilarityMeasure);

  double
  Evaluate(const float * b, double bLow, double bHigh) const override;
  double
  GetSupremum() const override
  {
    return 1.0;
  }
  /** right fits 0.987-0.990, wrong images 0.50-0.78 (docs/RELIABILITY.md). */
  double
  GetWeakSimilarity() const override
  {
    return 0.9;
  }

protected:
  CorrelationCoefficientMeasure() = default;
  ~CorrelationCoefficientMeasure() override = default;
};
} // namespace itk

#endif
