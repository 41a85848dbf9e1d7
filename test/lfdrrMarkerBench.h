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
#ifndef lfdrrMarkerBench_h
#define lfdrrMarkerBench_h

// What the chest marker benches share: plastimatch's work folder, the two views about the seeds and the seeds as a
// plan lists them.

#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "itkCTMarkerDetector.h"
#include "itkCTVolumeReader.h"
#include "itkPlastimatchProjector.h"
#include "itkProjectionGeometry.h"

#include <string>
#include <vector>

namespace lfdrr_test
{
/** A private temporary folder for plastimatch's files, removed at the end of the test. */
struct PlastimatchWorkFolder
{
  const std::string path{ itk::PlastimatchProjector::MakeWorkFolder() };
  ~PlastimatchWorkFolder() { itk::PlastimatchProjector::RemoveWorkFolder(path); }
};

/** AP (gantry 0) or lateral (90), 256^2 at 1 mm, SAD 1000, SID 1500, about the CT's centre (the seeds' centre). */
inline itk::ProjectionGeometry::Pointer
SeedBenchView(const VolumeType * ct, double gantry)
{
  return itk::ProjectionGeometry::FromConventional(
    1000, 1500, gantry, itk::CTVolumeReader::Center(ct), { { 256, 256 } }, itk::ProjectionGeometry::SpacingType(1.0));
}

/** The seeds as a plan lists them (their planned centres, a CSV's markers), so that a bench measures the
 * registration, not the detection in the CT. */
inline std::vector<itk::CTMarker>
ListedMarkers(const std::vector<lfdrr::GoldSeed> & seeds)
{
  std::vector<itk::CTMarker> markers;
  for (const auto & s : seeds)
  {
    itk::CTMarker m;
    m.position = s.centre;
    markers.push_back(m);
  }
  return markers;
}
} // namespace lfdrr_test

#endif
