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
// RegistrationTracker: a short rigid motion sequence of the phantom (breathing-like superior-inferior sine, a
// drift, a sudden 3 mm shift, seeded rotation jitter), AP and lateral frames ray cast exactly (not by the light
// field that registers them), tracked frame after frame from the last good pose.
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkImageFileWriter.h"
#include "itkLightSlabImageFilter.h"
#include "itkPoseErrorMeasures.h"
#include "itkRayCastDRRImageFilter.h"
#include "itkRegistrationTracker.h"
#include "itkTrackingStream.h"
#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace
{
using CTType = itk::Image<float, 3>;
using TrackerType = itk::RegistrationTracker;
using PoseType = TrackerType::PoseType;
using RadiographType = TrackerType::RadiographType;

constexpr unsigned int Frames = 8;

// The poses of the sequence at 15 frames/s: tz (superior-inferior) 1.5 sin(2 pi t / 1.2 s) (3 mm from peak to
// peak), tx drifting 0.1 mm a frame, ty shifted by 3 mm from frame 6 on, rotations jittering by up to 0.2 degrees.
std::vector<PoseType>
MotionSequence(unsigned int frames)
{
  std::mt19937                           random(29);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::vector<PoseType>                  poses;
  for (unsigned int k = 0; k < frames; ++k)
  {
    const double t = k / 15.0;
    PoseType     p{ { 0.1 * k, k >= 6 ? 3.0 : 0.0, 1.5 * std::sin(2.0 * itk::Math::pi * t / 1.2), 0, 0, 0 } };
    for (int a = 3; a < 6; ++a)
    {
      p[a] = jitter(random);
    }
    poses.push_back(p);
  }
  return poses;
}

struct Bench
{
  CTType::Pointer                                        ct;
  std::vector<itk::ProjectionGeometry::Pointer>          geometries;
  std::vector<itk::LightSlab::ConstPointer>              slabs;
  std::vector<PoseType>                                  poses;
  std::vector<std::vector<RadiographType::ConstPointer>> frames; // per frame, per view
};

const Bench &
TheBench()
{
  static const Bench b = [] {
    Bench b;
    auto  phantom = itk::AnthropomorphicPhantomImageSource<CTType>::New();
    phantom->SetSize(64);
    phantom->Update();
    b.ct = phantom->GetOutput();
    std::array<itk::Point<double, 3>, 8> corners;
    for (int k = 0; k < 8; ++k)
    {
      itk::ContinuousIndex<double, 3> index;
      for (int d = 0; d < 3; ++d)
      {
        index[d] = (k >> d) & 1 ? 63.5 : -0.5;
      }
      b.ct->TransformContinuousIndexToPhysicalPoint(index, corners[k]);
    }
    itk::ProjectionGeometry::PointType iso;
    iso.Fill(0.0);
    b.poses = MotionSequence(Frames);
    b.frames.resize(Frames);
    for (double gantry : { 0.0, 90.0 })
    {
      auto geometry = itk::ProjectionGeometry::FromConventional(
        1000, 1500, gantry, iso, { { 96, 72 } }, itk::ProjectionGeometry::SpacingType(4.0));
      auto slabGeometry = itk::LightSlabGeometry::New();
      slabGeometry->Fit(*geometry, corners, { { 8, 8, 8, 5, 5, 5 } }, 8, 8, 96, 72);
      auto slab = itk::LightSlabImageFilter<CTType>::New();
      slab->SetInput(b.ct);
      slab->SetSlabGeometry(slabGeometry);
      slab->Update();
      b.geometries.push_back(geometry);
      b.slabs.push_back(slab->GetSlab());
      for (unsigned int k = 0; k < Frames; ++k)
      {
        auto drr = itk::RayCastDRRImageFilter<CTType>::New();
        drr->SetInput(b.ct);
        drr->SetGeometry(geometry);
        drr->SetTransform(geometry->MakePoseTransform(b.poses[k]));
        drr->SetConvertHUToAttenuation(true);
        drr->Update();
        b.frames[k].push_back(drr->GetOutput());
      }
    }
    return b;
  }();
  return b;
}

TrackerType::Pointer
MakeTracker(bool prediction = true, bool intensity = false)
{
  const Bench & b = TheBench();
  auto          tracker = TrackerType::New();
  for (std::size_t k = 0; k < b.geometries.size(); ++k)
  {
    TrackerType::View view;
    view.geometry = b.geometries[k];
    view.slab = b.slabs[k];
    tracker->AddView(view);
  }
  TrackerType::Settings settings;
  settings.range = { { 8, 8, 8, 5, 5, 5 } };
  settings.numberOfThreads = 2;
  settings.similarity = "mi";
  settings.refinementSimilarity = "gc";
  if (intensity)
  {
    settings.radiograph = itk::RadiographRegistrationEnums::Radiograph::Intensity;
  }
  tracker->SetSettings(TrackerType::MakeTrackingSettings(settings));
  tracker->SetPrediction(prediction);
  return tracker;
}

double
MTRE(const PoseType & truth, const PoseType & found)
{
  const Bench & b = TheBench();
  return itk::PoseErrorMeasures::MeanTargetRegistrationError(
    *b.geometries[0], truth, found, itk::PoseErrorMeasures::TargetPoints(b.ct));
}
} // namespace

