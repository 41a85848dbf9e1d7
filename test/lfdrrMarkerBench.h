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

// What the chest marker benches share: plastimatch's work folder, the two views about the seeds, the seeds as a
// plan lists them and the registration of a bench's radiographs.

#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "itkCTMarkerDetector.h"
#include "itkCTVolumeReader.h"
#include "itkPlastimatchProjector.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographRegistration.h"

#include <chrono>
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
/** What a bench registration found, and how long it took. */
struct MarkerBenchOutcome
{
  itk::ProjectionGeometry::PoseType pose;
  double                            seconds{ 0.0 };
  itk::RegistrationResult           result;
};

/** The views' radiographs (detector intensities) registered by `method` ("markers", "intensity" or
 * "markers+intensity", metric mi+gc, 2 threads) from `start`, with the CT's markers and, for intensity, the CT. */
inline MarkerBenchOutcome
RegisterMarkerBench(const std::vector<itk::ProjectionGeometry::Pointer> & geometries,
                    const std::vector<DRRType::Pointer> & radiographs, const std::vector<itk::CTMarker> & markers,
                    const VolumeType * ct, const std::string & method,
                    const itk::ProjectionGeometry::PoseType & start = { { 0, 0, 0, 0, 0, 0 } })
{
  using itk::RadiographRegistration;
  auto registration = RadiographRegistration::New();
  for (size_t v = 0; v < geometries.size(); ++v)
  {
    RadiographRegistration::View view;
    view.radiograph = radiographs[v];
    view.geometry = geometries[v];
    view.name = "view " + std::to_string(v + 1);
    registration->AddView(view);
  }
  registration->SetCTMarkers(markers);
  if (ct)
  {
    registration->SetCT(ct);
  }
  RadiographRegistration::Settings settings;
  RadiographRegistration::ParseMetricName("mi+gc", settings.similarity, settings.refinementSimilarity);
  settings.radiograph = itk::RadiographRegistrationEnums::Radiograph::Intensity;
  settings.registrationMethod = method;
  settings.initialPose = start;
  settings.numberOfThreads = 2;
  registration->SetSettings(settings);
  const auto begin = std::chrono::steady_clock::now();
  registration->Update();
  MarkerBenchOutcome out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  out.pose = registration->GetPose();
  out.result = registration->GetResult();
  return out;
}
} // namespace lfdrr_test

#endif
