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
// Registration by gold seeds on radiographs none of the project's renderers made: plastimatch's exact DRR of the
// chest CT plus the seeds' analytic line integrals (lfdrrSeedProjector.h: gold cylinders of 1 mm x 3 mm at gold's
// attenuation at 60 keV, exact chords, 32 x 32 sub-rays a pixel), moved by the same pose as the anatomy, through
// the detector model (lfdrrDetectorSimulator.h: couch, beam hardening, collimator, scatter, blur, Poisson noise at
// BenchPhotons).
// The CT the registration uses holds the seeds as a scanner shows them (SeedCT's planning CT: blurred, saturated
// at 3071 HU); the markers are given as a plan lists them.
#include "lfdrrSeedProjector.h"
#include "lfdrrMarkerBench.h"
#include "lfdrrTestUtilities.h"

#include "itkCTMarkerDetector.h"
#include "itkPoseErrorMeasures.h"
#include "itkRadiographRegistration.h"

#include "gtest/gtest.h"

#include <chrono>
#include <iomanip>

using namespace lfdrr_test;

namespace
{
using itk::PoseErrorMeasures;
using itk::ProjectionGeometry;
using itk::RadiographRegistration;

// Photons per unattenuated 1 mm pixel: ten times DetectorModel's default 4000, which leaves a few tens behind the
// mediastinum on the AP view, under the scatter (about 1.5 times the primary there), where an end-on gold seed is
// then at the noise's level (docs/BENCHMARKS.md, "Pose from markers": at 4000 the AP view misses one or two of the
// four seeds). 40000 is still a low exposure: about 1.3 uGy of air kerma in the open field for a 70 kVp beam
// (IEC 62220-1's RQA5, about 3e4 photons per mm^2 per uGy).
constexpr double BenchPhotons = 40000.0;

// The detector's image of plastimatch's line integrals of the anatomy with the seeds' added at `pose`.
DRRType::Pointer
Radiograph(const DRRType * anatomy, const ProjectionGeometry & g, const ProjectionGeometry::PoseType & pose,
           const std::vector<lfdrr::GoldSeed> & seeds, const VolumeType * ct, std::uint64_t noise)
{
  lfdrr::DetectorModel model;
  model.couchTop = lfdrr::CouchTopBelow(ct);
  model.i0 = BenchPhotons;
  return lfdrr::SimulateDetector(lfdrr::AddSeedLineIntegrals(anatomy, g, pose, seeds), g, model, noise);
}


struct Bench
{
  VolumeType::Pointer                        ct;
  itk::Point<double, 3>                      centre;
  std::vector<lfdrr::GoldSeed>               seeds;
  std::vector<ProjectionGeometry::Pointer>   views;
  std::vector<ProjectionGeometry::PointType> targets;

  explicit Bench(const std::string & path)
    : ct(itk::CTVolumeReader::Read(path))
    , centre(itk::CTVolumeReader::Center(ct))
    , seeds(lfdrr::PlaceSeeds(centre, 4, 20.0, 15.0, 2028))
    , views{ SeedBenchView(ct, 0), SeedBenchView(ct, 90) }
  {
    // The mTRE over a 60 mm box about the seeds.
    targets = lfdrr::BoxTargetPoints(
      { { centre[0] - 30, centre[1] - 30, centre[2] - 30, centre[0] + 30, centre[1] + 30, centre[2] + 30 } });
  }
};
} // namespace