// Every frame of the sequence, the sudden shift included, found from the last one; the same frames give the same
// poses.
TEST(RegistrationTracker, TracksABreathingSequence)
{
  const Bench & b = TheBench();
  // With and without the constant-velocity prediction (the default: on).
  for (const bool prediction : { true, false })
  {
    auto   tracker = MakeTracker(prediction);
    double worst = 0.0, sum = 0.0;
    for (unsigned int k = 0; k < Frames; ++k)
    {
      const auto & f = tracker->Track(b.frames[k]);
      const double e = MTRE(b.poses[k], f.pose);
      worst = std::max(worst, e);
      sum += e;
      EXPECT_EQ(f.status, TrackerType::FrameStatus::Ok) << "frame " << k << ": " << TrackerType::ToName(f.status);
      EXPECT_GT(f.seconds, 0.0);
      std::cout << "prediction " << prediction << " frame " << k << ": mTRE " << e << " mm, " << f.evaluations
                << " DRRs, " << f.seconds * 1000 << " ms" << std::endl;
    }
    std::cout << "prediction " << prediction << ": mean mTRE " << sum / Frames << " mm, worst " << worst << " mm"
              << std::endl;
    // Measured: worst 0.38-0.43 mm, mean 0.27-0.30 mm (the phantom at 6.25 mm voxels, 96x72 detectors of 4 mm
    // pixels; from the second frame on one pass of Powell's per run, 116-156 DRRs a frame).
    EXPECT_LT(worst, 0.6) << "prediction " << prediction;
    // Deterministic: the same frames again, the same poses to the bit.
    auto again = MakeTracker(prediction);
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_EQ(again->Track(b.frames[k]).pose, tracker->GetFrames()[k].pose) << "frame " << k;
    }
  }
}

// The same sequence as a flat-panel detector records it (test/lfdrrDetectorSimulator.h: beam hardening, a couch top
// absent from the CT, scatter, collimated borders, blur, Poisson noise at 4000 photons, each frame its own seed):
// converted, masked and tracked as the line integrals are.
TEST(RegistrationTracker, TracksDetectorFrames)
{
  const Bench &        b = TheBench();
  lfdrr::DetectorModel model;
  model.couchTop = lfdrr::CouchTopBelow(b.ct);
  auto   tracker = MakeTracker(true, true);
  double worst = 0.0;
  for (unsigned int k = 0; k < Frames; ++k)
  {
    std::vector<RadiographType::ConstPointer> set;
    for (unsigned int v = 0; v < 2; ++v)
    {
      set.push_back(lfdrr::SimulateDetector(b.frames[k][v], *b.geometries[v], model, 10 * k + v).GetPointer());
    }
    const auto & f = tracker->Track(set);
    const double e = MTRE(b.poses[k], f.pose);
    worst = std::max(worst, e);
    EXPECT_EQ(f.status, TrackerType::FrameStatus::Ok) << "frame " << k << ": " << TrackerType::ToName(f.status);
    std::cout << "detector frame " << k << ": mTRE " << e << " mm, " << f.evaluations << " DRRs" << std::endl;
  }
  std::cout << "detector frames: worst mTRE " << worst << " mm" << std::endl;
  // Measured: worst 1.00 mm (the line integrals': 0.12-0.43 mm), the noise and scatter of 96x72 frames of 4 mm
  // pixels over the CT's 320 mm grid of target points; a lost frame would be several mm off.
  EXPECT_LT(worst, 1.2);
}

