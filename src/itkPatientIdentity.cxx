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
#include "itkPatientIdentity.h"

#include <sstream>

namespace itk
{
namespace
{
// DICOM pads values to an even length with a space (PS3.5 6.2); names differ in case and carets only by typing.
std::string
Trimmed(const std::string & s)
{
  const auto first = s.find_first_not_of(" \0", 0, 2);
  const auto last = s.find_last_not_of(" \0", std::string::npos, 2);
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}
} // namespace

bool
PatientIdentity::NamesPatient() const
{
  return !Trimmed(patientID).empty() || (!Trimmed(patientName).empty() && !Trimmed(patientBirthDate).empty());
}

std::string
PatientIdentity::SamePatientOrWhy(const PatientIdentity & a, const std::string & aName, const PatientIdentity & b,
                                  const std::string & bName)
{
  std::ostringstream why;
  const std::string  idA = Trimmed(a.patientID), idB = Trimmed(b.patientID);
  if (!idA.empty() && !idB.empty())
  {
    if (idA != idB)
    {
      why << aName << ": Patient ID (0010,0020) is '" << idA << "' but " << bName << "'s is '" << idB
          << "': images of another patient";
    }
    return why.str();
  }
  const std::string nameA = Trimmed(a.patientName), nameB = Trimmed(b.patientName);
  const std::string birthA = Trimmed(a.patientBirthDate), birthB = Trimmed(b.patientBirthDate);
  if (!nameA.empty() && !nameB.empty() && !birthA.empty() && !birthB.empty() && (nameA != nameB || birthA != birthB))
  {
    why << aName << ": Patient's Name and Birth Date (0010,0010), (0010,0030) are '" << nameA << "', '" << birthA
        << "' but " << bName << "'s are '" << nameB << "', '" << birthB << "': images of another patient";
  }
  return why.str();
}
} // namespace itk
