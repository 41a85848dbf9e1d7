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
// Registration by gold seeds on the chest CT: seeds implanted (lfdrrDetectorSimulator.h: saturated in the planning
// CT, gold-like in the anatomy), radiographs from the exact ray caster through the detector model, found on them
// by RadiographMarkerDetector and solved by MarkerRegistration, from starts about 20 mm (mTRE) away.
#include "lfdrrDetectorSimulator.h"
#include "lfdrrMarkerBench.h"
#include "lfdrrTestUtilities.h"

#include "itkCTMarkerDetector.h"
#include "itkPoseErrorMeasures.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"

#include "gtest/gtest.h"

#include <chrono>

using namespace lfdrr_test;

namespace
{
using itk::PoseErrorMeasures;
using itk::ProjectionGeometry;
using itk::RadiographRegistration;

// The radiographs' anatomy: the seeds at 200000 HU (4.0 /mm, under half of gold's 8.7 /mm), as the detection bench
// of docs/BENCHMARKS.md has them; SeedCT's 80000 HU is fainter than a seed on the chest's mediastinum.
VolumeType::Pointer
Anatomy(const VolumeType * ct, const std::vector<lfdrr::GoldSeed> & seeds)
{
  auto copy = VolumeType::New();
  copy->CopyInformation(ct);
  copy->SetRegions(ct->GetLargestPossibleRegion());
  copy->Allocate();
  std::copy(ct->GetBufferPointer(),
            ct->GetBufferPointer() + ct->GetLargestPossibleRegion().GetNumberOfPixels(),
            copy->GetBufferPointer());
  lfdrr::ImplantSeeds(copy, seeds, 200000.0);
  return copy;
}

// A radiograph through the detector model (scatter, blur, noise, couch, collimator) from the project's exact ray
// caster: plastimatch's HU conversion holds gold no denser than bone's top, so its seeds are faint.
DRRType::Pointer
Simulate(const VolumeType * anatomy, const ProjectionGeometry & g, const ProjectionGeometry::PoseType & pose,
         const lfdrr::DetectorModel & model, std::uint64_t seed)
{
  auto filter = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  filter->SetInput(anatomy);
  filter->SetGeometry(&g);
  filter->SetTransform(g.MakePoseTransform(pose));
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  lfdrr::DetectorModel placed = model;
  placed.couchTop = lfdrr::CouchTopBelow(anatomy);
  return lfdrr::SimulateDetector(filter->GetOutput(), g, placed, seed);
}

} // namespace

// Four seeds about the isocenter (in a 40 mm cube, 15 mm apart), three poses about 20 mm (mTRE over a 60 mm box about
// the seeds) from the nominal start: by markers alone mTRE < 0.5 mm within 1 s (detection included), every marker
// found in both views, and with one seed migrated 6 mm exactly it flagged, the pose still < 0.5 mm. On the AP view
// the seeds lie over the mediastinum and the spine: seen side on, on a background sloping across them.
TEST(MarkerRegistrationData, GoldSeedsInTheChestFromFarAway)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  PlastimatchWorkFolder                          folder;
  const auto                                     ct = itk::CTVolumeReader::Read(path);
  const auto                                     centre = itk::CTVolumeReader::Center(ct);
  const auto                                     seeds = lfdrr::PlaceSeeds(centre, 4, 20.0, 15.0, 2028);
  const std::vector<ProjectionGeometry::Pointer> views = { SeedBenchView(ct, 0), SeedBenchView(ct, 90) };
  const std::array<double, 6>                    box = {
                       { centre[0] - 30, centre[1] - 30, centre[2] - 30, centre[0] + 30, centre[1] + 30, centre[2] + 30 }
  };
  const auto                         targets = lfdrr::BoxTargetPoints(box);
  const lfdrr::DetectorModel         model;
  const ProjectionGeometry::PoseType start{ { 0, 0, 0, 0, 0, 0 } };
  const ProjectionGeometry::PoseType truths[] = { { { 12, -11, 10, 3, -2, 2.5 } },
                                                  { { -13, 10, -11, -2.5, 3, -2 } },
                                                  { { 11, 12, -12, 2, 2.5, -3 } } };
  for (const int migrated : { -1, 2 })
  {
    itk::Vector<double, 3> shift;
    shift[0] = 3.6;
    shift[1] = -2.88;
    shift[2] = 3.84; // 6 mm
    const auto        seeded = lfdrr::SeedCT(ct, seeds, migrated, shift);
    const auto        markers = ListedMarkers(seeds);
    const std::string anatomy = folder.path + "/anatomy.mha";
    const auto        anatomyCT = Anatomy(ct, seeded.anatomySeeds);
    itk::WriteImage(anatomyCT, anatomy);
    for (size_t k = 0; k < std::size(truths); ++k)
    {
      const auto & truth = truths[k];
      const double away = PoseErrorMeasures::MeanTargetRegistrationError(*views[0], truth, start, targets);
      EXPECT_GT(away, 18.0);
      EXPECT_LT(away, 29.0);
      std::vector<DRRType::Pointer> radiographs;
      for (int v = 0; v < 2; ++v)
      {
        radiographs.push_back(Simulate(anatomyCT, *views[v], truth, model, 10 * k + v));
      }
      const auto   found = RegisterMarkerBench(views, radiographs, markers, nullptr, "markers", start);
      const double mtre = PoseErrorMeasures::MeanTargetRegistrationError(*views[0], truth, found.pose, targets);
      std::cout << "markers, pose " << k << (migrated >= 0 ? ", one migrated" : "") << ": from " << away << " mm, mTRE "
                << mtre << " mm, " << found.seconds << " s, rms residual " << found.result.markers->rmsResidual
                << " mm; found in views:";
      for (const auto & m : found.result.markers->markers)
      {
        std::cout << " " << bool(m.found[0]) << bool(m.found[1]) << (m.moved ? " moved" : "") << " (" << m.offset
                  << " mm, " << m.residual << " mm)";
      }
      std::cout << std::endl;
      EXPECT_LT(mtre, 0.5) << "pose " << k << ", migrated " << migrated;
      EXPECT_LE(found.seconds, 1.0);
      EXPECT_EQ(found.result.markers->degreesOfFreedom, 6u);
      for (size_t m = 0; m < markers.size(); ++m)
      {
        EXPECT_TRUE(found.result.markers->markers[m].found[0] && found.result.markers->markers[m].found[1])
          << "pose " << k << ", marker " << m;
        EXPECT_EQ(found.result.markers->markers[m].moved, static_cast<int>(m) == migrated)
          << "pose " << k << ", marker " << m;
      }
    }
  }
}