// A frame far from the last (here the next frame's radiographs replaced by those 6 mm off) is flagged as a jump,
// and the frame after it starts from the last good pose, not from the jump.
TEST(RegistrationTracker, AJumpIsFlaggedAndTheNextFrameStartsFromTheLastGoodPose)
{
  const Bench & b = TheBench();
  auto          tracker = MakeTracker();
  tracker->Track(b.frames[0]);
  tracker->Track(b.frames[1]);
  const PoseType good = tracker->GetFrames()[1].pose;
  // The sudden 3 mm shift (frame 6) seen right after frame 1: 3 mm in ty plus the drift, under 4 mm: not a jump.
  // Twice that, with a threshold of 2 mm, is one.
  tracker->SetJumpThreshold(2.0, 3.0);
  const auto & jump = tracker->Track(b.frames[6]);
  EXPECT_EQ(jump.status, TrackerType::FrameStatus::Jump);
  ASSERT_FALSE(jump.reasons.empty());
  EXPECT_NE(jump.reasons.back().find("ty jumped "), std::string::npos) << jump.reasons.back();
  EXPECT_NEAR(jump.pose[1], b.poses[6][1], 0.5) << "the answer is still recorded";
  EXPECT_EQ(tracker->GetNextStart(), good);
  const auto & next = tracker->Track(b.frames[2]);
  EXPECT_EQ(next.start, good);
  EXPECT_EQ(next.status, TrackerType::FrameStatus::Ok);
  EXPECT_LT(MTRE(b.poses[2], next.pose), 1.0);
  EXPECT_NE(lfdrr_test::Refusal([&]() { tracker->SetJumpThreshold(0.0, 1.0); }).find("jump thresholds"),
            std::string::npos);
  EXPECT_NE(lfdrr_test::Refusal([&]() { tracker->Track({ b.frames[0][0] }); }).find("one radiograph per view"),
            std::string::npos);
}

// The registration is set for tracking: one pass of Powell's directions per run, the polarity kept from the first
// frame, a trust region of TrustRegionFactor times the jump thresholds about each start. A frame beyond the trust
// region (the 3 mm shift with thresholds of 1 mm: a region of 2 mm) is at-range-limit, naming the region; the next
// starts from the last good pose. With the AP view alone, every frame is weak (the depth), as its curvature says.
TEST(RegistrationTracker, TheRegistrationIsSetForTrackingAndFlagsItsLimits)
{
  const Bench & b = TheBench();
  auto          tracker = MakeTracker();
  auto *        registration = tracker->GetRegistration();
  EXPECT_TRUE(registration->GetReuseAcrossUpdates());
  ASSERT_TRUE(registration->GetTrustRegion());
  const double f = TrackerType::TrustRegionFactor;
  EXPECT_EQ(*registration->GetTrustRegion(),
            (itk::LightSlabGeometry::RangeType{ { f * 4, f * 4, f * 4, f * 3, f * 3, f * 3 } }));
  tracker->SetJumpThreshold(1.0, 3.0);
  EXPECT_EQ(*registration->GetTrustRegion(), (itk::LightSlabGeometry::RangeType{ { f, f, f, f * 3, f * 3, f * 3 } }));
  tracker->SetPrediction(false);
  // The first frame from the settings' start: their iterations; the next from its answer: one pass a run.
  const auto first = tracker->Track(b.frames[0]);
  EXPECT_EQ(registration->GetMaximumPasses(), 0u);
  const auto & beyond = tracker->Track(b.frames[6]);
  EXPECT_EQ(registration->GetMaximumPasses(), TrackerType::TrackingPasses);
  EXPECT_LT(beyond.evaluations, first.evaluations);
  EXPECT_EQ(beyond.status, TrackerType::FrameStatus::AtRangeLimit);
  ASSERT_FALSE(beyond.reasons.empty());
  EXPECT_NE(beyond.reasons[0].find("ty = "), std::string::npos) << beyond.reasons[0];
  EXPECT_NE(beyond.reasons[0].find("trust region"), std::string::npos) << beyond.reasons[0];
  EXPECT_LE(std::abs(beyond.pose[1] - beyond.start[1]), f * 1.05 + 1e-9);
  EXPECT_EQ(tracker->GetNextStart(), tracker->GetFrames()[0].pose);
  tracker->Track(b.frames[2]);
  EXPECT_EQ(registration->GetMaximumPasses(), 0u) << "after a flagged frame: from further off";

  auto ap = TrackerType::New();
  {
    TrackerType::View view;
    view.geometry = b.geometries[0];
    view.slab = b.slabs[0];
    ap->AddView(view);
  }
  ap->SetSettings(MakeTracker()->GetSettings());
  for (unsigned int k = 0; k < 3; ++k)
  {
    const auto & frame = ap->Track({ b.frames[k][0] });
    EXPECT_EQ(frame.status, TrackerType::FrameStatus::Weak) << "frame " << k;
    const bool named = std::any_of(frame.reasons.begin(), frame.reasons.end(), [](const std::string & r) {
      return r.find("weakly constrained") != std::string::npos;
    });
    EXPECT_TRUE(named) << "frame " << k;
  }
}

