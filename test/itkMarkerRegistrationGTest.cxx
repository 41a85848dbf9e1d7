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
#include "itkMarkerRegistration.h"
#include "itkPoseErrorMeasures.h"
#include "lfdrrTestUtilities.h"

#include "gtest/gtest.h"

#include <random>

namespace
{
using itk::MarkerRegistration;
using itk::ProjectionGeometry;
using Pose = MarkerRegistration::PoseType;
using Point = MarkerRegistration::PointType;
using Pixel = MarkerRegistration::PixelType;

Point
P(double x, double y, double z)
{
  Point p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}

const Point Isocenter = P(12.0, -30.0, 45.0);

ProjectionGeometry::Pointer
View(double gantry)
{
  ProjectionGeometry::SpacingType spacing;
  spacing.Fill(0.4);
  return ProjectionGeometry::FromConventional(1000, 1500, gantry, Isocenter, { { 768, 768 } }, spacing);
}

// Four seeds about the isocenter, not coplanar.
std::vector<Point>
Seeds()
{
  return { P(Isocenter[0] + 9, Isocenter[1] + 4, Isocenter[2] - 7),
           P(Isocenter[0] - 11, Isocenter[1] + 2, Isocenter[2] + 5),
           P(Isocenter[0] + 3, Isocenter[1] - 10, Isocenter[2] + 12),
           P(Isocenter[0] - 4, Isocenter[1] + 12, Isocenter[2] - 9) };
}

// Where the seeds, moved by the pose, project (exact: ProjectToPixel of ITK's Euler3DTransform of them).
std::vector<Pixel>
Project(const ProjectionGeometry & g, const Pose & pose, const std::vector<Point> & points)
{
  const auto         motion = g.MakePoseTransform(pose);
  std::vector<Pixel> out;
  for (const auto & p : points)
  {
    Pixel ij;
    EXPECT_TRUE(g.ProjectToPixel(motion->TransformPoint(p), ij));
    out.push_back(ij);
  }
  return out;
}

// The mTRE's points: a 5 x 5 x 5 grid over a 60 mm box about the seeds' centre.
std::vector<Point>
Box(const std::vector<Point> & seeds)
{
  Point centre = P(0, 0, 0);
  for (const auto & s : seeds)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] += s[d] / seeds.size();
    }
  }
  std::vector<Point> points;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k)
        points.push_back(P(centre[0] - 30 + 15 * i, centre[1] - 30 + 15 * j, centre[2] - 30 + 15 * k));
  return points;
}

double
MTRE(const Pose & exact, const Pose & found, const std::vector<Point> & seeds)
{
  return itk::PoseErrorMeasures::MeanTargetRegistrationError(*View(0), exact, found, Box(seeds));
}

// Starts 20 to 29 mm (mTRE) from the truth: translations of 12 to 18 mm per axis and rotations of 2 to 5 degrees.
std::vector<Pose>
FarStarts(const Pose & truth)
{
  const Pose        offsets[] = { { 15, -12, 14, 3, -2, 4 },
                                  { -16, 13, -12, -4, 3, 2 },
                                  { 12, 16, -15, 2, 5, -3 },
                                  { -14, -15, 16, -5, -2, -4 },
                                  { 18, 12, 13, 4, 4, 5 } };
  std::vector<Pose> starts;
  for (const auto & o : offsets)
  {
    Pose start;
    for (unsigned int a = 0; a < 6; ++a)
    {
      start[a] = truth[a] + o[a];
    }
    starts.push_back(start);
  }
  return starts;
}

MarkerRegistration::Pointer
Make(const std::vector<Point> & ct, const std::vector<ProjectionGeometry::Pointer> & views,
     const std::vector<std::vector<Pixel>> & found, const Pose & start)
{
  auto r = MarkerRegistration::New();
  r->SetCTMarkers(ct);
  for (size_t v = 0; v < views.size(); ++v)
  {
    r->AddView(views[v], found[v]);
  }
  r->SetInitialPose(start);
  return r;
}

