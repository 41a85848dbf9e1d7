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
#include "itkRegistrationResult.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace itk
{
void
RegistrationResult::AssessRange()
{
  static const char * const axes[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
  status = Status::Ok;
  statusReasons.clear();
  for (int a = 0; a < 6; ++a)
  {
    if (std::abs(pose[a]) >= RangeLimitFraction * range[a])
    {
      status = Status::AtRangeLimit;
      std::ostringstream reason;
      reason << axes[a] << " = " << pose[a] << (a < 3 ? " mm" : " degrees") << " lies at the search range's bound +/-"
             << range[a] << ": the patient may be further off";
      statusReasons.push_back(reason.str());
    }
  }
}

void
RegistrationResult::AssessConstraint(const std::vector<double> & weakSimilarity)
{
  static const char * const axes[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
  std::vector<std::string>  weak;
  // Translations against translations, rotations against rotations: a degree and a millimetre are not one unit.
  for (int group = 0; group < 2; ++group)
  {
    double largest = 0.0;
    for (int a = 3 * group; a < 3 * group + 3; ++a)
    {
      largest = std::max(largest, curvature[a]);
    }
    for (int a = 3 * group; a < 3 * group + 3; ++a)
    {
      if (largest > 0.0 && !(curvature[a] >= WeakCurvatureFraction * largest))
      {
        std::ostringstream reason;
        reason << axes[a] << " is weakly constrained: the cost's curvature along it is " << curvature[a] / largest
               << " of the largest " << (group == 0 ? "translation's" : "rotation's") << " (below "
               << WeakCurvatureFraction << "): the images hardly show where the patient is along " << axes[a]
               << "; add a view that sees it";
        weak.push_back(reason.str());
      }
    }
  }
  for (std::size_t k = 0; k < views.size() && k < weakSimilarity.size(); ++k)
  {
    if (std::isfinite(weakSimilarity[k]) && !(views[k].similarity >= weakSimilarity[k]))
    {
      std::ostringstream reason;
      reason << (views[k].name.empty() ? "view " + std::to_string(k + 1) : views[k].name) << ": the similarity at "
             << "the answer, " << views[k].similarity << ", is below the measure's weak level " << weakSimilarity[k]
             << ": the DRR hardly matches the radiograph (another region, patient or geometry?)";
      weak.push_back(reason.str());
    }
  }
  if (!weak.empty() && status == Status::Ok)
  {
    status = Status::Weak;
  }
  statusReasons.insert(statusReasons.end(), weak.begin(), weak.end());
}
} // namespace itk
