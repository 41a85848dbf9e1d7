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
#include "itkDRRImageToImageMetric.h"
#include "itkLightFieldDRRCommon.h"

namespace itk
{
std::string
DRRImageToImageMetricEnums::ToShortName(Similarity similarity)
{
  switch (similarity)
  {
    case Similarity::MutualInformation:
      return "mi";
    case Similarity::GradientCorrelation:
      return "gc";
    case Similarity::CorrelationCoefficient:
      break;
  }
  return "cc";
}

DRRImageToImageMetricEnums::Similarity
DRRImageToImageMetricEnums::FromShortName(const std::string & name)
{
  if (name == "mi")
  {
    return Similarity::MutualInformation;
  }
  if (name == "cc")
  {
    return Similarity::CorrelationCoefficient;
  }
  if (name == "gc")
  {
    return Similarity::GradientCorrelation;
  }
  lfdrrExceptionMacro("the similarity metric must be 'mi', 'cc' or 'gc', not '" << name << "'");
}

std::ostream &
operator<<(std::ostream & out, const DRRImageToImageMetricEnums::Similarity value)
{
  switch (value)
  {
    case DRRImageToImageMetricEnums::Similarity::CorrelationCoefficient:
      return out << "itk::DRRImageToImageMetricEnums::Similarity::CorrelationCoefficient";
    case DRRImageToImageMetricEnums::Similarity::MutualInformation:
      return out << "itk::DRRImageToImageMetricEnums::Similarity::MutualInformation";
    case DRRImageToImageMetricEnums::Similarity::GradientCorrelation:
      return out << "itk::DRRImageToImageMetricEnums::Similarity::GradientCorrelation";
  }
  return out << "INVALID VALUE FOR itk::DRRImageToImageMetricEnums::Similarity";
}
} // namespace itk
