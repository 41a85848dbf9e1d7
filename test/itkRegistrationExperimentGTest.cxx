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
// RegistrationExperiment, the experiment driver of `lfdrr evaluate` and the detector benchmark, without a
// registration: pose and start sampling, the method and metric of a case, refusals, aggregation against values
// worked out by hand, and the Markdown and CSV it writes.
#include "itkRegistrationExperiment.h"

#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkLightSlabImageFilter.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Experiment = itk::RegistrationExperiment;
using PoseType = Experiment::PoseType;
using RangeType = Experiment::RangeType;
using Record = Experiment::Record;

const RangeType Range{ { 5, 6, 7, 3, 4, 2 } };

itk::ProjectionGeometry::Pointer
MakeGeometry(double gantry)
{
  itk::ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  return itk::ProjectionGeometry::FromConventional(
    1000, 1500, gantry, iso, { { 16, 12 } }, itk::ProjectionGeometry::SpacingType(4.0));
}

// The mTRE's points: the corners of a 100 mm cube about the isocenter.
std::vector<itk::ProjectionGeometry::PointType>
CubeCorners()
{
  std::vector<itk::ProjectionGeometry::PointType> points;
  for (int k = 0; k < 8; ++k)
  {
    itk::ProjectionGeometry::PointType p;
    for (int d = 0; d < 3; ++d)
    {
      p[d] = (k >> d) & 1 ? 50.0 : -50.0;
    }
    points.push_back(p);
  }
  return points;
}

// A record of a group: exact pose 0, found pose `found`, and its results.
Record
MakeRecord(const std::string & method, const std::string & metric, double xi, double mtre, double seconds,
           itk::SizeValueType evaluations, const PoseType & found = PoseType{})
{
  Record r;
  r.radiographs = "lfdrr";
  r.views = "one";
  r.metric = metric;
  r.method = method;
  r.found = found;
  r.xi = xi;
  r.mtre = mtre;
  r.seconds = seconds;
  r.evaluations = evaluations;
  return r;
}

// Group rc/mi: three registered (xi 12, 1, 5) and one refused; group lf/mi+gc: two (xi 3, 1.5); group lf/mi: one.
std::vector<Record>
MakeRecords()
{
  std::vector<Record> records{
    MakeRecord("rc", "mi", 12.0, 4.0, 3.0, 40, PoseType{ { 1, -2, 0, 0.5, 0, 0 } }),
    MakeRecord("lf", "mi+gc", 3.0, 1.0, 0.5, 15, PoseType{ { 0, 0, 3, 0, 0, -1 } }),
    MakeRecord("rc", "mi", 1.0, 0.5, 1.0, 10, PoseType{ { -2, 0, 0, 0, 1, 0 } }),
    MakeRecord("lf", "mi+gc", 1.5, 0.25, 1.5, 25, PoseType{ { 0, 0, -1, 0, 0, 3 } }),
    MakeRecord("rc", "mi", 5.0, 2.0, 2.0, 20, PoseType{ { 0, 2, 0, -0.5, 0, 0 } }),
    MakeRecord("lf", "mi", 0.5, 0.1, 0.2, 7),
  };
  Record refused = MakeRecord("rc", "mi", std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0);
  refused.error = "the radiograph is 8x8 pixels but the detector is 16x12";
  records.insert(records.begin() + 3, refused);
  return records;
}
} // namespace