// Four seeds about the isocenter (in a 40 mm cube, 15 mm apart), three poses about 20 mm (mTRE over a 60 mm box
// about the seeds) from the nominal start, AP + lateral 256^2: by markers alone mTRE < 0.5 mm within 1 s (detection
// included), every seed found in both views, six degrees of freedom; with seed 2 migrated 6 mm, exactly it flagged
// and the pose still < 0.5 mm.
TEST(MarkerPlastimatchBench, GoldSeedsFromFarAway)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  PlastimatchWorkFolder              folder;
  const Bench                        bench(path);
  const auto                         markers = ListedMarkers(bench.seeds);
  const ProjectionGeometry::PoseType start{ { 0, 0, 0, 0, 0, 0 } };
  const ProjectionGeometry::PoseType truths[] = { { { 12, -11, 10, 3, -2, 2.5 } },
                                                  { { -13, 10, -11, -2.5, 3, -2 } },
                                                  { { 11, 12, -12, 2, 2.5, -3 } } };
  itk::Vector<double, 3>             shift;
  shift[0] = 3.6;
  shift[1] = -2.88;
  shift[2] = 3.84; // 6 mm
  constexpr int migratedSeed = 2;
  auto          migrated = bench.seeds;
  migrated[migratedSeed].centre += shift;
  for (size_t k = 0; k < std::size(truths); ++k)
  {
    const auto & truth = truths[k];
    const double away = PoseErrorMeasures::MeanTargetRegistrationError(*bench.views[0], truth, start, bench.targets);
    EXPECT_GT(away, 18.0);
    EXPECT_LT(away, 29.0);
    std::vector<DRRType::Pointer> anatomy;
    for (int v = 0; v < 2; ++v)
    {
      anatomy.push_back(lfdrr::RenderPlastimatch(path, bench.ct, *bench.views[v], truth, folder.path));
    }
    for (const int moved : { -1, migratedSeed })
    {
      std::vector<DRRType::Pointer> radiographs;
      for (int v = 0; v < 2; ++v)
      {
        radiographs.push_back(Radiograph(
          anatomy[v], *bench.views[v], truth, moved < 0 ? bench.seeds : migrated, bench.ct, 10 * k + v + (moved + 1)));
      }
      const auto   found = RegisterMarkerBench(bench.views, radiographs, markers, nullptr, "markers");
      const double mtre =
        PoseErrorMeasures::MeanTargetRegistrationError(*bench.views[0], truth, found.pose, bench.targets);
      const auto & m = *found.result.markers;
      int          seen[2] = { 0, 0 };
      std::cout << std::setprecision(3) << "pose " << k << (moved >= 0 ? ", seed 2 migrated 6 mm" : "") << ": from "
                << away << " mm, mTRE " << mtre << " mm, " << found.seconds << " s, rms residual " << m.rmsResidual
                << " mm;";
      for (size_t s = 0; s < m.markers.size(); ++s)
      {
        seen[0] += m.markers[s].found[0] ? 1 : 0;
        seen[1] += m.markers[s].found[1] ? 1 : 0;
        std::cout << " seed " << s << " " << bool(m.markers[s].found[0]) << bool(m.markers[s].found[1])
                  << (m.markers[s].moved ? " moved" : "") << " (" << m.markers[s].offset << " mm)";
      }
      std::cout << "; found " << seen[0] << ", " << seen[1] << std::endl;
      EXPECT_LT(mtre, 0.5) << "pose " << k << ", migrated " << moved;
      EXPECT_LE(found.seconds, 1.0);
      EXPECT_EQ(m.degreesOfFreedom, 6u);
      for (size_t s = 0; s < markers.size(); ++s)
      {
        EXPECT_TRUE(m.markers[s].found[0] && m.markers[s].found[1]) << "pose " << k << ", seed " << s;
        EXPECT_EQ(m.markers[s].moved, static_cast<int>(s) == moved) << "pose " << k << ", seed " << s;
      }
    }
  }
}

// Within the range (a pose within +/-5 mm and 5 degrees): markers, then intensity, against intensity alone (both from
// the nominal pose, mi+gc, ray casts through the planning CT with its saturated seeds), mTRE over the seeds' 60 mm
// box: not worse than intensity alone by more than 0.05 mm.
TEST(MarkerPlastimatchBench, MarkersThenIntensityNotWorseThanIntensityAlone)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  PlastimatchWorkFolder              folder;
  const Bench                        bench(path);
  const auto                         markers = ListedMarkers(bench.seeds);
  const auto                         seeded = lfdrr::SeedCT(bench.ct, bench.seeds);
  const ProjectionGeometry::PoseType near{ { 3, -2.5, 2, 2, -1.5, 1.5 } };
  std::vector<DRRType::Pointer>      radiographs;
  for (int v = 0; v < 2; ++v)
  {
    const auto anatomy = lfdrr::RenderPlastimatch(path, bench.ct, *bench.views[v], near, folder.path);
    radiographs.push_back(Radiograph(anatomy, *bench.views[v], near, bench.seeds, bench.ct, 100 + v));
  }
  const auto   both = RegisterMarkerBench(bench.views, radiographs, markers, seeded.planning, "markers+intensity");
  const auto   alone = RegisterMarkerBench(bench.views, radiographs, markers, seeded.planning, "intensity");
  const auto   markersAlone = RegisterMarkerBench(bench.views, radiographs, markers, nullptr, "markers");
  const double bothMTRE =
    PoseErrorMeasures::MeanTargetRegistrationError(*bench.views[0], near, both.pose, bench.targets);
  const double aloneMTRE =
    PoseErrorMeasures::MeanTargetRegistrationError(*bench.views[0], near, alone.pose, bench.targets);
  const double markersMTRE =
    PoseErrorMeasures::MeanTargetRegistrationError(*bench.views[0], near, markersAlone.pose, bench.targets);
  std::cout << std::setprecision(3) << "markers then intensity: mTRE " << bothMTRE << " mm (" << both.seconds
            << " s); intensity alone " << aloneMTRE << " mm (" << alone.seconds << " s); markers alone " << markersMTRE
            << " mm (" << markersAlone.seconds << " s)" << std::endl;
  EXPECT_EQ(both.result.registrationMethod, "markers+intensity");
  EXPECT_LE(bothMTRE, aloneMTRE + 0.05);
  EXPECT_LT(markersMTRE, 0.5);
  EXPECT_LE(markersAlone.seconds, 1.0);
}