// The CSV: a header, one row a frame, the couch readout.
TEST(RegistrationTracker, FormatCSVAndPercentiles)
{
  std::vector<TrackerType::Frame> frames(3);
  for (unsigned int k = 0; k < 3; ++k)
  {
    frames[k].index = k;
    frames[k].pose = { { 1.0 + k, -2.0, 0.5, 0.25, 0, -1 } };
    frames[k].seconds = 0.01 * (3 - k);
    frames[k].couch.lateral = -1.0 - k;
  }
  frames[2].status = TrackerType::FrameStatus::Weak;
  const std::string csv = TrackerType::FormatCSV(frames);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,tx,ty,tz,rx,ry,rz,seconds,status,couch_lateral_mm,couch_longitudinal_mm,couch_vertical_mm,"
            "couch_pitch_deg,couch_roll_deg,couch_yaw_deg,couch_within_tolerance");
  EXPECT_NE(csv.find("\n2,3.0000,-2.0000,0.5000,0.2500,0.0000,-1.0000,0.010000,weak,-3.0000,"), std::string::npos)
    << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_DOUBLE_EQ(TrackerType::SecondsPercentile(frames, 50), 0.02);
  EXPECT_DOUBLE_EQ(TrackerType::SecondsPercentile(frames, 95), 0.03);
  EXPECT_DOUBLE_EQ(TrackerType::SecondsPercentile(frames, 0), 0.01);
}

// The frame folders: file-name order, hidden files left out; refusals name the folder or the frame.
TEST(RegistrationTracker, ListFramesAndReadFrame)
{
  namespace fs = std::filesystem;
  const std::string dir = lfdrr_test::OutputDir() + "/tracker_frames";
  fs::remove_all(dir);
  for (const char * view : { "a", "b", "empty", "short" })
  {
    fs::create_directories(dir + "/" + view);
  }
  for (const char * name : { "f02.txt", "f10.txt", "f01.txt", ".hidden" })
  {
    std::ofstream(dir + "/a/" + name) << "x";
    std::ofstream(dir + "/b/" + name) << "x";
  }
  std::ofstream(dir + "/short/f01.txt") << "x";
  const auto lists = TrackerType::ListFrames({ dir + "/a", dir + "/b" });
  ASSERT_EQ(lists.size(), 2u);
  ASSERT_EQ(lists[0].size(), 3u);
  EXPECT_EQ(fs::path(lists[0][0]).filename(), "f01.txt");
  EXPECT_EQ(fs::path(lists[0][2]).filename(), "f10.txt");
  auto refusal = [](const std::vector<std::string> & folders) {
    return lfdrr_test::Refusal([&]() { TrackerType::ListFrames(folders); });
  };
  EXPECT_NE(refusal({ dir + "/a", dir + "/empty" }).find("empty: no frames in the folder (view 2)"), std::string::npos)
    << refusal({ dir + "/a", dir + "/empty" });
  EXPECT_NE(refusal({ dir + "/a", dir + "/short" }).find("short: 1 frames, but "), std::string::npos);
  EXPECT_NE(refusal({ dir + "/none" }).find("none: not a folder of frames (view 1)"), std::string::npos);
  const Bench & b = TheBench();
  const auto notAnImage = lfdrr_test::Refusal([&]() { TrackerType::ReadFrame(lists[1][1], *b.geometries[0], 1, 1); });
  EXPECT_EQ(notAnImage.rfind("frame 2 of view 2 (" + lists[1][1] + "): ", 0), 0u) << notAnImage;
  // A frame of another size than the detector's.
  auto small = RadiographType::New();
  small->SetRegions(RadiographType::SizeType{ { 32, 32 } });
  small->Allocate(true);
  itk::WriteImage(small, dir + "/small.mha");
  const auto otherSize =
    lfdrr_test::Refusal([&]() { TrackerType::ReadFrame(dir + "/small.mha", *b.geometries[0], 0, 4); });
  EXPECT_EQ(otherSize.rfind("frame 5 of view 1 (" + dir + "/small.mha): ", 0), 0u) << otherSize;
  itk::WriteImage(b.frames[0][0], dir + "/good.mha");
  const auto good = TrackerType::ReadFrame(dir + "/good.mha", *b.geometries[0], 0, 0);
  EXPECT_EQ(good->GetLargestPossibleRegion().GetSize(), b.frames[0][0]->GetLargestPossibleRegion().GetSize());
}