TEST(RegistrationExperiment, PosesAreSeededAndWithinTheRange)
{
  const auto poses = Experiment::SamplePoses(7u, 50, Range);
  ASSERT_EQ(poses.size(), 50u);
  EXPECT_EQ(poses, Experiment::SamplePoses(7u, 50, Range));
  EXPECT_NE(poses, Experiment::SamplePoses(8u, 50, Range));
  for (const auto & pose : poses)
  {
    for (int a = 0; a < 6; ++a)
    {
      EXPECT_LE(std::abs(pose[a]), Range[a]);
    }
  }
  // The draws `lfdrr evaluate` and the benchmark have always made: six per pose, in axis order, uniform in [-1, 1)
  // times the range, so that a seed keeps its poses.
  std::mt19937                           rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto & pose : poses)
  {
    for (int a = 0; a < 6; ++a)
    {
      EXPECT_EQ(pose[a], Range[a] * unit(rng));
    }
  }
  // A generator goes on where the poses left it (evaluate draws its noise from there).
  std::mt19937 generator(7);
  const auto   first = Experiment::SamplePoses(generator, 20, Range);
  const auto   rest = Experiment::SamplePoses(generator, 30, Range);
  EXPECT_EQ(std::vector<PoseType>(poses.begin(), poses.begin() + 20), first);
  EXPECT_EQ(std::vector<PoseType>(poses.begin() + 20, poses.end()), rest);
  EXPECT_TRUE(Experiment::SamplePoses(7u, 0, Range).empty());
}

TEST(RegistrationExperiment, StartsCycleThroughTheTruthsAtTheProtocolsMTREs)
{
  auto protocol = itk::CaptureRangeProtocol::New();
  protocol->SetGeometry(MakeGeometry(0));
  protocol->SetTargetPoints(CubeCorners());
  protocol->SetRange({ { 20, 20, 20, 15, 15, 15 } });
  protocol->SetLowestInitialMTRE(0.0);
  protocol->SetHighestInitialMTRE(6.0);
  const auto truths = Experiment::SamplePoses(3u, 2, { { 5, 5, 5, 4, 4, 4 } });
  const auto starts = Experiment::SampleStarts(*protocol, truths, 5);
  const auto mtres = protocol->MakeInitialMTREs(5);
  ASSERT_EQ(starts.size(), 5u);
  for (unsigned int j = 0; j < 5; ++j)
  {
    EXPECT_EQ(starts[j].truth, j % 2);
    EXPECT_EQ(starts[j].initialMTRE, mtres[j]);
    EXPECT_EQ(starts[j].pose, protocol->MakeStartingPose(truths[j % 2], mtres[j], j));
    EXPECT_NEAR(protocol->MeanTargetRegistrationError(truths[j % 2], starts[j].pose), mtres[j], 1e-5);
  }
  EXPECT_TRUE(Experiment::SampleStarts(*protocol, truths, 0).empty());
  EXPECT_THROW(Experiment::SampleStarts(*protocol, {}, 3), itk::ExceptionObject);
}

TEST(RegistrationExperiment, MethodAndMetricChooseSlabsCTAndSimilarities)
{
  auto                              ct = Experiment::CTImageType::New();
  auto                              slab = itk::LightSlab::New();
  Experiment::Case                  c;
  itk::RadiographRegistration::View view;
  view.slab = slab;
  c.views = { view, view };

  auto lfc = c;
  Experiment::SetMethodAndMetric(lfc, "lfc", "mi+gc", ct);
  EXPECT_EQ(lfc.ct.GetPointer(), ct.GetPointer());
  EXPECT_EQ(lfc.views[1].slab.GetPointer(), slab.GetPointer());
  EXPECT_EQ(lfc.settings.similarity, "mi");
  ASSERT_TRUE(lfc.settings.refinementSimilarity.has_value());
  EXPECT_EQ(*lfc.settings.refinementSimilarity, "gc");

  auto lf = lfc;
  Experiment::SetMethodAndMetric(lf, "lf", "cc", ct);
  EXPECT_EQ(lf.ct.GetPointer(), nullptr);
  EXPECT_EQ(lf.views[0].slab.GetPointer(), slab.GetPointer());
  EXPECT_EQ(lf.settings.similarity, "cc");
  EXPECT_FALSE(lf.settings.refinementSimilarity.has_value());

  auto rc = c;
  Experiment::SetMethodAndMetric(rc, "rc", "gc", ct);
  EXPECT_EQ(rc.ct.GetPointer(), ct.GetPointer());
  EXPECT_EQ(rc.views[0].slab.GetPointer(), nullptr);
  EXPECT_EQ(rc.views[1].slab.GetPointer(), nullptr);

  EXPECT_THROW(Experiment::SetMethodAndMetric(rc, "xx", "mi", ct), itk::ExceptionObject);
  EXPECT_ANY_THROW(Experiment::SetMethodAndMetric(rc, "lf", "ssd", ct));
}

