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
// The detector benchmark's parts (lfdrrDetectorBenchmark.cxx: the options and the main loop;
// lfdrrDetectorBenchmarkRuns.cxx: the registrations and their tables).
#ifndef lfdrrDetectorBenchmark_h
#define lfdrrDetectorBenchmark_h

#include "../test/lfdrrDetectorSimulator.h"

#include "itkRegistrationExperiment.h"

#include <array>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace lfdrr
{
using itk::ProjectionGeometry;
using itk::RadiographRegistration;
using Experiment = itk::RegistrationExperiment;
using CTType = RadiographRegistration::CTImageType;
using PoseType = ProjectionGeometry::PoseType;
using Record = Experiment::Record;
using TargetsType = std::vector<ProjectionGeometry::PointType>;
const auto Fixed = Experiment::FormatFixed; // fixed digits, "–" for what is not finite

struct Options
{
  unsigned int             poses{ 20 }, seed{ 1 }, rcPoses{ 5 }, threads{ 2 };
  std::vector<std::string> volumes{ "chest", "head", "abdomen" }, pairs{ "ap-lateral", "oblique" };
  std::vector<std::string> metrics{ "mi", "cc", "gc" }, methods{ "lf", "rc" }, views{ "both", "single" };
  std::vector<std::string> rcMetrics{ "mi" };
  bool                     clean{ true };
  std::array<unsigned, 4>  slab{ { 0, 0, 256, 256 } }; // focal 0: LightSlabGeometry chooses
  std::string              data, output, csv;
  lfdrr::DetectorModel     model;
  // The capture range protocol (--starts): starting poses at known initial mTRE around seeded true poses.
  unsigned int          starts{ 0 }, truths{ 10 }, rcStarts{ 20 };
  double                startMTRE[2]{ 0.0, 20.0 };
  std::array<double, 6> range{ { 5, 5, 5, 5, 5, 5 } };
  // The image pyramids compared: each a list of factors; empty: the registration's choice.
  std::vector<std::vector<unsigned int>> schedules{ {} };
  // --deform breathing: the radiographs are rendered from the CT deformed by lfdrr::BreathingCT (seeded with
  // --seed), the registration uses the CT as it is; --rigid-box: the box (world mm) that the deformation leaves
  // rigid, whose 5 x 5 x 5 grid (lfdrr::BoxTargetPoints) is then the mTRE's points.
  std::string                 deform;
  bool                        hasRigidBox{ false };
  lfdrr::BreathingDeformation breathing;
  // --hu-min, --hu-max, --ct-box, --box-mode: the part of the CT registered (slabs and ray casts; itk::CTRegion).
  itk::CTRegion region;
  // --save-images DIR: each view's radiographs (detector and clean, .mha), its geometry (.json) and the poses
  // (poses.txt), to look at what is registered.
  std::string saveImages;
  // --start-from truth: each pose registered from its true pose (where the measure's own optimum lies, apart from the
  // optimiser's walk); nominal (the default): from the nominal pose.
  bool fromTruth{ false };
  // --whole-ct-first METRIC: the registration's first stage (RegistrationSettings::wholeCTFirst), with a slab of the
  // whole CT per view besides the region's.
  std::string wholeCTFirst;
  // --view-weights: each view's weight in the mean of the similarities (RadiographRegistration::View::weight).
  std::vector<double> viewWeights;
  // --correct: the light field corrected by ray casts at the pose found (RadiographRegistration's rounds,
  // Settings::numberOfCorrections, --corrections).
  bool         correct{ false };
  unsigned int corrections{ 4 };
  // --restarts DEGREES: the registration's local restarts (RadiographRegistration::Settings::restartDegrees: the
  // final measure at full resolution from the answer turned by +/- DEGREES about each axis through the CT box's
  // centre, the best kept; 0: none), and how each restart searches (--restart-passes, --restart-step,
  // --restart-tolerance, --restart-refinement: the registration's SetRestartPasses, ...).
  double       restarts{ 0.0 };
  unsigned int restartPasses{ 2 };
  double       restartStepLength{ 1.0 };
  double       restartStepTolerance{ 0.0 };
  bool         restartRefinement{ true };
  unsigned int restartAxes{ 7 };
  unsigned int restartRounds{ 1 };
  unsigned int restartSteps{ 1 };
};

struct ViewData
{
  std::string                  name;
  ProjectionGeometry::Pointer  geometry;
  itk::LightSlab::ConstPointer slab;
  itk::LightSlab::ConstPointer wholeSlab; // of the whole CT (--whole-ct-first with a region)
  // Per pose: the detector image (intensities) and the clean plastimatch DRR (line integrals).
  std::vector<lfdrr::DetectorImageType::Pointer> detector, clean;
};
using ViewSet = std::vector<const ViewData *>;

// Where a run's rows go: progress on stderr, a CSV row as each registration ends (a long run's rows survive its
// interruption).
struct Run
{
  const Options &                             options;
  std::ofstream                               csv;
  const std::chrono::steady_clock::time_point start{ std::chrono::steady_clock::now() };

  double
  Seconds() const
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // Registers one view set at one pose (the radiographs of truth `pose`) from `initial`; a refusal is recorded
  // as the row's error.
  Record
  Register(Record labels, const ViewSet & set, const CTType * ct,
           const std::vector<ProjectionGeometry::PointType> & targets, const PoseType & truth, bool rayCast,
           const std::string & where, const PoseType & initial = PoseType{},
           const std::vector<unsigned int> & shrink = {});
};

bool
Contains(const std::vector<std::string> & list, const std::string & item);

// The CSV columns of a registration's row.
extern const std::vector<Experiment::CSVColumn> CSVColumns;

/** One pair of views' light slabs (with --starts their PSNR against the ray cast) and radiographs of `poses`;
 * returns the slabs' description for the table's heading. */
std::string
SimulateViews(Run & run, ViewData (&views)[2], const double (&gantries)[2], const std::string & path, const CTType * ct,
              const std::vector<PoseType> & poses, std::size_t volume);

/** Random poses registered from the nominal pose: one table. */
void
RunPoses(Run & run, Record labels, const std::vector<ViewSet> & sets, const CTType * ct, const TargetsType & targets,
         const std::vector<PoseType> & poses, std::ostream & out);

/** The capture range protocol around the true poses: a table per case. */
void
RunCaptureRange(Run & run, Record labels, const std::vector<ViewSet> & sets, const CTType * ct,
                const TargetsType & targets, const std::vector<PoseType> & truths, std::ostream & out,
                const std::string & slabInfo);
} // namespace lfdrr

#endif