const Pose Truth = { { 3.0, -2.0, 4.0, 2.0, -1.5, 1.0 } };
} // namespace

// The analytic d(i, j)/d(pose) against central differences of ProjectToPixel on ITK's Euler3DTransform (the
// projection and the pose convention are not ours to re-derive), and the projection itself against it.
TEST(MarkerRegistration, JacobianMatchesFiniteDifferences)
{
  std::mt19937                           random(7);
  std::uniform_real_distribution<double> offset(-60.0, 60.0), angle(-10.0, 10.0), shift(-20.0, 20.0);
  for (double gantry : { 0.0, 90.0, 37.0 })
  {
    const auto g = View(gantry);
    for (int trial = 0; trial < 20; ++trial)
    {
      const Point p = P(Isocenter[0] + offset(random), Isocenter[1] + offset(random), Isocenter[2] + offset(random));
      const Pose  pose = {
         { shift(random), shift(random), shift(random), angle(random), angle(random), angle(random) }
      };
      Pixel                                ij;
      std::array<std::array<double, 6>, 2> J;
      ASSERT_TRUE(MarkerRegistration::ComputeJacobian(*g, pose, p, ij, &J));
      Pixel exact;
      ASSERT_TRUE(g->ProjectToPixel(g->MakePoseTransform(pose)->TransformPoint(p), exact));
      EXPECT_NEAR(ij[0], exact[0], 1e-9);
      EXPECT_NEAR(ij[1], exact[1], 1e-9);
      for (unsigned int a = 0; a < 6; ++a)
      {
        constexpr double h = 1e-4;
        Pose             plus = pose, minus = pose;
        plus[a] += h;
        minus[a] -= h;
        Pixel up, down;
        ASSERT_TRUE(g->ProjectToPixel(g->MakePoseTransform(plus)->TransformPoint(p), up));
        ASSERT_TRUE(g->ProjectToPixel(g->MakePoseTransform(minus)->TransformPoint(p), down));
        for (unsigned int c = 0; c < 2; ++c)
        {
          // Central differences err by h^2/6 f''' (~1e-9 here); pixels per mm are ~6, per degree ~1-10.
          EXPECT_NEAR(J[c][a], (up[c] - down[c]) / (2 * h), 1e-6) << "gantry " << gantry << " axis " << a;
        }
      }
    }
  }
}

// Exact projections, AP and lateral: from starts 20 to 29 mm away the pose to < 0.05 mm, six degrees of freedom,
// no marker moved; with detections of other things on the radiographs too.
TEST(MarkerRegistration, FarStartsFindThePose)
{
  const auto                                     seeds = Seeds();
  const std::vector<ProjectionGeometry::Pointer> views = { View(0), View(90) };
  std::vector<std::vector<Pixel>> found = { Project(*views[0], Truth, seeds), Project(*views[1], Truth, seeds) };
  for (bool distractors : { false, true })
  {
    auto detections = found;
    if (distractors)
    {
      // Calcifications and the like, away from the seeds, in a different order in each view.
      detections[0].insert(detections[0].begin(), { { 100.0, 650.0 }, { 620.0, 90.0 } });
      detections[1].push_back({ 80.0, 120.0 });
      std::reverse(detections[1].begin(), detections[1].end());
    }
    for (const auto & start : FarStarts(Truth))
    {
      const double before = MTRE(Truth, start, seeds);
      EXPECT_GE(before, 20.0);
      EXPECT_LE(before, 29.0);
      auto r = Make(seeds, views, detections, start);
      r->Update();
      const auto & result = r->GetResult();
      EXPECT_LT(MTRE(Truth, result.pose, seeds), 0.05) << "from " << before << " mm, distractors " << distractors;
      EXPECT_EQ(result.degreesOfFreedom, 6u);
      EXPECT_EQ(result.pairs, 8u);
      EXPECT_LT(result.rmsResidual, 1e-6);
      EXPECT_LT(result.seconds, 1.0);
      for (size_t m = 0; m < seeds.size(); ++m)
      {
        EXPECT_FALSE(result.markers[m].moved);
        ASSERT_TRUE(result.markers[m].found[0] && result.markers[m].found[1]);
        EXPECT_NEAR((*result.markers[m].found[0])[0], found[0][m][0], 0.0);
        ASSERT_TRUE(result.markers[m].triangulated);
        EXPECT_LT(result.markers[m].offset, 1e-6);
        EXPECT_LT(result.markers[m].residual, 1e-6);
      }
      EXPECT_TRUE(result.notes.empty());
    }
  }
}

