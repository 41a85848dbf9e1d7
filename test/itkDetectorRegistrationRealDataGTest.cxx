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
// Registration of simulated detector images (lfdrrDetectorSimulator.h: plastimatch's exact DRR, not ours, plus
// couch, beam hardening, collimation, scatter, blur and Poisson noise) on the real CT volumes (LFDRR_DATA_DIR),
// and the simulator's plastimatch renders checked against our ray caster. Under CI (CI=true) a missing volume
// or a missing plastimatch fails the test; elsewhere it skips.
#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "itkPoseErrorMeasures.h"
#include "itkLightSlabImageFilter.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"

#include <random>
#include <sys/stat.h>

using namespace lfdrr_test;

namespace
{
using itk::ProjectionGeometry;
using itk::PoseErrorMeasures;
using itk::RadiographRegistration;


// Fails under CI, skips elsewhere, when plastimatch is not installed: the simulator starts from its DRR.
#define LFDRR_DETECTOR_REQUIRE_PLASTIMATCH()                                                                           \
  if (!itk::PlastimatchProjector::IsAvailable())                                                                       \
  {                                                                                                                    \
    if (UnderCI())                                                                                                     \
    {                                                                                                                  \
      FAIL() << "plastimatch is not installed (apt-get install plastimatch)";                                          \
    }                                                                                                                  \
    GTEST_SKIP() << "plastimatch is not installed";                                                                    \
  }

// A private temporary folder for plastimatch's files, removed at the end of the test.
struct WorkFolder
{
  const std::string path{ itk::PlastimatchProjector::MakeWorkFolder() };
  ~WorkFolder() { itk::PlastimatchProjector::RemoveWorkFolder(path); }
};

ProjectionGeometry::Pointer
Geometry(const VolumeType * ct, double gantry)
{
  return ProjectionGeometry::FromConventional(
    1000, 1500, gantry, itk::CTVolumeReader::Center(ct), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
}

DRRType::Pointer
RayCast(const VolumeType * ct, const ProjectionGeometry * g, const ProjectionGeometry::PoseType & pose)
{
  auto filter = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->SetTransform(g->MakePoseTransform(pose));
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  return filter->GetOutput();
}

// The least-squares factor s of b ~ s a (through the origin).
double
Scale(const DRRType * a, const DRRType * b)
{
  double ab = 0, aa = 0;
  for (size_t k = 0; k < a->GetBufferedRegion().GetNumberOfPixels(); ++k)
  {
    ab += double(a->GetBufferPointer()[k]) * b->GetBufferPointer()[k];
    aa += double(a->GetBufferPointer()[k]) * a->GetBufferPointer()[k];
  }
  return ab / aa;
}

} // namespace

TEST(DetectorRegistration, PlastimatchRenderMatchesOurRayCaster)
{
  // The simulator's starting point, plastimatch's exact DRR as line integrals, against our ray caster (HU
  // conversion on, mu_water 0.02 /mm) at a pose, AP and lateral: NCC >= 0.99. plastimatch's own conversion
  // (mu_water 0.022 /mm, nothing below -800 HU) makes its values about 1.1 times ours (measured: chest 1.06 AP, 1.06
  // lateral, whose lungs it counts as air; abdomen 1.09, 1.10); the fitted factor must lie in [1.0, 1.2]. The abdomen
  // (direction diag(-1, -1, 1)) goes through the identity-direction copy; rendering its file as it is, which
  // plastimatch reads as if the direction were the identity, gives a blank image (control).
  const ProjectionGeometry::PoseType pose{ { 2.0, -3.0, 1.0, 2.0, -1.0, 3.0 } };
  LFDRR_REQUIRE_DATA(chest, "chest_ct_1p5mm.nii.gz");
  LFDRR_REQUIRE_DATA(abdomen, "abdomen_ct_3mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  WorkFolder folder;
  for (const auto & path : { chest, abdomen })
  {
    const auto ct = itk::CTVolumeReader::Read(path);
    for (double gantry : { 0.0, 90.0 })
    {
      const auto   g = Geometry(ct, gantry);
      const auto   theirs = lfdrr::RenderPlastimatch(path, ct, *g, pose, folder.path);
      const auto   ours = RayCast(ct, g, pose);
      const double ncc = NCC(ours.GetPointer(), theirs.GetPointer());
      const double scale = Scale(ours, theirs);
      std::cout << path.substr(path.rfind('/') + 1) << ", gantry " << gantry << ": NCC(plastimatch, ours) " << ncc
                << ", plastimatch = " << scale << " x ours" << std::endl;
      EXPECT_GE(ncc, 0.99);
      EXPECT_GT(scale, 1.0);
      EXPECT_LT(scale, 1.2);
      if (path == abdomen && gantry == 0.0)
      {
        auto raw = itk::PlastimatchProjector::Render(path, *g, pose, folder.path);
        ASSERT_TRUE(raw);
        const double control = NCC(ours.GetPointer(), raw.GetPointer());
        const auto * first = raw->GetBufferPointer();
        const double peak = *std::max_element(first, first + raw->GetBufferedRegion().GetNumberOfPixels());
        std::cout << "  the abdomen's file given to plastimatch as it is: NCC " << control << ", largest value " << peak
                  << std::endl;
        // NaN when that image is blank: plastimatch puts the flipped volume where no ray meets it.
        EXPECT_FALSE(control > ncc - 0.05);
      }
    }
  }
}

namespace
{
// The AP and lateral views (gantry 0 and 90) of the chest test, each with a 32^2 x 256^2 light slab for +/-5.
std::array<RadiographRegistration::View, 2>
ChestViews(const VolumeType * ct)
{
  const double                                gantries[2] = { 0.0, 90.0 };
  const char *                                names[2] = { "AP", "lateral" };
  std::array<RadiographRegistration::View, 2> views;
  for (int v = 0; v < 2; ++v)
  {
    const auto g = Geometry(ct, gantries[v]);
    auto       slabGeometry = itk::LightSlabGeometry::New();
    slabGeometry->Fit(*g, ct, { { 5, 5, 5, 5, 5, 5 } }, 32, 32, 256, 256);
    auto slab = itk::LightSlabImageFilter<VolumeType>::New();
    slab->SetInput(ct);
    slab->SetSlabGeometry(slabGeometry);
    slab->Update();
    views[v].geometry = g;
    views[v].slab = slab->GetSlab();
    views[v].name = names[v];
    views[v].slabName = std::string(names[v]) + " slab";
  }
  return views;
}

struct Outcome
{
  double                          xi;
  double                          mtre;
  itk::RegistrationResult::Status status;
  double                          similarity; //!< view 0's at the answer
};

// One registration of the views with MI (or `measure`) and the light field on intensity radiographs (I0
// estimated, collimated borders found): xi (%) and mTRE (mm) against the true pose, the status and view 0's
// similarity.
Outcome
Register(const std::vector<RadiographRegistration::View> & views, const VolumeType * ct,
         const ProjectionGeometry::PoseType & truth, const std::string & label, const std::string & measure = "mi")
{
  auto registration = RadiographRegistration::New();
  auto settings = registration->GetSettings();
  settings.similarity = measure;
  settings.radiograph = RadiographRegistration::RadiographEnum::Intensity;
  settings.i0 = 0.0;
  settings.collimator = true;
  registration->SetSettings(settings);
  for (const auto & view : views)
  {
    registration->AddView(view);
  }
  registration->Update();
  const auto & found = registration->GetPose();
  const double xi = PoseErrorMeasures::TotalError(truth, found, { { 5, 5, 5, 5, 5, 5 } });
  const double mtre = PoseErrorMeasures::MeanTargetRegistrationError(
    *views[0].geometry, truth, found, PoseErrorMeasures::TargetPoints(ct));
  std::cout << label << ": xi " << xi << " %, mTRE " << mtre << " mm, " << registration->GetNumberOfEvaluations()
            << " DRRs, " << registration->GetSeconds() << " s; errors";
  for (int a = 0; a < 6; ++a)
  {
    std::cout << " " << truth[a] - found[a];
  }
  for (unsigned int v = 0; v < registration->GetNumberOfViews(); ++v)
  {
    const auto & result = registration->GetViewResult(v);
    std::cout << "; " << views[v].name << ": similarity " << result.similarity << ", I0 " << result.i0 << ", borders "
              << result.collimatorBorders[0] << " " << result.collimatorBorders[1] << " " << result.collimatorBorders[2]
              << " " << result.collimatorBorders[3];
    // round(0.06 x 256) = 15 collimated pixels per side, plus the filter's margin of 2.
    for (unsigned int side = 0; side < 4; ++side)
    {
      EXPECT_GE(result.collimatorBorders[side], 15u) << views[v].name << " side " << side;
      EXPECT_LE(result.collimatorBorders[side], 20u) << views[v].name << " side " << side;
    }
  }
  const auto & result = registration->GetResult();
  std::cout << "; status " << itk::RegistrationResult::ToName(result.status) << ", curvature";
  for (int a = 0; a < 6; ++a)
  {
    std::cout << " " << result.curvature[a];
  }
  for (const auto & reason : result.statusReasons)
  {
    std::cout << "\n  " << reason;
  }
  std::cout << std::endl;
  return { xi, mtre, result.status, result.views[0].similarity };
}
} // namespace

TEST(DetectorRegistration, TwoSimulatedDetectorViewsOfTheChest)
{
  // AP and lateral (gantry 0 and 90), 256^2 at 1 mm, SAD 1000, SID 1500; 3 seeded poses within +/-5 mm, 5
  // degrees; each radiograph simulated from plastimatch's exact DRR with the default detector model (4000
  // photons, SPR 0.25, 0.6 px blur, beam hardening, 12 mm couch, 6 % collimated borders, seeded noise) and given
  // as intensities; registered with MI and a 32^2 x 256^2 light slab per view, from the nominal pose.
  // Both views: every xi < 2 % and every mTRE < 0.5 mm. The AP view alone, for comparison: only the paper's
  // success, xi < 10 % (one view sees the depth only through magnification). Measured with plastimatch 1.9.4:
  // both views xi 0.67-0.89 %, mTRE 0.16-0.24 mm; the AP view alone 3.4-7.8 % (depth ty off by 0.8-1.9 mm). The
  // scatter costs most of it: without it (SPR 0) both views reach 0.4 % on such poses, and MI's -0.2 mm bias in tx
  // goes (lfdrrDetectorBenchmark --spr 0).
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  WorkFolder                 folder;
  const auto                 ct = itk::CTVolumeReader::Read(path);
  auto                       views = ChestViews(ct);
  const lfdrr::DetectorModel model;
  const auto                 poses = RandomPoses(2027, 3, 5.0);
  double                     worst[2] = { 0, 0 };
  for (int k = 0; k < 3; ++k)
  {
    const auto & truth = poses[k];
    for (int v = 0; v < 2; ++v)
    {
      views[v].radiograph =
        lfdrr::SimulateRadiograph(path, ct, *views[v].geometry, truth, model, 100 * k + v, folder.path);
    }
    const auto both = Register({ views[0], views[1] }, ct, truth, "pose " + std::to_string(k) + ", AP + lateral");
    EXPECT_LT(both.xi, 2.0) << "pose " << k;
    EXPECT_LT(both.mtre, 0.5) << "pose " << k;
    EXPECT_EQ(both.status, itk::RegistrationResult::Status::Ok) << "pose " << k;
    const auto one = Register({ views[0] }, ct, truth, "pose " + std::to_string(k) + ", AP alone");
    EXPECT_LT(one.xi, 10.0) << "pose " << k;
    // One view sees the depth (ty) through magnification only: said, not silent (its curvature ratio measured
    // 0.0044-0.0048 of tx's, the other axes 0.25 or more, both views 0.69 or more).
    EXPECT_EQ(one.status, itk::RegistrationResult::Status::Weak) << "pose " << k;
    worst[0] = std::max(worst[0], both.xi);
    worst[1] = std::max(worst[1], one.xi);
  }
  std::cout << "worst xi: AP + lateral " << worst[0] << " %, AP alone " << worst[1] << " %" << std::endl;
}

TEST(DetectorRegistration, WrongImagesAreNotSilent)
{
  // The AP radiograph mirrored left-right, turned upside down, and the lateral radiograph given as the AP view,
  // registered with each measure: the similarity at the answer lies below the measure's weak level and the status
  // is not ok (weak, or at the range's limit where the search ran into it), while the right two views stay ok and
  // above it. Measured (plastimatch 1.9.4, pose 0 of TwoSimulatedDetectorViewsOfTheChest): right MI 1.70-1.76,
  // CC 0.987-0.990, GC 0.66-0.78; wrong MI 0.38-0.70, CC 0.50-0.78, GC 0.10-0.17.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  WorkFolder                 folder;
  const auto                 ct = itk::CTVolumeReader::Read(path);
  auto                       views = ChestViews(ct);
  const lfdrr::DetectorModel model;
  const auto                 truth = RandomPoses(2027, 1, 5.0)[0];
  for (int v = 0; v < 2; ++v)
  {
    views[v].radiograph = lfdrr::SimulateRadiograph(path, ct, *views[v].geometry, truth, model, v, folder.path);
  }
  // The AP radiograph with its pixel (i, j) taken from (flip i, flip j) as asked.
  auto turned = [&](bool mirror, bool upsideDown) {
    const auto * in = views[0].radiograph.GetPointer();
    auto         out = DRRType::New();
    out->CopyInformation(in);
    out->SetRegions(in->GetLargestPossibleRegion());
    out->Allocate();
    const auto size = in->GetLargestPossibleRegion().GetSize();
    for (unsigned int j = 0; j < size[1]; ++j)
    {
      for (unsigned int i = 0; i < size[0]; ++i)
      {
        const unsigned int si = mirror ? size[0] - 1 - i : i, sj = upsideDown ? size[1] - 1 - j : j;
        out->GetBufferPointer()[j * size[0] + i] = in->GetBufferPointer()[sj * size[0] + si];
      }
    }
    return out;
  };
  for (const char * measure : { "mi", "cc", "gc" })
  {
    const double level = itk::SimilarityMeasure::Create(measure)->GetWeakSimilarity();
    ASSERT_TRUE(std::isfinite(level)) << measure;
    const auto right = Register({ views[0], views[1] }, ct, truth, std::string(measure) + ", right", measure);
    EXPECT_EQ(right.status, itk::RegistrationResult::Status::Ok) << measure;
    EXPECT_GT(right.similarity, level) << measure;
    std::vector<std::pair<std::string, RadiographRegistration::View>> wrong(3, { "", views[0] });
    wrong[0].first = "AP mirrored";
    wrong[0].second.radiograph = turned(true, false);
    wrong[1].first = "AP upside down";
    wrong[1].second.radiograph = turned(false, true);
    wrong[2].first = "lateral as AP";
    wrong[2].second.radiograph = views[1].radiograph;
    for (const auto & [label, view] : wrong)
    {
      const auto outcome = Register({ view }, ct, truth, std::string(measure) + ", " + label, measure);
      EXPECT_NE(outcome.status, itk::RegistrationResult::Status::Ok) << measure << ", " << label;
      EXPECT_LT(outcome.similarity, level) << measure << ", " << label;
    }
  }
}

namespace
{
// The AP and lateral views of ChestViews() with slabs of the CT region `region` (the whole CT by default).
std::array<RadiographRegistration::View, 2>
ChestViewsOf(const VolumeType * ct, const itk::CTRegion & region)
{
  auto views = ChestViews(ct);
  if (!region.IsSet())
  {
    return views;
  }
  for (auto & view : views)
  {
    auto slabGeometry = itk::LightSlabGeometry::New();
    slabGeometry->Fit(*view.geometry, ct, { { 5, 5, 5, 5, 5, 5 } }, 32, 32, 256, 256);
    auto slab = itk::LightSlabImageFilter<VolumeType>::New();
    slab->SetInput(ct);
    slab->SetSlabGeometry(slabGeometry);
    slab->SetCTRegion(region);
    slab->Update();
    view.slab = slab->GetSlab();
  }
  return views;
}

// One two-view registration (light field, intensities as Register() above) of `views` with the CT region
// `region`, the metric `metric` (a name or two joined by '+', as --metric) and the pyramid `shrink` (empty: the
// registration's choice): the found pose.
ProjectionGeometry::PoseType
RegisterPose(const std::vector<RadiographRegistration::View> & views, const itk::CTRegion & region,
             const std::string & metric = "mi", const std::vector<unsigned int> & shrink = {},
             const ProjectionGeometry::PoseType & initial = {}, double restarts = 0.0,
             const std::string & wholeCTFirst = {}, unsigned int restartRounds = 1, unsigned int restartSteps = 1)
{
  auto registration = RadiographRegistration::New();
  auto settings = registration->GetSettings();
  settings.wholeCTFirst = wholeCTFirst;
  settings.restartRounds = restartRounds;
  settings.restartSteps = restartSteps;
  RadiographRegistration::ParseMetricName(metric, settings.similarity, settings.refinementSimilarity);
  settings.initialPose = initial;
  settings.restartDegrees = restarts;
  settings.radiograph = RadiographRegistration::RadiographEnum::Intensity;
  settings.i0 = 0.0;
  settings.collimator = true;
  settings.ctRegion = region;
  settings.shrinkFactors = shrink;
  registration->SetSettings(settings);
  for (const auto & view : views)
  {
    registration->AddView(view);
  }
  registration->Update();
  return registration->GetPose();
}
} // namespace

namespace
{
// The breathing chest's bench (both spine tests): the planning CT, the treatment day's CT (lfdrr::BreathingCT of
// the spine box, seed 2027) in a work folder, the spine's grid, the two seeded poses and the bone region (the
// vertebrae box from 100 HU, inside).
struct BreathingChestBench
{
  explicit BreathingChestBench(const std::string & path)
    : ct(itk::CTVolumeReader::Read(path))
  {
    lfdrr::BreathingDeformation breathing;
    breathing.rigidBox = lfdrr::ChestSpineBox;
    breathing.seed = 2027;
    treatmentDay = lfdrr::WriteBreathingCT(ct, breathing, folder.path);
    deformed = itk::CTVolumeReader::Read(treatmentDay);
    bone.HUMin = 100.0;
    bone.HasBox = true;
    bone.Box = lfdrr::ChestVertebraeBox;
    bone.BoxMode = itk::CTRegion::BoxModeEnum::Inside;
  }
  WorkFolder                                 folder;
  VolumeType::Pointer                        ct;
  std::string                                treatmentDay;
  VolumeType::Pointer                        deformed;
  std::vector<ProjectionGeometry::PointType> spine = lfdrr::BoxTargetPoints(lfdrr::ChestSpineBox);
  std::vector<ProjectionGeometry::PoseType>  poses = RandomPoses(2027, 2, 5.0);
  itk::CTRegion                              bone;
};
} // namespace

TEST(DetectorRegistration, TheSpineOfABreathingChest)
{
  // "Treatment day": the radiographs (AP and lateral, the default detector model) are simulated from the chest CT
  // deformed by lfdrr::BreathingCT (chest wall up to 6 mm anterior, lower chest up to 12 mm inferior, nothing
  // inside lfdrr::ChestSpineBox, rising over 40 mm from it); the registration uses the CT as it is, the planning
  // CT. The spine did not move: its mTRE (a 5 x 5 x 5 grid of the spine box) is measured, for the same 2 seeded
  // poses and noise seeds, on the radiographs as planned and on the breathing ones, registered with the whole CT
  // (MI; MI + GC) and with the bone: the voxels from 100 HU of the vertebrae box (lfdrr::ChestVertebraeBox, the
  // rays inside it), GC then the patches' gradient correlation (gc+pgc), pyramid 4-2-1.
  // Required: as planned, whole CT, spine mTRE < 0.5 mm (TwoSimulatedDetectorViewsOfTheChest's); breathing, with
  // the whole CT, worse than as planned (the bench moves what the registration sees); breathing, the bone: better
  // than the whole CT with MI at each pose and below 1.2 mm (measured 0.89 and 1.02 mm; the whole CT with MI 4.56
  // and 1.13 mm, with MI + GC 2.95 and 0.86 mm), and its sum over the poses below 0.7 times MI + GC's (measured
  // 0.52 times). The table is in docs/BENCHMARKS.md ("A breathing chest").
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  const BreathingChestBench  bench(path);
  const lfdrr::DetectorModel model;
  const auto & [folder, ct, treatmentDay, deformed, spine, poses, bone] = bench;
  struct Condition
  {
    std::string               name;
    bool                      warped;
    bool                      bone;
    std::string               metric;
    std::vector<unsigned int> shrink;
  };
  const std::vector<Condition> conditions = {
    { "as planned, whole CT, mi", false, false, "mi", {} },
    { "breathing, whole CT, mi", true, false, "mi", {} },
    { "breathing, whole CT, mi+gc", true, false, "mi+gc", {} },
    { "as planned, vertebrae >= 100 HU inside, gc+pgc", false, true, "gc+pgc", { 4, 2, 1 } },
    { "breathing, vertebrae >= 100 HU inside, gc+pgc", true, true, "gc+pgc", { 4, 2, 1 } }
  };
  const std::array<RadiographRegistration::View, 2> slabViews[2] = { ChestViewsOf(ct, {}), ChestViewsOf(ct, bone) };
  std::vector<std::vector<double>>                  mtre(conditions.size());
  for (int k = 0; k < 2; ++k)
  {
    const auto &                    truth = poses[k];
    std::array<DRRType::Pointer, 2> radiographs[2];
    for (int warped = 0; warped < 2; ++warped)
    {
      for (int v = 0; v < 2; ++v)
      {
        radiographs[warped][v] = lfdrr::SimulateRadiograph(warped ? treatmentDay : path,
                                                           warped ? deformed.GetPointer() : ct.GetPointer(),
                                                           *slabViews[0][v].geometry,
                                                           truth,
                                                           model,
                                                           100 * k + v,
                                                           folder.path);
      }
    }
    for (std::size_t c = 0; c < conditions.size(); ++c)
    {
      auto pair = slabViews[conditions[c].bone ? 1 : 0];
      for (int v = 0; v < 2; ++v)
      {
        pair[v].radiograph = radiographs[conditions[c].warped ? 1 : 0][v];
      }
      const auto found = RegisterPose(
        { pair[0], pair[1] }, conditions[c].bone ? bone : itk::CTRegion{}, conditions[c].metric, conditions[c].shrink);
      mtre[c].push_back(PoseErrorMeasures::MeanTargetRegistrationError(*pair[0].geometry, truth, found, spine));
      std::cout << "pose " << k << ", " << conditions[c].name << ": spine mTRE " << mtre[c].back() << " mm; errors";
      for (int a = 0; a < 6; ++a)
      {
        std::cout << " " << truth[a] - found[a];
      }
      std::cout << std::endl;
    }
    EXPECT_LT(mtre[0][k], 0.5) << "pose " << k;
    EXPECT_GT(mtre[1][k], mtre[0][k]) << "pose " << k;
    EXPECT_LT(mtre[4][k], mtre[1][k]) << "pose " << k;
    EXPECT_LT(mtre[4][k], 1.2) << "pose " << k;
  }
  // On average over the poses the bone beats the whole CT with MI + GC too (at pose 1, where the breathing moved
  // little in front of the spine, MI + GC's 0.86 mm is below the bone's 1.02 mm: the bone's error is the
  // detector noise in its narrow shadow, about 1 mm as planned too, not the motion).
  EXPECT_LT(mtre[4][0] + mtre[4][1], 0.7 * (mtre[2][0] + mtre[2][1]));
}

TEST(DetectorRegistration, TheSpineOfABreathingChestWithRestarts)
{
  // The bone recipe of TheSpineOfABreathingChest (the vertebrae box from 100 HU, inside, pyramid 4-2-1) with GC and
  // the registration's local restarts (Settings::restartDegrees 1.5: GC at full resolution again from the answer
  // turned by +/-1.5 degrees about each axis through the box's centre, the best kept), on breathing radiographs at a
  // radiograph's exposure (the detector model's i0 100000 photons per unattenuated pixel, where the 8 poses of
  // docs/BENCHMARKS.md meet the target, "The bone recipe with restarts"), for that test's 2 poses and noise seeds.
  // Required: the restarts' cost never above the answer's without them, their DRRs counted, the spine mTRE below
  // 1 mm at each pose (measured 0.49 and 0.91 mm; without restarts 0.74 and 0.90 mm) and their sum below the sum
  // without restarts.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  const BreathingChestBench bench(path);
  lfdrr::DetectorModel      model;
  model.i0 = 100000.0;
  const auto & [folder, ct, treatmentDay, deformed, spine, poses, bone] = bench;
  auto   views = ChestViewsOf(ct, bone);
  double sums[2] = { 0.0, 0.0 }; // the spine mTRE over the poses without and with restarts
  for (int k = 0; k < 2; ++k)
  {
    const auto & truth = poses[k];
    for (int v = 0; v < 2; ++v)
    {
      views[v].radiograph = lfdrr::SimulateRadiograph(
        treatmentDay, deformed.GetPointer(), *views[v].geometry, truth, model, 100 * k + v, folder.path);
    }
    RadiographRegistration::Pointer registrations[2];
    double                          mtres[2] = { 0.0, 0.0 };
    for (int restarts = 0; restarts < 2; ++restarts)
    {
      auto registration = RadiographRegistration::New();
      auto settings = registration->GetSettings();
      settings.similarity = "gc";
      settings.radiograph = RadiographRegistration::RadiographEnum::Intensity;
      settings.i0 = 0.0;
      settings.collimator = true;
      settings.ctRegion = bone;
      settings.shrinkFactors = { 4, 2, 1 };
      settings.restartDegrees = restarts ? 1.5 : 0.0;
      registration->SetSettings(settings);
      registration->AddView(views[0]);
      registration->AddView(views[1]);
      registration->Update();
      const double mtre =
        PoseErrorMeasures::MeanTargetRegistrationError(*views[0].geometry, truth, registration->GetPose(), spine);
      std::cout << "pose " << k << (restarts ? ", restarts 1.5" : ", no restarts") << ": spine mTRE " << mtre
                << " mm, cost " << registration->GetCost() << ", " << registration->GetNumberOfEvaluations()
                << " DRRs, " << registration->GetSeconds() << " s" << std::endl;
      if (restarts)
      {
        EXPECT_LT(mtre, 1.0) << "pose " << k;
      }
      registrations[restarts] = registration;
      mtres[restarts] = mtre;
    }
    EXPECT_LE(registrations[1]->GetCost(), registrations[0]->GetCost()) << "pose " << k;
    EXPECT_GT(registrations[1]->GetNumberOfEvaluations(), registrations[0]->GetNumberOfEvaluations()) << "pose " << k;
    sums[0] += mtres[0];
    sums[1] += mtres[1];
  }
  EXPECT_LT(sums[1], sums[0]);
}

TEST(DetectorRegistration, TheSpineOfABreathingChestFromTheWholeCTThroughATaperedBox)
{
  // The two-step bone registration of docs/BENCHMARKS.md ("The two steps in one registration"), on
  // TheSpineOfABreathingChest's bench (breathing radiographs at the detector model's default exposure, its 2 poses
  // and noise seeds), in one registration (Settings::wholeCTFirst): the whole CT first (mi+gc, the pyramid from the
  // range), then, from its answer (inside the range, searched within the range of it), GC on the voxels from 100 HU
  // of the vertebrae box widened by 6 mm (x, y) and 10 mm (z) on each side, tapered over those 6 mm
  // (CTRegion::BoxTaper), pyramid 4-2-1, restarts 1.5 degrees in two steps (1.5 and 3 degrees) and at most 3 rounds.
  // Required: the spine mTRE below 1 mm at each pose, and the sum over the poses below that of the hard vertebrae
  // box's GC from the nominal pose (measured 0.41 and 0.48 mm, as with one step, against 0.82 and 1.12 mm).
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_DETECTOR_REQUIRE_PLASTIMATCH();
  const BreathingChestBench  bench(path);
  const lfdrr::DetectorModel model;
  const auto & [folder, ct, treatmentDay, deformed, spine, poses, bone] = bench;
  itk::CTRegion tapered = bone;
  const double  widen[3] = { 6.0, 6.0, 10.0 };
  for (int d = 0; d < 3; ++d)
  {
    tapered.Box[d] -= widen[d];
    tapered.Box[d + 3] += widen[d];
  }
  tapered.BoxTaper = 6.0;
  auto   whole = ChestViewsOf(ct, {});
  auto   hard = ChestViewsOf(ct, bone);
  auto   soft = ChestViewsOf(ct, tapered);
  double sums[2] = { 0.0, 0.0 }; // the hard box, the two steps
  for (int k = 0; k < 2; ++k)
  {
    const auto & truth = poses[k];
    for (int v = 0; v < 2; ++v)
    {
      whole[v].radiograph = lfdrr::SimulateRadiograph(
        treatmentDay, deformed.GetPointer(), *whole[v].geometry, truth, model, 100 * k + v, folder.path);
      hard[v].radiograph = soft[v].radiograph = whole[v].radiograph;
    }
    for (int v = 0; v < 2; ++v)
    {
      soft[v].wholeSlab = whole[v].slab;
    }
    const auto   found = RegisterPose({ soft[0], soft[1] }, tapered, "gc", { 4, 2, 1 }, {}, 1.5, "mi+gc", 3, 2);
    const double mtre = PoseErrorMeasures::MeanTargetRegistrationError(*whole[0].geometry, truth, found, spine);
    const double hardMTRE = PoseErrorMeasures::MeanTargetRegistrationError(
      *whole[0].geometry, truth, RegisterPose({ hard[0], hard[1] }, bone, "gc", { 4, 2, 1 }), spine);
    std::cout << "pose " << k << ": the two steps, spine mTRE " << mtre << " mm; the hard box from nominal " << hardMTRE
              << " mm" << std::endl;
    EXPECT_LT(mtre, 1.0) << "pose " << k;
    sums[0] += hardMTRE;
    sums[1] += mtre;
  }
  EXPECT_LT(sums[1], sums[0]);
}