// TrackingStream: a line's paths split at tabs only (spaces belong to a path), a final '\r' dropped, empty lines
// skipped, a last line without '\n' read; a line that does not give one path per view refused naming its frame set
// and line.
TEST(TrackingStream, LinesOfFramePaths)
{
  using Stream = itk::TrackingStream;
  EXPECT_EQ(Stream::ParseLine("a b/f 1.mha\tc/f1.mha", 2, 0, 1),
            (std::vector<std::string>{ "a b/f 1.mha", "c/f1.mha" }));
  EXPECT_EQ(Stream::ParseLine("c/f1.mha\r", 1, 0, 1), (std::vector<std::string>{ "c/f1.mha" }));
  EXPECT_TRUE(Stream::ParseLine("", 2, 0, 1).empty());
  EXPECT_TRUE(Stream::ParseLine("\r", 2, 0, 1).empty());
  auto refusal = [](const std::string & line, unsigned int views) {
    return lfdrr_test::Refusal([&]() { Stream::ParseLine(line, views, 4, 7); });
  };
  EXPECT_EQ(refusal("a.mha b.mha", 2),
            "frame set 5 (line 7 of the stream): 1 path for 2 views: give one frame path per view, in the views' "
            "order, separated by tabs");
  EXPECT_EQ(refusal("a\tb\tc", 2).rfind("frame set 5 (line 7 of the stream): 3 paths for 2 views: ", 0), 0u);
  EXPECT_EQ(refusal("a\tb", 1).rfind("frame set 5 (line 7 of the stream): 2 paths for 1 view: ", 0), 0u);
  EXPECT_EQ(refusal("a\t", 2), "frame set 5 (line 7 of the stream): the path of view 2 is empty");
  EXPECT_EQ(refusal(std::string("a\0b\tc", 5), 2), "frame set 5 (line 7 of the stream): the line holds a NUL byte");

  std::istringstream       in("a0\tb0\n\n\r\na1\tb1\r\na2\tb2");
  unsigned int             line = 0;
  std::vector<std::string> paths;
  ASSERT_TRUE(Stream::ReadFrameSet(in, 2, 0, line, paths));
  EXPECT_EQ(paths, (std::vector<std::string>{ "a0", "b0" }));
  EXPECT_EQ(line, 1u);
  ASSERT_TRUE(Stream::ReadFrameSet(in, 2, 1, line, paths));
  EXPECT_EQ(paths, (std::vector<std::string>{ "a1", "b1" }));
  EXPECT_EQ(line, 4u);
  ASSERT_TRUE(Stream::ReadFrameSet(in, 2, 2, line, paths));
  EXPECT_EQ(paths, (std::vector<std::string>{ "a2", "b2" }));
  EXPECT_FALSE(Stream::ReadFrameSet(in, 2, 3, line, paths));
  EXPECT_TRUE(paths.empty());
  std::istringstream wrong("a0\tb0\na1\n");
  line = 0;
  ASSERT_TRUE(Stream::ReadFrameSet(wrong, 2, 0, line, paths));
  EXPECT_EQ(lfdrr_test::Refusal([&]() {
              Stream::ReadFrameSet(wrong, 2, 1, line, paths);
            }).rfind("frame set 2 (line 2 of the stream): 1 path for 2 views", 0),
            0u);
}