TEST(RegistrationExperiment, RefusalsAreThrownOrRecorded)
{
  Experiment::Case c; // no view: Update() refuses at once
  c.exact = { { 1, 2, 3, 4, 5, 6 } };
  EXPECT_ANY_THROW(Experiment::Register(c));
  const auto r = Experiment::Register(c, Experiment::Refusals::Record);
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(r.exact, c.exact);
  EXPECT_TRUE(std::isnan(r.xi));
  EXPECT_EQ(r.evaluations, 0u);
  // The plan's records carry the labels and what each combination adds, refused or not.
  Experiment::Plan plan;
  plan.viewSets = { { "none", {} } };
  plan.metrics = { "mi", "cc" };
  plan.methods = { "lf" };
  Record labels;
  labels.radiographs = "lfdrr";
  labels.pose = 4;
  std::size_t done = 0;
  const auto  records = Experiment::RegisterPlan(
    plan, {}, labels, { { 0, 2.5, PoseType{} } }, [&done](const Record &) { ++done; }, Experiment::Refusals::Record);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(done, 2u);
  EXPECT_EQ(records[1].radiographs, "lfdrr");
  EXPECT_EQ(records[1].views, "none");
  EXPECT_EQ(records[1].metric, "cc");
  EXPECT_EQ(records[1].method, "lf");
  EXPECT_EQ(records[1].pose, 4u);
  EXPECT_EQ(records[1].initialMTRE, 2.5);
  EXPECT_FALSE(records[1].error.empty());
}