// Within the range: markers, then intensity, against intensity alone (both from the nominal pose, ray casts through
// the planning CT), mTRE at the seeds' 60 mm box; and the markers' registration alone within 1 s, detection included.
TEST(MarkerRegistrationData, MarkersThenIntensityNotWorseThanIntensityAlone)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  PlastimatchWorkFolder                          folder;
  const auto                                     ct = itk::CTVolumeReader::Read(path);
  const auto                                     centre = itk::CTVolumeReader::Center(ct);
  const auto                                     seeds = lfdrr::PlaceSeeds(centre, 4, 20.0, 15.0, 2028);
  const std::vector<ProjectionGeometry::Pointer> views = { SeedBenchView(ct, 0), SeedBenchView(ct, 90) };
  const std::array<double, 6>                    box = {
                       { centre[0] - 30, centre[1] - 30, centre[2] - 30, centre[0] + 30, centre[1] + 30, centre[2] + 30 }
  };
  const auto                         targets = lfdrr::BoxTargetPoints(box);
  const lfdrr::DetectorModel         model;
  const ProjectionGeometry::PoseType start{ { 0, 0, 0, 0, 0, 0 } };
  const auto                         seeded = lfdrr::SeedCT(ct, seeds);
  const auto                         markers = ListedMarkers(seeds);
  const std::string                  anatomy = folder.path + "/anatomy.mha";
  const ProjectionGeometry::PoseType near{ { 3, -2.5, 2, 2, -1.5, 1.5 } };
  const auto                         anatomyCT = Anatomy(ct, seeded.anatomySeeds);
  itk::WriteImage(anatomyCT, anatomy);
  std::vector<DRRType::Pointer> radiographs;
  for (int v = 0; v < 2; ++v)
  {
    radiographs.push_back(Simulate(anatomyCT, *views[v], near, model, 100 + v));
  }
  const auto   both = RegisterMarkerBench(views, radiographs, markers, seeded.planning, "markers+intensity", start);
  const auto   alone = RegisterMarkerBench(views, radiographs, markers, seeded.planning, "intensity", start);
  const double bothMTRE = PoseErrorMeasures::MeanTargetRegistrationError(*views[0], near, both.pose, targets);
  const double aloneMTRE = PoseErrorMeasures::MeanTargetRegistrationError(*views[0], near, alone.pose, targets);
  std::cout << "markers then intensity: mTRE " << bothMTRE << " mm (" << both.seconds << " s); intensity alone "
            << aloneMTRE << " mm (" << alone.seconds << " s)" << std::endl;
  EXPECT_EQ(both.result.registrationMethod, "markers+intensity");
  EXPECT_LE(bothMTRE, aloneMTRE + 0.05);
  EXPECT_LT(bothMTRE, 0.5);
  const auto markersAlone = RegisterMarkerBench(views, radiographs, markers, nullptr, "markers", start);
  std::cout << "markers alone: mTRE "
            << PoseErrorMeasures::MeanTargetRegistrationError(*views[0], near, markersAlone.pose, targets) << " mm, "
            << markersAlone.seconds << " s" << std::endl;
  EXPECT_LE(markersAlone.seconds, 1.0);
}