// One seed 6 mm from where the CT has it: exactly that one flagged, the pose from the others < 0.5 mm.
TEST(MarkerRegistration, MigratedSeedIsFlaggedAndLeftOut)
{
  const auto                                     seeds = Seeds();
  const std::vector<ProjectionGeometry::Pointer> views = { View(0), View(90) };
  for (size_t migrated = 0; migrated < seeds.size(); ++migrated)
  {
    auto actual = seeds;
    actual[migrated][0] += 6.0 * 0.6;
    actual[migrated][1] -= 6.0 * 0.48;
    actual[migrated][2] += 6.0 * 0.64; // 6 mm
    const std::vector<std::vector<Pixel>> found = { Project(*views[0], Truth, actual),
                                                    Project(*views[1], Truth, actual) };
    for (const auto & start : FarStarts(Truth))
    {
      auto r = Make(seeds, views, found, start);
      r->Update();
      const auto & result = r->GetResult();
      for (size_t m = 0; m < seeds.size(); ++m)
      {
        EXPECT_EQ(result.markers[m].moved, m == migrated) << "marker " << m << ", migrated " << migrated;
      }
      EXPECT_NEAR(result.markers[migrated].offset, 6.0, 0.5);
      EXPECT_LT(MTRE(Truth, result.pose, seeds), 0.5);
      // Three seeds are left: still six degrees of freedom, the note says which moved.
      EXPECT_EQ(result.degreesOfFreedom, 6u);
      EXPECT_EQ(result.pairs, 6u);
      ASSERT_EQ(result.notes.size(), 1u);
      EXPECT_NE(result.notes[0].find("marker " + std::to_string(migrated + 1) + " moved"), std::string::npos);
    }
  }
}

// Two markers: the translations only, rotations held at the start, and said.
TEST(MarkerRegistration, TwoMarkersSolveTheTranslations)
{
  const std::vector<Point>                       two = { Seeds()[0], Seeds()[1] };
  const std::vector<ProjectionGeometry::Pointer> views = { View(0), View(90) };
  const Pose                                     truth = { { 3.0, -2.0, 4.0, 1.0, 0.5, -1.0 } };
  const std::vector<std::vector<Pixel>> found = { Project(*views[0], truth, two), Project(*views[1], truth, two) };
  const Pose                            start = { { 3.0 + 16, -2.0 - 13, 4.0 + 12, 1.0, 0.5, -1.0 } };
  auto                                  r = Make(two, views, found, start);
  r->Update();
  const auto & result = r->GetResult();
  EXPECT_EQ(result.degreesOfFreedom, 3u);
  for (unsigned int a = 0; a < 3; ++a)
  {
    EXPECT_NEAR(result.pose[a], truth[a], 1e-6);
    EXPECT_EQ(result.pose[3 + a], start[3 + a]);
  }
  ASSERT_EQ(result.notes.size(), 1u);
  EXPECT_NE(result.notes[0].find("translations only"), std::string::npos);

  // Three collinear markers are two as far as rotations go.
  const std::vector<Point> line = {
    two[0], two[1], P(0.5 * (two[0][0] + two[1][0]), 0.5 * (two[0][1] + two[1][1]), 0.5 * (two[0][2] + two[1][2]))
  };
  auto collinear = Make(line, views, { Project(*views[0], truth, line), Project(*views[1], truth, line) }, start);
  collinear->Update();
  EXPECT_EQ(collinear->GetResult().degreesOfFreedom, 3u);
  EXPECT_NEAR(collinear->GetResult().pose[0], truth[0], 1e-6);
}