TEST(RegistrationExperiment, AggregateGivesMediansAndCountsPerGroup)
{
  const auto records = MakeRecords();
  const auto groups = Experiment::Aggregate(records);
  ASSERT_EQ(groups.size(), 3u);
  // In the order the groups' first records came.
  EXPECT_EQ(groups[0].method, "rc");
  EXPECT_EQ(groups[1].metric, "mi+gc");
  EXPECT_EQ(groups[2].metric, "mi");
  EXPECT_EQ(groups[0].key, "||lfdrr|one|mi|rc");

  const auto & rc = groups[0];
  EXPECT_EQ(rc.records.size(), 4u);
  EXPECT_EQ(rc.cases, 4u);
  EXPECT_EQ(rc.failed, 1u);
  EXPECT_EQ(rc.accurate, 1u);  // xi 1
  EXPECT_EQ(rc.successes, 2u); // xi 1 and 5
  EXPECT_DOUBLE_EQ(rc.medianXi, 5.0);
  EXPECT_DOUBLE_EQ(rc.maximumXi, 12.0);
  EXPECT_DOUBLE_EQ(rc.medianMTRE, 2.0);
  EXPECT_DOUBLE_EQ(rc.maximumMTRE, 4.0);
  EXPECT_DOUBLE_EQ(rc.medianSeconds, 2.0);
  EXPECT_DOUBLE_EQ(rc.medianEvaluations, 20.0);
  // |found| summed over the three registered, divided by three: tx (1 + 2 + 0), ty (2 + 0 + 2), rx (0.5 + 0.5).
  EXPECT_DOUBLE_EQ(rc.meanAbsoluteError[0], 1.0);
  EXPECT_DOUBLE_EQ(rc.meanAbsoluteError[1], 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(rc.meanAbsoluteError[2], 0.0);
  EXPECT_DOUBLE_EQ(rc.meanAbsoluteError[3], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(rc.meanAbsoluteError[4], 1.0 / 3.0);

  // Two cases: the medians are the means of the two.
  const auto & gc = groups[1];
  EXPECT_EQ(gc.cases, 2u);
  EXPECT_EQ(gc.failed, 0u);
  EXPECT_EQ(gc.accurate, 1u);
  EXPECT_EQ(gc.successes, 2u);
  EXPECT_DOUBLE_EQ(gc.medianXi, 2.25);
  EXPECT_DOUBLE_EQ(gc.medianMTRE, 0.625);
  EXPECT_DOUBLE_EQ(gc.medianSeconds, 1.0);
  EXPECT_DOUBLE_EQ(gc.medianEvaluations, 20.0);
  EXPECT_DOUBLE_EQ(gc.meanAbsoluteError[2], 2.0);
  EXPECT_DOUBLE_EQ(gc.meanAbsoluteError[5], 2.0);

  // By key, as strings: "mi+gc|" before "mi|" ('+' < '|'), "lf" before "rc".
  const auto sorted = Experiment::Aggregate(records, Experiment::GroupOrder::ByKey);
  ASSERT_EQ(sorted.size(), 3u);
  EXPECT_EQ(sorted[0].metric, "mi+gc");
  EXPECT_EQ(sorted[1].metric, "mi");
  EXPECT_EQ(sorted[1].method, "lf");
  EXPECT_EQ(sorted[2].method, "rc");

  // A group whose every registration was refused has no statistics.
  std::vector<Record> refused{ records[3] };
  const auto          none = Experiment::Aggregate(refused);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].cases, 1u);
  EXPECT_TRUE(std::isnan(none[0].medianXi));
  EXPECT_TRUE(std::isnan(none[0].maximumMTRE));
  EXPECT_TRUE(std::isnan(none[0].meanAbsoluteError[0]));
  EXPECT_TRUE(Experiment::Aggregate({}).empty());
}

TEST(RegistrationExperiment, TrialsCountARefusalAsAFailure)
{
  const auto records = MakeRecords();
  const auto trials = Experiment::MakeTrials(records);
  ASSERT_EQ(trials.size(), records.size());
  EXPECT_EQ(trials[0].finalMTRE, 4.0);
  EXPECT_EQ(trials[0].seconds, 3.0);
  EXPECT_EQ(trials[0].drrs, 40u);
  EXPECT_TRUE(std::isinf(trials[3].finalMTRE));
}

TEST(RegistrationExperiment, MarkdownHasTheCallersColumns)
{
  using S = Experiment::Statistic;
  std::ostringstream out;
  Experiment::WriteMarkdown(out,
                            Experiment::Aggregate(MakeRecords()),
                            { { "radiograph", S::Radiographs },
                              { "metric", S::Metric },
                              { "DRRs", S::Method },
                              { "cases", S::Cases },
                              { "median xi (%)", S::MedianXi },
                              { "max mTRE (mm)", S::MaximumMTRE },
                              { "median DRRs", S::MedianEvaluations },
                              { "xi < 2 %", S::Accurate },
                              { "success", S::Successes },
                              { "tx, ty, tz (mm)", S::MeanAbsoluteTranslation } });
  std::istringstream lines(out.str());
  std::string        line;
  std::getline(lines, line);
  EXPECT_EQ(line,
            "| radiograph | metric | DRRs | cases | median xi (%) | max mTRE (mm) | median DRRs | xi < 2 % | "
            "success | tx, ty, tz (mm) |");
  std::getline(lines, line);
  EXPECT_EQ(line, "|---|---|---|---|---|---|---|---|---|---|");
  std::getline(lines, line);
  EXPECT_EQ(line, "| lfdrr | mi | rc | 4 (1 failed) | 5.00 | 4.000 | 20 | 1/4 | 2/4 | 1.000, 1.333, 0.000 |");
  std::getline(lines, line);
  EXPECT_EQ(line, "| lfdrr | mi+gc | lf | 2 | 2.25 | 1.000 | 20 | 1/2 | 2/2 | 0.000, 0.000, 2.000 |");
  EXPECT_EQ(Experiment::FormatFixed(std::numeric_limits<double>::quiet_NaN(), 2), "–");
  EXPECT_EQ(Experiment::FormatFixed(2.0 / 3.0, 3), "0.667");
}

