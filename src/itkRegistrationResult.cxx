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
} // namespace itk
