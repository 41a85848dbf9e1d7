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
#include "itkRegistrationSettings.h"
#include "itkPatientPosition.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightSlabGeometry.h"
#include "itkRegistrationPyramid.h"
#include "itkSimilarityMeasure.h"

#include <cmath>

namespace itk
{
void
RegistrationSettings::ParseMetricName(const std::string & name, std::string & similarity,
                                      std::optional<std::string> & refinementSimilarity)
{
  const auto plus = name.find('+');
  // Create() refuses a name nobody registered, listing the registered ones.
  similarity = SimilarityMeasure::Create(name.substr(0, plus))->GetName();
  refinementSimilarity.reset();
  if (plus != std::string::npos)
  {
    refinementSimilarity = SimilarityMeasure::Create(name.substr(plus + 1))->GetName();
  }
}

void
RegistrationSettings::Verify() const
{
  ctRegion.Verify();
  LightSlabGeometry::VerifyPoseRange(range, "range");
  try
  {
    LightSlabGeometry::VerifyPoseInRange(initialPose, range, "the range");
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro("initialPose: " << e.GetDescription());
  }
  if (numberOfThreads < 0 || numberOfThreads > LightFieldDRRMaximumNumberOfThreads)
  {
    lfdrrExceptionMacro("numberOfThreads must be from 0 (all processors) to " << LightFieldDRRMaximumNumberOfThreads
                                                                              << ", not " << numberOfThreads);
  }
  // Written so that NaN fails too.
  if (!(stepTolerance >= MinimumStepTolerance && stepTolerance <= MaximumStepTolerance))
  {
    lfdrrExceptionMacro("stepTolerance must be from " << MinimumStepTolerance << " to " << MaximumStepTolerance
                                                      << " (mm, degrees), not " << stepTolerance);
  }
  if (maximumIterations < 1 || maximumIterations > MaximumIterationsLimit)
  {
    lfdrrExceptionMacro("maximumIterations must be from 1 to " << MaximumIterationsLimit << ", not "
                                                               << maximumIterations);
  }
  if (numberOfCorrections > MaximumNumberOfCorrections)
  {
    lfdrrExceptionMacro("numberOfCorrections must be at most " << MaximumNumberOfCorrections << ", not "
                                                               << numberOfCorrections);
  }
  if (!(i0 >= 0.0 && std::isfinite(i0)))
  {
    lfdrrExceptionMacro("i0 must be positive (or 0: estimated), not " << i0);
  }
  if (!registrationMethod.empty() && registrationMethod != "intensity" && registrationMethod != "markers" &&
      registrationMethod != "markers+intensity")
  {
    lfdrrExceptionMacro("registrationMethod must be intensity, markers or markers+intensity, not \""
                        << registrationMethod << "\"");
  }
  if (!(markerSizeMm >= 0.0 && markerSizeMm <= 50.0))
  {
    lfdrrExceptionMacro("markerSizeMm must be from 0 (the CT markers') to 50 mm, not " << markerSizeMm);
  }
  if (!(restartDegrees >= 0.0 && restartDegrees <= MaximumRestartDegrees))
  {
    lfdrrExceptionMacro("restartDegrees must be from 0 (no restarts) to " << MaximumRestartDegrees << " degrees, not "
                                                                          << restartDegrees);
  }
  if (restartRounds < 1 || restartRounds > MaximumRestartRounds)
  {
    lfdrrExceptionMacro("restartRounds must be from 1 to " << MaximumRestartRounds << ", not " << restartRounds);
  }
  if (restartSteps < 1 || restartSteps > MaximumRestartSteps)
  {
    lfdrrExceptionMacro("restartSteps must be from 1 to " << MaximumRestartSteps << ", not " << restartSteps);
  }
  if (!wholeCTFirst.empty())
  {
    if (!ctRegion.IsSet())
    {
      lfdrrExceptionMacro(
        "wholeCTFirst (--whole-ct-first): a first registration of the whole CT needs a region to register after it "
        "(a window or a box: --hu-min, --hu-max, --ct-box)");
    }
    try
    {
      std::string                first;
      std::optional<std::string> refinement;
      ParseMetricName(wholeCTFirst, first, refinement);
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro("wholeCTFirst (--whole-ct-first): " << e.GetDescription());
    }
  }
  PatientPosition::VerifyTolerance(couchToleranceMm, couchToleranceDegrees, "couchToleranceMm, couchToleranceDegrees");
  for (const std::string * name : { &similarity, refinementSimilarity ? &*refinementSimilarity : nullptr })
  {
    if (name && !SimilarityMeasure::IsRegistered(*name))
    {
      try
      {
        SimilarityMeasure::Create(*name); // its message lists the registered names
      }
      catch (const ExceptionObject & e)
      {
        lfdrrExceptionMacro((name == &similarity ? "similarity: " : "refinementSimilarity: ") << e.GetDescription());
      }
    }
  }
  if (!shrinkFactors.empty())
  {
    try
    {
      RegistrationPyramid::VerifyShrinkFactors(shrinkFactors);
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro("shrinkFactors: " << e.GetDescription());
    }
  }
}
} // namespace itk