TEST(RegistrationExperiment, CSVHasTheCallersColumns)
{
  using F = Experiment::Field;
  const std::vector<Experiment::CSVColumn> columns{ { "pose", F::Pose },
                                                    { "method", F::Method },
                                                    { "exact_", F::Exact },
                                                    { "xi_percent", F::Xi },
                                                    { "drrs", F::Evaluations },
                                                    { "error", F::Error },
                                                    { "initial_mtre_mm", F::InitialMTRE } };
  auto                                     records = MakeRecords();
  records[0].pose = 3;
  records[0].exact = { { 0.5, -1, 2, 0, 0, 1.0 / 3.0 } };
  records[3].error = "a \"quoted\" word, and a comma";
  std::ostringstream empty, printed;
  Experiment::WriteCSV(empty, { records[0], records[3] }, columns, Experiment::NotANumber::Empty);
  Experiment::WriteCSVHeader(printed, columns);
  Experiment::WriteCSVRow(printed, records[3], columns, Experiment::NotANumber::Printed);
  EXPECT_EQ(empty.str(),
            "pose,method,exact_tx,exact_ty,exact_tz,exact_rx,exact_ry,exact_rz,xi_percent,drrs,error,initial_mtre_mm\n"
            "3,rc,0.5,-1,2,0,0,0.333333333,12,40,\"\",\n"
            "0,rc,0,0,0,0,0,0,,0,\"a \"\"quoted\"\" word, and a comma\",\n");
  EXPECT_EQ(printed.str().substr(printed.str().find('\n') + 1),
            "0,rc,0,0,0,0,0,0,nan,0,\"a \"\"quoted\"\" word, and a comma\",nan\n");
}

TEST(RegistrationExperiment, RadiographsAndNoise)
{
  auto                              ct = Experiment::CTImageType::New();
  Experiment::CTImageType::SizeType size{ { 8, 8, 8 } };
  ct->SetRegions(size);
  Experiment::CTImageType::SpacingType spacing(10.0);
  ct->SetSpacing(spacing);
  Experiment::CTImageType::PointType origin;
  origin.Fill(-35.0);
  ct->SetOrigin(origin);
  ct->Allocate();
  ct->FillBuffer(0.0f); // water
  const std::vector<itk::ProjectionGeometry::Pointer> geometries{ MakeGeometry(0), MakeGeometry(90) };
  const auto images = Experiment::RenderRadiographs(ct, geometries, { { 1, 0, 0, 0, 0, 5 } }, 1);
  ASSERT_EQ(images.size(), 2u);
  const auto & region = images[1]->GetBufferedRegion();
  EXPECT_EQ(region.GetSize()[0], 16u);
  EXPECT_EQ(region.GetSize()[1], 12u);
  const float * p = images[0]->GetBufferPointer();
  EXPECT_GT(*std::max_element(p, p + region.GetNumberOfPixels()), 0.0f); // the water box attenuates

  // No noise draws nothing; noise is the generator's and the distribution's, image after image.
  std::mt19937                     a(5), b(5);
  std::normal_distribution<double> normalA(0.0, 1.0), normalB(0.0, 1.0);
  const std::vector<float>         before(p, p + region.GetNumberOfPixels());
  Experiment::AddNoise(images[0], 0.0, a, normalA);
  EXPECT_EQ(std::vector<float>(p, p + region.GetNumberOfPixels()), before);
  EXPECT_EQ(a(), b());
  const auto again = Experiment::RenderRadiographs(ct, geometries, { { 1, 0, 0, 0, 0, 5 } }, 1);
  Experiment::AddNoise(images[0], 0.01, a, normalA);
  Experiment::AddNoise(again[0], 0.01, b, normalB);
  const float * q = again[0]->GetBufferPointer();
  EXPECT_EQ(std::vector<float>(p, p + region.GetNumberOfPixels()),
            std::vector<float>(q, q + region.GetNumberOfPixels()));
  EXPECT_NE(std::vector<float>(p, p + region.GetNumberOfPixels()), before);
}