// Input the solver cannot use: one line each, saying what.
TEST(MarkerRegistration, BadInputIsRefusedInOneLine)
{
  const auto                                     seeds = Seeds();
  const std::vector<ProjectionGeometry::Pointer> views = { View(0), View(90) };
  const std::vector<std::vector<Pixel>> found = { Project(*views[0], Truth, seeds), Project(*views[1], Truth, seeds) };
  const auto                            refusal = [](MarkerRegistration * r) {
    const auto message = lfdrr_test::Refusal([r] { r->Update(); });
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  };
  auto none = Make({}, views, found, Truth);
  EXPECT_NE(refusal(none).find("no markers in the CT"), std::string::npos);

  // One seed found on each radiograph (the same one): fewer than two markers paired.
  auto       one = Make(seeds, views, { { found[0][2] }, { found[1][2] } }, Truth);
  const auto fewer = refusal(one);
  EXPECT_NE(fewer.find("fewer than two markers paired"), std::string::npos) << fewer;
  EXPECT_NE(fewer.find("view 2: 1 found, 1 paired"), std::string::npos) << fewer;
  auto nothing = Make(seeds, views, { { found[0][2] }, {} }, Truth);
  EXPECT_NE(refusal(nothing).find("fewer than two markers found"), std::string::npos);

  // Two CT markers closer than their size.
  auto close = seeds;
  close[3] = P(close[1][0] + 1.5, close[1][1], close[1][2]);
  auto twins = Make(close, views, found, Truth);
  twins->SetMarkerSize(3.0);
  const auto closer = refusal(twins);
  EXPECT_NE(closer.find("CT markers 2 and 4 are 1.5 mm apart, closer than their size (3 mm)"), std::string::npos)
    << closer;

  // A list of another frame: outside the CT.
  lfdrr_test::VolumeType::SizeType    size = { { 40, 40, 30 } };
  lfdrr_test::VolumeType::SpacingType spacing;
  spacing.Fill(2.0);
  lfdrr_test::VolumeType::PointType origin;
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = Isocenter[d] - 30.0;
  }
  lfdrr_test::VolumeType::DirectionType direction;
  direction.SetIdentity();
  const auto ct = lfdrr_test::MakeVolume(size, spacing, origin, direction);
  EXPECT_NO_THROW(MarkerRegistration::VerifyMarkersInside(seeds, ct, "seeds.csv"));
  auto shifted = seeds;
  for (auto & s : shifted)
  {
    s[2] += 500.0; // another frame's origin
  }
  const auto outside = lfdrr_test::Refusal([&] { MarkerRegistration::VerifyMarkersInside(shifted, ct, "seeds.csv"); });
  EXPECT_EQ(outside.find('\n'), std::string::npos);
  EXPECT_EQ(outside.rfind("seeds.csv: marker 1 at", 0), 0u) << outside;
  EXPECT_NE(outside.find("lies outside the CT"), std::string::npos) << outside;
}

// The same input, the same bits.
TEST(MarkerRegistration, Deterministic)
{
  const auto                                     seeds = Seeds();
  const std::vector<ProjectionGeometry::Pointer> views = { View(0), View(90) };
  const std::vector<std::vector<Pixel>> found = { Project(*views[0], Truth, seeds), Project(*views[1], Truth, seeds) };
  auto                                  a = Make(seeds, views, found, FarStarts(Truth)[0]);
  auto                                  b = Make(seeds, views, found, FarStarts(Truth)[0]);
  a->Update();
  b->Update();
  for (unsigned int k = 0; k < 6; ++k)
  {
    EXPECT_EQ(a->GetResult().pose[k], b->GetResult().pose[k]);
  }
}