// `lfdrr register --markers auto` on the real chest (CTMarkerDetector's default rules, the CT's centre as the
// isocenter): its own components at or above 1800 HU (cortical bone specks, calcifications, ECG leads on the skin:
// 111 on the 1.5 mm volume) are all refused, in one line (no marker); with 4 seeds inserted about the centre as
// PlaceSeeds places them (1 mm x 3 mm, blurred by the scanner's 0.5 mm, saturated at 3071 HU), exactly those 4 kept,
// each within 0.2 mm of its seed's centre on the 1.5 mm volume, within 0.35 mm on the clinical series (a sixth of its
// 2 mm slices; measured 0.04-0.30 mm). The seeds' gold is 40000 HU before the clipping (a tenth of gold's
// attenuation at 70 keV, so that it saturates wherever the blurred seed fills 8 % of a voxel, as gold does on a
// CT); SeedCT's 8000 HU saturates 0.8 mm voxels but not these (peaks of 2000-2800 HU on the 1.5 mm volume). Both
// the 1.5 mm volume and the clinical DICOM series (0.98 x 0.98 x 2 mm).
TEST(MarkerRegistrationData, ChestMarkersAutoDetectedOthersRefused)
{
  LFDRR_REQUIRE_DATA(small, "chest_ct_1p5mm.nii.gz");
  LFDRR_REQUIRE_DATA(dicom, "chest_ct_dicom");
  for (const std::string & path : { small, dicom })
  {
    const auto ct = itk::CTVolumeReader::Read(path);
    const auto centre = itk::CTVolumeReader::Center(ct);
    auto       detector = itk::CTMarkerDetector::New();
    detector->SetIsocenter(centre);
    const auto components = itk::CTMarkerDetector::Components(ct);
    std::cout << path << ": " << components.size() << " components at or above 1800 HU; of 1-150 mm^3, at most 10 mm "
              << "long and within 60 mm of the centre:" << std::endl;
    for (const auto & c : components)
    {
      if (c.volumeMm3 >= 1.0 && c.volumeMm3 <= 150.0 && c.sizeMm <= 10.0 &&
          c.position.EuclideanDistanceTo(centre) <= 60)
      {
        std::cout << "  " << c.voxels << " voxels, " << c.sizeMm << " mm long, peak " << c.peakHU << " HU, "
                  << c.position.EuclideanDistanceTo(centre) << " mm from the centre" << std::endl;
      }
    }
    std::string message;
    try
    {
      detector->Find(ct, "chest.nii.gz");
    }
    catch (const itk::ExceptionObject & e)
    {
      message = e.GetDescription();
    }
    std::cout << "  without seeds: " << message << std::endl;
    EXPECT_NE(message.find("chest.nii.gz: no marker"), std::string::npos) << path << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;

    const auto seeds = lfdrr::PlaceSeeds(centre, 4, 20.0, 15.0, 2028);
    auto       seeded = lfdrr::SeedCT(ct, {}).planning; // a copy
    lfdrr::ImplantSeeds(seeded, seeds, 40000.0, lfdrr::GoldScannerMaximumHU, lfdrr::GoldScannerBlurMm);
    const auto markers = detector->Find(seeded, "seeded chest");
    ASSERT_EQ(markers.size(), 4u) << path;
    for (const auto & s : seeds)
    {
      const itk::CTMarker * nearest = &markers[0];
      for (const auto & m : markers)
      {
        if (m.position.EuclideanDistanceTo(s.centre) < nearest->position.EuclideanDistanceTo(s.centre))
        {
          nearest = &m;
        }
      }
      const double distance = nearest->position.EuclideanDistanceTo(s.centre);
      std::cout << "  seed " << s.centre.EuclideanDistanceTo(centre) << " mm from the centre: found " << distance
                << " mm from it, " << nearest->voxels << " voxels, " << nearest->sizeMm << " mm long, peak "
                << nearest->peakHU << " HU" << std::endl;
      EXPECT_LT(distance, path == small ? 0.2 : 0.35) << path << ": seed at " << s.centre;
    }
  }
}