TEST(RegistrationExperiment, SummaryIsOneLine)
{
  Record r = MakeRecord("lf", "mi", 0.531, 0.4123, 1.234, 812);
  EXPECT_EQ(Experiment::Summary(r), "xi 0.53 %, mTRE 0.412 mm, 1.23 s, 812 DRRs");
  r.initialMTRE = 4.0;
  EXPECT_EQ(Experiment::Summary(r), "initial mTRE 4.00 mm, xi 0.53 %, mTRE 0.412 mm, 1.23 s, 812 DRRs");
  r.error = "the pose lies outside the slab";
  EXPECT_EQ(Experiment::Summary(r), "failed: the pose lies outside the slab");
}

// The light field's PSNR against the exact ray cast: high for a fine slab at poses inside its range, the lowest
// no more than the mean, and lower for a coarser slab of the same range.
TEST(RegistrationExperiment, LightFieldPSNRMeasuresTheSlabAgainstTheRayCast)
{
  auto phantom = itk::AnthropomorphicPhantomImageSource<Experiment::CTImageType>::New();
  phantom->SetSize(32);
  phantom->Update();
  const auto geometry = MakeGeometry(0);
  const auto poses = Experiment::SamplePoses(3, 4, { { 4, 4, 4, 2, 2, 2 } });
  auto       psnr = [&](unsigned int focal, unsigned int image) {
    auto slabGeometry = itk::LightSlabGeometry::New();
    slabGeometry->Fit(*geometry, phantom->GetOutput(), { { 5, 5, 5, 3, 3, 3 } }, focal, focal, image, image);
    auto filter = itk::LightSlabImageFilter<Experiment::CTImageType>::New();
    filter->SetInput(phantom->GetOutput());
    filter->SetSlabGeometry(slabGeometry);
    filter->Update();
    return Experiment::LightFieldPSNR(phantom->GetOutput(), geometry, filter->GetSlab(), poses, 1);
  };
  const auto fine = psnr(16, 64);
  const auto coarse = psnr(2, 16);
  EXPECT_LE(fine.first, fine.second);
  EXPECT_GT(fine.first, 25.0) << "dB";
  EXPECT_LT(coarse.second, fine.second) << "dB";
}

// The answer's status: a component within 1 % of its range's bound, or beyond it, is at the range limit.
TEST(RegistrationResult, AtTheRangeLimitIsSaidPerAxis)
{
  itk::RegistrationResult r;
  r.range = { { 5, 5, 5, 4, 4, 4 } };
  r.pose = { { 4.9, -3, 0, 0, 0, 3.9 } };
  r.AssessRange();
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::Ok);
  EXPECT_TRUE(r.statusReasons.empty());
  r.pose = { { 4.96, -3, 0, 0, 0, -4.2 } };
  r.AssessRange();
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::AtRangeLimit);
  ASSERT_EQ(r.statusReasons.size(), 2u);
  EXPECT_EQ(r.statusReasons[0].rfind("tx = 4.96 mm lies at the search range's bound +/-5", 0), 0u)
    << r.statusReasons[0];
  EXPECT_EQ(r.statusReasons[1].rfind("rz = -4.2 degrees", 0), 0u) << r.statusReasons[1];
  EXPECT_STREQ(itk::RegistrationResult::ToName(r.status), "at-range-limit");
}
