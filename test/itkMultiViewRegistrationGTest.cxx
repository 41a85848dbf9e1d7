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
// Several views at one pose: MultiViewDRRImageToImageMetric against its views' own metrics, the views rendered
// at once against one after the other, and RadiographRegistration's refusals of views that cannot share a pose.
#include "itkPoseErrorMeasures.h"
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkExactRayCastInterpolateImageFunction.h"
#include "itkLightFieldInterpolateImageFunction.h"
#include "itkLightSlabImageFilter.h"
#include "itkMultiViewDRRImageToImageMetric.h"
#include "itkRadiographPreparation.h"
#include "itkRadiographRegistration.h"
#include "itkRegistrationReview.h"
#include "lfdrrTestUtilities.h"
#include "itkRayCastDRRImageFilter.h"
#include "itkRegistrationResultJSON.h"

#include "gtest/gtest.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace
{
using CTType = itk::Image<float, 3>;
using RegistrationType = itk::RadiographRegistration;
using PoseType = RegistrationType::PoseType;

// The phantom, the AP and lateral geometries, their slabs and their radiographs at one pose (exact ray casts).
struct Case
{
  CTType::Pointer                                        ct;
  std::vector<itk::ProjectionGeometry::Pointer>          geometries;
  std::vector<itk::LightSlab::ConstPointer>              slabs;
  std::vector<RegistrationType::RadiographType::Pointer> radiographs;
  PoseType                                               pose{ { 2, -1.5, 1, 1, -2, 1.5 } };
};

// A light slab of `geometry` (every test's fit: +/-5, 8 x 8 focal, 64 x 48 image) from `ct` with `region`.
itk::LightSlab::ConstPointer
SlabOf(const CTType * ct, const itk::ProjectionGeometry & geometry, const itk::CTRegion & region = itk::CTRegion())
{
  std::array<itk::Point<double, 3>, 8> corners;
  for (int k = 0; k < 8; ++k)
  {
    itk::ContinuousIndex<double, 3> index;
    for (int d = 0; d < 3; ++d)
    {
      index[d] = (k >> d) & 1 ? 47.5 : -0.5;
    }
    ct->TransformContinuousIndexToPhysicalPoint(index, corners[k]);
  }
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(geometry, corners, { { 5, 5, 5, 5, 5, 5 } }, 8, 8, 64, 48);
  auto slab = itk::LightSlabImageFilter<CTType>::New();
  slab->SetInput(ct);
  slab->SetSlabGeometry(slabGeometry);
  slab->SetCTRegion(region);
  slab->Update();
  return slab->GetSlab();
}

const Case &
TheCase()
{
  static const Case c = [] {
    Case c;
    auto phantom = itk::AnthropomorphicPhantomImageSource<CTType>::New();
    phantom->SetSize(48);
    phantom->Update();
    c.ct = phantom->GetOutput();
    itk::ProjectionGeometry::PointType iso;
    iso.Fill(0.0);
    for (double gantry : { 0.0, 90.0 })
    {
      auto geometry = itk::ProjectionGeometry::FromConventional(
        1000, 1500, gantry, iso, { { 64, 48 } }, itk::ProjectionGeometry::SpacingType(6.0));
      auto drr = itk::RayCastDRRImageFilter<CTType>::New();
      drr->SetInput(c.ct);
      drr->SetGeometry(geometry);
      drr->SetTransform(geometry->MakePoseTransform(c.pose));
      drr->SetConvertHUToAttenuation(true);
      drr->Update();
      c.geometries.push_back(geometry);
      c.slabs.push_back(SlabOf(c.ct, *geometry));
      c.radiographs.push_back(drr->GetOutput());
    }
    return c;
  }();
  return c;
}

RegistrationType::View
MakeView(std::size_t k, bool withSlab = true)
{
  const Case &           c = TheCase();
  RegistrationType::View view;
  view.radiograph = c.radiographs[k];
  view.geometry = c.geometries[k];
  view.slab = withSlab ? c.slabs[k] : nullptr;
  view.name = k ? "lateral" : "AP";
  return view;
}

// Changes some of a registration's settings (the one route by which it is configured).
void
Adjust(RegistrationType * registration, const std::function<void(RegistrationType::Settings &)> & change)
{
  auto settings = registration->GetSettings();
  change(settings);
  registration->SetSettings(settings);
}

RegistrationType::Pointer
MakeRegistration(const std::vector<RegistrationType::View> & views, int threads = 2)
{
  auto registration = RegistrationType::New();
  for (const auto & view : views)
  {
    registration->AddView(view);
  }
  Adjust(registration, [threads](RegistrationType::Settings & s) { s.numberOfThreads = threads; });
  return registration;
}

std::string
RefusalOf(RegistrationType * registration)
{
  try
  {
    registration->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "accepted";
}
} // namespace

// The cost is the weighted mean of the views' own metrics at the same parameters, exactly.
TEST(MultiViewDRRImageToImageMetric, IsTheWeightedMeanOfItsViews)
{
  using MultiType = itk::MultiViewDRRImageToImageMetric<CTType, CTType>;
  using ViewMetricType = MultiType::ViewMetricType;
  const Case & c = TheCase();
  auto         transform = RegistrationType::TransformType::New();
  transform->SetComputeZYX(true);
  transform->SetCenter(c.geometries[0]->GetIsocenter());
  const auto parameters = c.geometries[0]->MakeRegistrationParameters({ { 1, -1, 0.5, 0.5, -1, 1 } });
  transform->SetParameters(c.geometries[0]->MakeRegistrationParameters(PoseType{}));

  std::vector<CTType::Pointer> fixed;
  for (std::size_t k = 0; k < 2; ++k)
  {
    fixed.push_back(itk::RadiographPreparation::MakeFixedImage(c.radiographs[k], *c.geometries[k]));
  }
  auto makeInterpolator = [&](std::size_t k) {
    auto lf = itk::LightFieldInterpolateImageFunction<CTType, double>::New();
    lf->SetSlab(c.slabs[k]);
    lf->SetFocalPoint(c.geometries[k]->GetSourcePoint());
    return lf;
  };
  auto makeMetric = [&](std::size_t k, ViewMetricType::SimilarityEnum similarity) {
    auto m = ViewMetricType::New();
    m->SetGeometry(c.geometries[k]);
    m->SetSimilarity(similarity);
    return m;
  };
  for (auto similarity : { ViewMetricType::SimilarityEnum::MutualInformation,
                           ViewMetricType::SimilarityEnum::CorrelationCoefficient,
                           ViewMetricType::SimilarityEnum::GradientCorrelation })
  {
    std::vector<double> alone;
    for (std::size_t k = 0; k < 2; ++k)
    {
      auto m = makeMetric(k, similarity);
      m->SetFixedImage(fixed[k]);
      m->SetFixedImageRegion(fixed[k]->GetBufferedRegion());
      m->SetMovingImage(c.ct);
      m->SetInterpolator(makeInterpolator(k));
      m->SetTransform(transform->Clone());
      m->Initialize();
      alone.push_back(m->GetValue(parameters));
    }
    for (bool parallel : { false, true })
    {
      auto multi = MultiType::New();
      auto interpolator0 = makeInterpolator(0);
      multi->AddView(makeMetric(0, similarity), fixed[0], interpolator0, 1.0);
      multi->AddView(makeMetric(1, similarity), fixed[1], makeInterpolator(1), 3.0);
      multi->SetParallelViews(parallel);
      multi->SetNumberOfThreads(2);
      multi->SetFixedImage(fixed[0]);
      multi->SetInterpolator(interpolator0);
      multi->SetMovingImage(c.ct);
      multi->SetTransform(transform);
      multi->Initialize();
      const double value = multi->GetValue(parameters);
      EXPECT_EQ(value, (1.0 * alone[0] + 3.0 * alone[1]) / 4.0) << similarity << (parallel ? " parallel" : "");
      EXPECT_EQ(multi->GetLastViewValue(0), alone[0]);
      EXPECT_EQ(multi->GetLastViewValue(1), alone[1]);
      EXPECT_EQ(multi->GetNumberOfEvaluations(), 2u) << "GetValue's render of each view (Initialize's is not counted)";
      EXPECT_EQ(multi->GetSupremum(),
                0.25 * makeMetric(0, similarity)->GetSupremum() + 0.75 * makeMetric(1, similarity)->GetSupremum());
    }
  }
  // ImageRegistrationMethod's fixed image must be view 0's.
  auto multi = MultiType::New();
  multi->AddView(makeMetric(0, ViewMetricType::SimilarityEnum::MutualInformation), fixed[0], makeInterpolator(0));
  multi->SetFixedImage(fixed[1]);
  multi->SetMovingImage(c.ct);
  multi->SetTransform(transform);
  EXPECT_THROW(multi->Initialize(), itk::ExceptionObject);
  EXPECT_THROW(multi->AddView(
                 makeMetric(1, ViewMetricType::SimilarityEnum::MutualInformation), fixed[1], makeInterpolator(1), 0.0),
               itk::ExceptionObject);
}

// Two views find the depth that one view misses; rendering the views at once or one after the other, and any
// thread count, give the same registration to the last bit.
TEST(RadiographRegistration, TwoViewsAtOnePose)
{
  const Case & c = TheCase();
  auto         one = MakeRegistration({ MakeView(0) });
  one->Update();
  const double xiOne = itk::PoseErrorMeasures::TotalError(c.pose, one->GetPose(), one->GetResult().range);

  auto two = MakeRegistration({ MakeView(0), MakeView(1) });
  two->Update();
  const double xiTwo = itk::PoseErrorMeasures::TotalError(c.pose, two->GetPose(), two->GetResult().range);
  // Measured on this coarse phantom and slab: 1.6 % with both views, 12 % with the AP view alone.
  EXPECT_LT(xiTwo, 2.5);
  EXPECT_LT(xiTwo, 0.5 * xiOne);
  EXPECT_LT(std::abs(two->GetPose()[1] - c.pose[1]), std::abs(one->GetPose()[1] - c.pose[1])) << "the AP depth, y";
  ASSERT_EQ(two->GetNumberOfViews(), 2u);
  for (unsigned int k = 0; k < 2; ++k)
  {
    EXPECT_GT(two->GetViewResult(k).similarity, 0.5) << "MI in nats at the pose";
    EXPECT_EQ(two->GetViewResult(k).usedPixels, 64u * 48u) << "no collimator in a DRR";
    ASSERT_TRUE(two->GetViewResult(k).finalDRR);
  }
  const auto json = nlohmann::json::parse(two->GetResultAsJSON(&c.pose));
  ASSERT_EQ(json["views"].size(), 2u);
  EXPECT_EQ(json["views"][1]["radiograph"], "lateral");
  EXPECT_EQ(json["views"][0]["similarity"].get<double>(), two->GetViewResult(0).similarity);

  for (auto [threads, parallel] : std::vector<std::pair<int, bool>>{ { 1, true }, { 2, false }, { 1, false } })
  {
    auto again = MakeRegistration({ MakeView(0), MakeView(1) }, threads);
    again->SetParallelViews(parallel);
    again->Update();
    EXPECT_EQ(again->GetPose(), two->GetPose()) << threads << " threads, parallel views " << parallel;
    EXPECT_EQ(again->GetCost(), two->GetCost());
    EXPECT_EQ(again->GetNumberOfEvaluations(), two->GetNumberOfEvaluations());
  }
}

// Ray casts through the CT for both views, and the light field corrected by them, find the pose too.
TEST(RadiographRegistration, TwoViewsByRayCasts)
{
  const Case & c = TheCase();
  auto         rayCast = MakeRegistration({ MakeView(0, false), MakeView(1, false) });
  rayCast->SetCT(c.ct);
  rayCast->Update();
  EXPECT_EQ(rayCast->GetMethod(), RegistrationType::MethodEnum::RayCast);
  EXPECT_LT(itk::PoseErrorMeasures::TotalError(c.pose, rayCast->GetPose(), rayCast->GetResult().range), 1.0);
  auto corrected = MakeRegistration({ MakeView(0), MakeView(1) });
  corrected->SetCT(c.ct);
  corrected->Update();
  EXPECT_EQ(corrected->GetMethod(), RegistrationType::MethodEnum::CorrectedLightField);
  EXPECT_GE(corrected->GetNumberOfCorrectionRounds(), 1u);
  EXPECT_LT(itk::PoseErrorMeasures::TotalError(c.pose, corrected->GetPose(), corrected->GetResult().range), 1.0);
}

// A mask that leaves out half of each radiograph: fewer pixels compared, and still the pose.
TEST(RadiographRegistration, MasksLeavePixelsOut)
{
  const Case &                        c = TheCase();
  std::vector<RegistrationType::View> views = { MakeView(0), MakeView(1) };
  for (auto & view : views)
  {
    auto mask = RegistrationType::MaskImageType::New();
    mask->CopyInformation(view.radiograph);
    mask->SetRegions(view.radiograph->GetLargestPossibleRegion());
    mask->Allocate();
    for (unsigned int j = 0; j < 48; ++j)
    {
      for (unsigned int i = 0; i < 64; ++i)
      {
        mask->GetBufferPointer()[j * 64 + i] = i >= 16 && i < 48 ? 7 : 0; // any non-zero value is "use"
      }
    }
    view.mask = mask;
  }
  auto masked = MakeRegistration(views);
  masked->Update();
  for (unsigned int k = 0; k < 2; ++k)
  {
    EXPECT_EQ(masked->GetViewResult(k).usedPixels, 32u * 48u);
  }
  EXPECT_LT(itk::PoseErrorMeasures::TotalError(c.pose, masked->GetPose(), masked->GetResult().range), 5.0);
}

TEST(RadiographRegistration, RefusesViewsThatCannotShareAPose)
{
  const Case & c = TheCase();
  auto         sameGeometry = MakeRegistration({ MakeView(0), MakeView(0) });
  EXPECT_NE(RefusalOf(sameGeometry).find("views 1 and 2 have the same geometry"), std::string::npos)
    << RefusalOf(sameGeometry);

  auto mixed = MakeRegistration({ MakeView(0), MakeView(1, false) });
  mixed->SetCT(c.ct);
  EXPECT_NE(RefusalOf(mixed).find("either every view has a light slab or none"), std::string::npos);

  auto                               otherCentre = MakeRegistration({ MakeView(0) });
  itk::ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  iso[0] = 0.01;
  auto shifted = MakeView(1, false);
  shifted.geometry = itk::ProjectionGeometry::FromConventional(
    1000, 1500, 90, iso, { { 64, 48 } }, itk::ProjectionGeometry::SpacingType(6.0));
  auto rayCasts = MakeRegistration({ MakeView(0, false), shifted });
  rayCasts->SetCT(c.ct);
  EXPECT_NE(RefusalOf(rayCasts).find("the isocenters of views 1 and 2 differ by 0.01 mm"), std::string::npos)
    << RefusalOf(rayCasts);

  auto wrongMask = MakeView(1);
  auto mask = RegistrationType::MaskImageType::New();
  mask->SetRegions(RegistrationType::MaskImageType::SizeType{ { 32, 48 } });
  mask->Allocate();
  mask->FillBuffer(1);
  wrongMask.mask = mask;
  wrongMask.maskName = "m.png";
  auto badMask = MakeRegistration({ MakeView(0), wrongMask });
  EXPECT_NE(RefusalOf(badMask).find("view 2: m.png: the mask is 32x48 pixels but the radiograph is 64x48"),
            std::string::npos)
    << RefusalOf(badMask);

  auto emptyMask = MakeView(0);
  auto empty = RegistrationType::MaskImageType::New();
  empty->CopyInformation(c.radiographs[0]);
  empty->SetRegions(c.radiographs[0]->GetLargestPossibleRegion());
  empty->Allocate();
  empty->FillBuffer(0);
  emptyMask.mask = empty;
  auto noPixel = MakeRegistration({ emptyMask });
  EXPECT_NE(RefusalOf(noPixel).find("the mask is empty"), std::string::npos) << RefusalOf(noPixel);

  auto zeroWeight = MakeView(1);
  zeroWeight.weight = 0.0;
  auto weightless = MakeRegistration({ MakeView(0), zeroWeight });
  EXPECT_NE(RefusalOf(weightless).find("view 2: the weight must be a positive number"), std::string::npos);

  auto many = RegistrationType::New();
  for (int k = 0; k < 8; ++k)
  {
    many->AddView(MakeView(k % 2));
  }
  EXPECT_THROW(many->AddView(MakeView(0)), itk::ExceptionObject);
  EXPECT_NE(RefusalOf(RegistrationType::New()).find("registration needs a radiograph"), std::string::npos);
}

// Intensities I0 exp(-p) with a given I0 register as the line integrals p do.
TEST(RadiographRegistration, IntensitiesAreConvertedToLineIntegrals)
{
  const Case & c = TheCase();
  auto         lineIntegrals = MakeRegistration({ MakeView(0), MakeView(1) });
  Adjust(lineIntegrals, [](RegistrationType::Settings & s) { s.collimator = false; });
  lineIntegrals->Update();
  std::vector<RegistrationType::View> views = { MakeView(0), MakeView(1) };
  for (auto & view : views)
  {
    auto intensity = RegistrationType::RadiographType::New();
    intensity->CopyInformation(view.radiograph);
    intensity->SetRegions(view.radiograph->GetLargestPossibleRegion());
    intensity->Allocate();
    const float * p = view.radiograph->GetBufferPointer();
    for (std::size_t i = 0; i < 64 * 48; ++i)
    {
      intensity->GetBufferPointer()[i] = static_cast<float>(4000.0 * std::exp(-static_cast<double>(p[i])));
    }
    view.radiograph = intensity;
  }
  auto intensities = MakeRegistration(views);
  Adjust(intensities, [](RegistrationType::Settings & s) {
    s.radiograph = RegistrationType::RadiographEnum::Intensity;
    s.i0 = 4000.0;
    s.collimator = false;
  });
  intensities->Update();
  EXPECT_EQ(intensities->GetViewResult(0).i0, 4000.0);
  // -ln(I / I0) gives p back to float rounding: the same pose to 0.05 mm or degree.
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_NEAR(intensities->GetPose()[a], lineIntegrals->GetPose()[a], 0.05) << "axis " << a;
  }
  // Taken for line integrals, the intensities' DRR comparison is another one (CC is not invariant to exp).
  auto asIs = MakeRegistration(views);
  Adjust(asIs, [](RegistrationType::Settings & s) {
    s.similarity = "cc";
    s.collimator = false;
  });
  asIs->Update();
  EXPECT_GT(itk::PoseErrorMeasures::TotalError(c.pose, asIs->GetPose(), asIs->GetResult().range),
            itk::PoseErrorMeasures::TotalError(c.pose, intensities->GetPose(), intensities->GetResult().range));
}

// "mi+gc": MI's run finds the pose, GC's refinement ends it; the names go both ways.
TEST(RadiographRegistration, RefinementWithAnotherSimilarity)
{
  const Case &               c = TheCase();
  std::string                similarity;
  std::optional<std::string> refinement;
  RegistrationType::ParseMetricName("mi+gc", similarity, refinement);
  EXPECT_EQ(similarity, "mi");
  ASSERT_TRUE(refinement);
  EXPECT_EQ(*refinement, "gc");
  RegistrationType::ParseMetricName("cc", similarity, refinement);
  EXPECT_FALSE(refinement);
  EXPECT_THROW(RegistrationType::ParseMetricName("mi+xx", similarity, refinement), itk::ExceptionObject);
  EXPECT_THROW(RegistrationType::ParseMetricName("+gc", similarity, refinement), itk::ExceptionObject);

  auto registration = MakeRegistration({ MakeView(0), MakeView(1) });
  Adjust(registration, [](RegistrationType::Settings & s) { s.refinementSimilarity = "gc"; });
  registration->Update();
  EXPECT_EQ(registration->GetMetricName(), "mi+gc");
  EXPECT_LT(itk::PoseErrorMeasures::TotalError(c.pose, registration->GetPose(), registration->GetResult().range), 2.5);
  for (unsigned int k = 0; k < 2; ++k)
  {
    // The final similarity is the refinement's: a gradient correlation, at most 1 (MI here is above 1 nat).
    EXPECT_GT(registration->GetViewResult(k).similarity, 0.5);
    EXPECT_LE(registration->GetViewResult(k).similarity, 1.0);
  }
  const auto json = nlohmann::json::parse(registration->GetResultAsJSON());
  EXPECT_EQ(json["metric"], "mi+gc");
}

// MaximumPasses: 0 (the default) and more passes than the settings' iterations leave the registration as it was, to
// the bit; one pass per run renders fewer DRRs than two, which render fewer than the settings' iterations.
TEST(RadiographRegistration, MaximumPassesLimitsEachRun)
{
  auto reference = MakeRegistration({ MakeView(0), MakeView(1) });
  EXPECT_EQ(reference->GetMaximumPasses(), 0u);
  reference->Update();
  std::vector<itk::SizeValueType> evaluations;
  for (const unsigned int passes : { 0u, 1000u, 1u, 2u })
  {
    auto registration = MakeRegistration({ MakeView(0), MakeView(1) });
    registration->SetMaximumPasses(passes);
    registration->Update();
    evaluations.push_back(registration->GetNumberOfEvaluations());
    if (passes == 0 || passes == 1000)
    {
      EXPECT_EQ(registration->GetPose(), reference->GetPose()) << passes << " passes";
      EXPECT_EQ(registration->GetNumberOfEvaluations(), reference->GetNumberOfEvaluations()) << passes << " passes";
    }
  }
  // Measured: 1 pass about a third of the reference's DRRs (the search and the refinement one pass each).
  EXPECT_LT(evaluations[2], evaluations[3]);
  EXPECT_LT(evaluations[3], evaluations[0]);
  EXPECT_LT(evaluations[2], evaluations[0] / 2);
}

// A restart's start against the poses' motions (Euler3DTransform, ZYX, about the isocenter): turned by 1.5 degrees
// about each axis through a point 68 mm from the isocenter, the point stays where the pose put it, within the first
// order's bound |w| |d| (theta + |w|) (theta the pose's rotation angle; the turn the other way round would leave it
// 2 |w x d|, about 3 mm, off), while a point 50 mm from it across the axis moves by |w| 50 mm.
TEST(RadiographRegistration, TurnedPoseKeepsThePointInPlace)
{
  const auto &                geometry = TheCase().geometries[0];
  const auto                  isocenter = geometry->GetIsocenter();
  const std::array<double, 3> d{ { -3.0, -62.0, 27.0 } };
  const double                length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (const PoseType & pose :
       { PoseType{ { 0, 0, 0, 0, 0, 0 } }, PoseType{ { 2, -1.5, 1, 1, -2, 1.5 } }, PoseType{ { 5, -5, 5, 5, -5, 5 } } })
  {
    const auto   motion = geometry->MakePoseTransform(pose);
    const auto & m = motion->GetMatrix();
    const double theta = std::acos(std::min(1.0, 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0)));
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      for (const double degrees : { 1.5, -1.5 })
      {
        const PoseType        turned = RegistrationType::TurnedPose(pose, axis, degrees, d);
        const auto            moved = geometry->MakePoseTransform(turned);
        itk::Point<double, 3> c, q;
        for (int i = 0; i < 3; ++i)
        {
          c[i] = isocenter[i] + d[i];
          q[i] = c[i] + (i == int((axis + 1) % 3) ? 50.0 : 0.0);
        }
        const double w = std::abs(degrees) * itk::Math::pi / 180.0;
        EXPECT_LT(moved->TransformPoint(c).EuclideanDistanceTo(motion->TransformPoint(c)),
                  w * length * (theta + w) + 1e-9)
          << "axis " << axis << ", " << degrees << " degrees";
        EXPECT_NEAR(moved->TransformPoint(q).EuclideanDistanceTo(motion->TransformPoint(q)), w * 50.0, 0.3)
          << "axis " << axis << ", " << degrees << " degrees";
        EXPECT_DOUBLE_EQ(turned[3 + axis], pose[3 + axis] + degrees);
      }
    }
  }
  EXPECT_THROW(RegistrationType::TurnedPose(PoseType{}, 3, 1.0, d), itk::ExceptionObject);
}

// Local restarts (Settings::restartDegrees), GC: 0 (the default) leaves the registration as it was, to the bit; with
// restarts the kept answer's cost is never above the answer without them (the restarts are started from it and
// kept only where better), it is the registration's metric at the kept pose (the weighted mean of the views'
// similarities there, negated), and the restarts' DRRs are counted; more rounds (Settings::restartRounds) end no worse.
TEST(RadiographRegistration, LocalRestartsKeepTheBestAnswer)
{
  const Case & c = TheCase();
  EXPECT_EQ(RegistrationType::Settings{}.restartDegrees, 0.0);
  for (const unsigned int passes : { 0u, 1u })
  {
    // GC, whose values compare across runs (MI's bins are set where each run starts).
    auto plain = MakeRegistration({ MakeView(0), MakeView(1) });
    plain->SetMaximumPasses(passes);
    Adjust(plain, [](RegistrationType::Settings & s) { s.similarity = "gc"; });
    plain->Update();
    auto zero = MakeRegistration({ MakeView(0), MakeView(1) });
    zero->SetMaximumPasses(passes);
    Adjust(zero, [](RegistrationType::Settings & s) {
      s.similarity = "gc";
      s.restartDegrees = 0.0;
    });
    zero->Update();
    EXPECT_EQ(zero->GetPose(), plain->GetPose()) << passes << " passes";
    EXPECT_EQ(zero->GetCost(), plain->GetCost()) << passes << " passes";
    EXPECT_EQ(zero->GetNumberOfEvaluations(), plain->GetNumberOfEvaluations()) << passes << " passes";
    EXPECT_EQ(zero->GetNumberOfIterations(), plain->GetNumberOfIterations()) << passes << " passes";

    auto restarted = MakeRegistration({ MakeView(0), MakeView(1) });
    restarted->SetMaximumPasses(passes);
    Adjust(restarted, [](RegistrationType::Settings & s) {
      s.similarity = "gc";
      s.restartDegrees = 1.5;
    });
    restarted->Update();
    // The metric at an answer, inside the box (no penalty): minus the views' mean similarity there (weights 1),
    // rendered whole. With restarts it is the result's cost; without, Powell's last (another point's where a pass
    // limit stopped it, so compared only without one).
    auto costAt = [](const RegistrationType * r) {
      return -0.5 * (r->GetViewResult(0).similarity + r->GetViewResult(1).similarity);
    };
    EXPECT_NEAR(restarted->GetCost(), costAt(restarted), 1e-9) << passes << " passes";
    if (passes == 0)
    {
      EXPECT_NEAR(plain->GetCost(), costAt(plain), 1e-9);
    }
    EXPECT_LE(costAt(restarted), costAt(plain)) << passes << " passes";
    EXPECT_GT(restarted->GetNumberOfEvaluations(), plain->GetNumberOfEvaluations()) << passes << " passes";
    // Rounds of restarts: a second round runs only from a kept restart's answer, and ends no worse.
    EXPECT_EQ(restarted->GetSettings().restartRounds, 1u);
    auto rounds = MakeRegistration({ MakeView(0), MakeView(1) });
    rounds->SetMaximumPasses(passes);
    Adjust(rounds, [](RegistrationType::Settings & s) {
      s.similarity = "gc";
      s.restartDegrees = 1.5;
      s.restartRounds = 3;
    });
    rounds->Update();
    EXPECT_NEAR(rounds->GetCost(), costAt(rounds), 1e-9) << passes << " passes";
    EXPECT_LE(costAt(rounds), costAt(restarted)) << passes << " passes";
    if (costAt(restarted) < costAt(plain))
    {
      EXPECT_GT(rounds->GetNumberOfEvaluations(), restarted->GetNumberOfEvaluations()) << passes << " passes";
    }
    else
    {
      EXPECT_EQ(rounds->GetPose(), restarted->GetPose()) << passes << " passes";
      EXPECT_EQ(rounds->GetNumberOfEvaluations(), restarted->GetNumberOfEvaluations()) << passes << " passes";
    }
    // Steps of restarts: each round also turns by twice the angle (12 starts); kept only where better, and counted.
    EXPECT_EQ(restarted->GetSettings().restartSteps, 1u);
    auto steps = MakeRegistration({ MakeView(0), MakeView(1) });
    steps->SetMaximumPasses(passes);
    Adjust(steps, [](RegistrationType::Settings & s) {
      s.similarity = "gc";
      s.restartDegrees = 1.5;
      s.restartSteps = 2;
    });
    steps->Update();
    EXPECT_EQ(steps->GetSettings().restartSteps, 2u);
    EXPECT_NEAR(steps->GetCost(), costAt(steps), 1e-9) << passes << " passes";
    EXPECT_LE(costAt(steps), costAt(plain)) << passes << " passes";
    EXPECT_GT(steps->GetNumberOfEvaluations(), plain->GetNumberOfEvaluations()) << passes << " passes";
    // This case's one round: the six turns by 1.5 degrees, as restarted's, and six more by 3.
    EXPECT_GT(steps->GetNumberOfEvaluations(), restarted->GetNumberOfEvaluations()) << passes << " passes";
    std::cout << passes << " passes: restart steps 1, 2: cost " << costAt(restarted) << ", " << costAt(steps) << "; "
              << restarted->GetNumberOfEvaluations() << ", " << steps->GetNumberOfEvaluations() << " DRRs" << std::endl;
    for (auto * r : { plain.GetPointer(), restarted.GetPointer(), rounds.GetPointer(), steps.GetPointer() })
    {
      EXPECT_LT(itk::PoseErrorMeasures::TotalError(c.pose, r->GetPose(), r->GetResult().range), 5.0);
    }
    std::cout << passes << " passes: cost " << costAt(plain) << " -> " << costAt(restarted) << " with restarts, "
              << plain->GetNumberOfEvaluations() << " -> " << restarted->GetNumberOfEvaluations() << " DRRs"
              << std::endl;
  }
}

// A trust region about the start: the truth (2, -1.5, 1 mm, 1, -2, 1.5 degrees) beyond +/-1 about a start at 0 is
// not reached, the answer stays within the region (widened by the box margin) and is at-range-limit, naming the
// trust region; a region wider than the truth's offsets from the start does not stop the search.
TEST(RadiographRegistration, TrustRegionAboutTheStart)
{
  const Case & c = TheCase();
  auto         free = MakeRegistration({ MakeView(0), MakeView(1) });
  free->Update();
  ASSERT_EQ(free->GetResult().status, itk::RegistrationResult::Status::Ok);

  auto narrow = MakeRegistration({ MakeView(0), MakeView(1) });
  EXPECT_FALSE(narrow->GetTrustRegion());
  narrow->SetTrustRegion({ { 1, 1, 1, 1, 1, 1 } });
  ASSERT_TRUE(narrow->GetTrustRegion());
  narrow->Update();
  const auto & r = narrow->GetResult();
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_LE(std::abs(r.pose[a]), 1.0 * (1.0 + narrow->GetBoxMargin()) + 1e-9) << "axis " << a;
  }
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::AtRangeLimit);
  ASSERT_FALSE(r.statusReasons.empty());
  EXPECT_NE(r.statusReasons[0].find("lies at the trust region's bound, +/-1 about the start 0"), std::string::npos)
    << r.statusReasons[0];

  // About a start of (1, -1, 1, 1, -1, 1), +/-3 holds the truth: the answer is the free search's, within 0.1.
  auto wide = MakeRegistration({ MakeView(0), MakeView(1) });
  Adjust(wide, [](RegistrationType::Settings & s) { s.initialPose = { { 1, -1, 1, 1, -1, 1 } }; });
  wide->SetTrustRegion({ { 3, 3, 3, 3, 3, 3 } });
  wide->Update();
  EXPECT_EQ(wide->GetResult().status, itk::RegistrationResult::Status::Ok);
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_NEAR(wide->GetPose()[a], c.pose[a], 0.5) << "axis " << a;
    EXPECT_NEAR(wide->GetPose()[a], free->GetPose()[a], 0.1) << "axis " << a;
  }
  wide->ClearTrustRegion();
  EXPECT_FALSE(wide->GetTrustRegion());
  for (const double bad : { 0.0, -1.0, std::numeric_limits<double>::infinity() })
  {
    EXPECT_NE(lfdrr_test::Refusal([&] {
                wide->SetTrustRegion({ { 1, 1, bad, 1, 1, 1 } });
              }).find("the trust region's half-widths must be positive and finite"),
              std::string::npos);
  }
}

// ReuseAcrossUpdates: the polarity decided once, kept while only the radiographs (and the start) change: no DRR for
// it (the interpolator factory asked once per view and Update(), not twice), the decision's correlation and
// inversion reported, the answer that of a fresh registration; a bone-dark cine stays inverted; another geometry
// object decides afresh.
TEST(RadiographRegistration, ReuseAcrossUpdatesKeepsThePolarity)
{
  const Case & c = TheCase();
  const auto   defaults = RegistrationType::MakeDefaultInterpolatorFactory(true, 0.02);
  unsigned int calls = 0;
  const auto   counted = [&calls, defaults](const RegistrationType::View & view) {
    ++calls;
    return defaults(view);
  };
  // Bone-dark radiographs: 10 - the line integrals.
  std::vector<RegistrationType::RadiographType::Pointer> dark;
  for (const auto & radiograph : c.radiographs)
  {
    auto image = RegistrationType::RadiographType::New();
    image->CopyInformation(radiograph);
    image->SetRegions(radiograph->GetLargestPossibleRegion());
    image->Allocate();
    const std::size_t n = radiograph->GetBufferedRegion().GetNumberOfPixels();
    std::transform(radiograph->GetBufferPointer(),
                   radiograph->GetBufferPointer() + n,
                   image->GetBufferPointer(),
                   [](float v) { return 10.0f - v; });
    dark.push_back(image);
  }
  for (const bool inverted : { false, true })
  {
    auto views = [&](std::size_t k) {
      auto view = MakeView(k);
      if (inverted)
      {
        view.radiograph = dark[k];
      }
      return view;
    };
    auto tracked = MakeRegistration({ views(0), views(1) });
    tracked->SetInterpolatorFactory(counted);
    tracked->ReuseAcrossUpdatesOn();
    calls = 0;
    tracked->Update();
    EXPECT_EQ(calls, 4u) << "the first Update(): each view's DRR at the start and its metric's";
    const double decided = tracked->GetViewResult(1).startCorrelation;
    EXPECT_EQ(tracked->GetViewResult(1).inverted, inverted);
    // The next frame: other radiograph objects (copies), another start.
    tracked->RemoveAllViews();
    for (std::size_t k = 0; k < 2; ++k)
    {
      auto view = views(k);
      auto copy = RegistrationType::RadiographType::New();
      copy->Graft(view.radiograph);
      view.radiograph = copy;
      tracked->AddView(view);
    }
    Adjust(tracked, [](RegistrationType::Settings & s) { s.initialPose = { { 1, -1, 1, 1, -1, 1 } }; });
    calls = 0;
    tracked->Update();
    EXPECT_EQ(calls, 2u) << "the polarity kept: the metrics' interpolators alone";
    EXPECT_EQ(tracked->GetViewResult(1).startCorrelation, decided);
    EXPECT_EQ(tracked->GetViewResult(0).inverted, inverted);
    EXPECT_EQ(tracked->GetViewResult(1).inverted, inverted);

    auto fresh = MakeRegistration({ views(0), views(1) });
    fresh->SetInterpolatorFactory(counted);
    Adjust(fresh, [](RegistrationType::Settings & s) { s.initialPose = { { 1, -1, 1, 1, -1, 1 } }; });
    fresh->Update();
    EXPECT_EQ(tracked->GetPose(), fresh->GetPose()) << "inverted " << inverted;
    EXPECT_EQ(tracked->GetNumberOfEvaluations(), fresh->GetNumberOfEvaluations());
    EXPECT_NE(fresh->GetViewResult(1).startCorrelation, decided) << "another start, another correlation";
    EXPECT_EQ(fresh->GetViewResult(1).inverted, inverted);

    // Another geometry object (the same values): decided afresh.
    tracked->RemoveAllViews();
    auto other = views(0);
    other.geometry = itk::ProjectionGeometry::FromConventional(
      1000, 1500, 0.0, c.geometries[0]->GetIsocenter(), { { 64, 48 } }, itk::ProjectionGeometry::SpacingType(6.0));
    tracked->AddView(other);
    tracked->AddView(views(1));
    calls = 0;
    tracked->Update();
    EXPECT_EQ(calls, 4u) << "a new geometry: the polarity decided again";
    EXPECT_EQ(tracked->GetViewResult(1).startCorrelation, fresh->GetViewResult(1).startCorrelation);
  }
}

// The whole CT first (Settings::wholeCTFirst): the result is, to the bit, a registration of the whole CT with that
// measure (its own slabs, the pyramid from the range, no restarts) followed by the region's registration from its
// answer kept within 0.99 of the range (here tx: the truth, 2 mm, lies beyond the 1.8 mm range), with the given
// settings and a trust region of the range about that start; the first one's pose, status and counts are in the result
// and RESULT.json, both runs' DRRs, iterations and time in the totals; the settings are as given afterwards. The
// refusals: no region, an unknown measure, slabs without the whole CT's, a whole CT's slab without wholeCTFirst or
// computed with a region.
TEST(RadiographRegistration, TheWholeCTFirstStartsTheRegionFromItsAnswer)
{
  itk::CTRegion region;
  region.HUMin = 100.0;
  const itk::LightSlab::ConstPointer bone[2] = { SlabOf(TheCase().ct, *TheCase().geometries[0], region),
                                                 SlabOf(TheCase().ct, *TheCase().geometries[1], region) };
  const auto                         views = [&](bool whole) {
    std::vector<RegistrationType::View> list;
    for (std::size_t k = 0; k < 2; ++k)
    {
      auto v = MakeView(k);
      v.slab = bone[k];
      v.slabName = k ? "lateral bone slab" : "AP bone slab";
      if (whole)
      {
        v.wholeSlab = TheCase().slabs[k];
        v.wholeSlabName = k ? "lateral whole slab" : "AP whole slab";
      }
      list.push_back(v);
    }
    return list;
  };
  const auto given = [&](RegistrationType::Settings & s) {
    s.similarity = "gc";
    s.ctRegion = region;
    s.shrinkFactors = { 2, 1 };
    s.restartDegrees = 1.0;
    s.range[0] = 1.8;
    s.initialPose = { { 0.5, 0, 0, 0, 0.5, 0 } };
  };
  auto two = MakeRegistration(views(true));
  Adjust(two, [&](RegistrationType::Settings & s) {
    given(s);
    s.wholeCTFirst = "mi+gc";
  });
  two->Update();
  ASSERT_TRUE(two->GetResult().wholeCTFirst);
  const auto & first = *two->GetResult().wholeCTFirst;

  auto whole = MakeRegistration({ MakeView(0), MakeView(1) });
  Adjust(whole, [&](RegistrationType::Settings & s) {
    given(s);
    s.similarity = "mi";
    s.refinementSimilarity = "gc";
    s.ctRegion = itk::CTRegion();
    s.shrinkFactors.clear();
    s.restartDegrees = 0.0;
  });
  whole->Update();
  EXPECT_EQ(first.pose, whole->GetPose());
  EXPECT_EQ(first.metric, "mi+gc");
  EXPECT_EQ(first.status, whole->GetResult().status);
  EXPECT_EQ(first.levels, whole->GetResult().levels);
  EXPECT_EQ(first.evaluations, whole->GetNumberOfEvaluations());
  EXPECT_EQ(first.iterations, whole->GetNumberOfIterations());
  EXPECT_GT(whole->GetPose()[0], 0.99 * 1.8) << "the whole CT's answer lies beyond 0.99 of the range";
  PoseType start = whole->GetPose();
  for (int a = 0; a < 6; ++a)
  {
    start[a] =
      std::max(-0.99 * whole->GetSettings().range[a], std::min(0.99 * whole->GetSettings().range[a], start[a]));
  }
  EXPECT_EQ(first.regionStart, start);
  EXPECT_EQ(first.regionStart[0], 0.99 * 1.8);

  auto alone = MakeRegistration(views(false));
  Adjust(alone, [&](RegistrationType::Settings & s) {
    given(s);
    s.initialPose = start;
  });
  alone->SetTrustRegion(alone->GetSettings().range); // the region's search: within the range of the first answer
  alone->Update();
  EXPECT_EQ(two->GetPose(), alone->GetPose());
  EXPECT_EQ(two->GetCost(), alone->GetCost());
  EXPECT_EQ(two->GetResult().status, alone->GetResult().status);
  EXPECT_EQ(two->GetResult().levels, alone->GetResult().levels);
  EXPECT_EQ(two->GetNumberOfEvaluations(), alone->GetNumberOfEvaluations() + whole->GetNumberOfEvaluations());
  EXPECT_EQ(two->GetNumberOfIterations(), alone->GetNumberOfIterations() + whole->GetNumberOfIterations());
  EXPECT_EQ(two->GetResult().initialPose, (PoseType{ { 0.5, 0, 0, 0, 0.5, 0 } })) << "the start given";
  EXPECT_EQ(two->GetSettings().wholeCTFirst, "mi+gc");
  EXPECT_EQ(two->GetSettings().ctRegion, region);
  EXPECT_EQ(two->GetView(0).slab, bone[0]) << "the views as given";
  EXPECT_EQ(two->GetView(1).wholeSlab, TheCase().slabs[1]);
  EXPECT_FALSE(two->GetTrustRegion()) << "none set, none after";
  EXPECT_LT(itk::PoseErrorMeasures::TotalError(TheCase().pose, two->GetPose(), two->GetSettings().range), 100.0);
  const auto json = nlohmann::json::parse(two->GetResultAsJSON());
  ASSERT_TRUE(json.contains("whole_ct_first")) << json.dump();
  EXPECT_EQ(json["whole_ct_first"]["metric"], "mi+gc");
  EXPECT_EQ(json["whole_ct_first"]["pose"].get<std::vector<double>>()[0], whole->GetPose()[0]);
  EXPECT_EQ(json["whole_ct_first"]["region_start"].get<std::vector<double>>()[0], 0.99 * 1.8);
  EXPECT_EQ(json["whole_ct_first"]["evaluations"], whole->GetNumberOfEvaluations());
  EXPECT_FALSE(nlohmann::json::parse(alone->GetResultAsJSON()).contains("whole_ct_first"));

  // The refusals, each one line.
  const auto refused = [](RegistrationType * registration, const std::string & part) {
    const std::string refusal = RefusalOf(registration);
    EXPECT_NE(refusal.find(part), std::string::npos) << refusal;
    EXPECT_EQ(refusal.find('\n'), std::string::npos) << refusal;
  };
  RegistrationType::Settings noRegion;
  noRegion.wholeCTFirst = "mi+gc";
  EXPECT_THROW(noRegion.Verify(), itk::ExceptionObject);
  for (const std::string bad : { "xx", "mi+", "+gc", "mi+xx" })
  {
    RegistrationType::Settings s;
    s.ctRegion = region;
    s.wholeCTFirst = bad;
    EXPECT_THROW(s.Verify(), itk::ExceptionObject) << bad;
  }
  auto noWhole = MakeRegistration(views(false));
  Adjust(noWhole, [&](RegistrationType::Settings & s) {
    given(s);
    s.wholeCTFirst = "mi+gc";
  });
  refused(noWhole, "needs each view's slab of the whole CT (--whole-slab)");
  auto noFirst = MakeRegistration(views(true));
  Adjust(noFirst, given);
  refused(noFirst, "serves only a first registration of the whole CT: give its measure (--whole-ct-first)");
  auto boneAsWhole = views(true);
  boneAsWhole[1].wholeSlab = bone[1];
  auto wrong = MakeRegistration(boneAsWhole);
  Adjust(wrong, [&](RegistrationType::Settings & s) {
    given(s);
    s.wholeCTFirst = "mi+gc";
  });
  refused(wrong, "lateral whole slab");
}

// Settings are the one route of configuration: SetSettings verifies them, names the field of a bad value and
// keeps the settings it had.
TEST(RadiographRegistration, SettingsVerifyNamesTheField)
{
  using Settings = RegistrationType::Settings;
  EXPECT_NO_THROW(Settings{}.Verify());
  // The front ends' measure when none is named: mi+gc for the whole CT, gc with a window or a box.
  itk::CTRegion region;
  EXPECT_STREQ(Settings::DefaultMetricNameFor(region), "mi+gc");
  region.HUMin = 100.0;
  EXPECT_STREQ(Settings::DefaultMetricNameFor(region), "gc");
  region = itk::CTRegion();
  region.HasBox = true;
  region.Box = { { -10, -10, -10, 10, 10, 10 } };
  EXPECT_STREQ(Settings::DefaultMetricNameFor(region), "gc");
  Settings limits;
  limits.stepTolerance = RegistrationType::MinimumStepTolerance;
  limits.maximumIterations = RegistrationType::MaximumIterationsLimit;
  limits.numberOfCorrections = RegistrationType::MaximumNumberOfCorrections;
  limits.range = { { 90, 90, 90, 90, 90, 90 } };
  limits.initialPose = { { -90, 90, 0, 0, 0, 90 } };
  limits.shrinkFactors = { 4, 2, 1 };
  limits.restartDegrees = Settings::MaximumRestartDegrees;
  limits.restartSteps = Settings::MaximumRestartSteps;
  EXPECT_NO_THROW(limits.Verify());
  limits.stepTolerance = RegistrationType::MaximumStepTolerance;
  EXPECT_NO_THROW(limits.Verify());

  const std::vector<std::pair<std::string, std::function<void(Settings &)>>> bad = {
    { "range: ", [](Settings & s) { s.range[2] = 0.0; } },
    { "range: ", [](Settings & s) { s.range[4] = 91.0; } },
    { "initialPose: ry = 6 lies outside the range", [](Settings & s) { s.initialPose[4] = 6.0; } },
    { "numberOfThreads ", [](Settings & s) { s.numberOfThreads = -1; } },
    { "stepTolerance ", [](Settings & s) { s.stepTolerance = 0.0; } },
    { "stepTolerance ", [](Settings & s) { s.stepTolerance = std::nan(""); } },
    { "stepTolerance ", [](Settings & s) { s.stepTolerance = 11.0; } },
    { "maximumIterations ", [](Settings & s) { s.maximumIterations = 0; } },
    { "maximumIterations ", [](Settings & s) { s.maximumIterations = RegistrationType::MaximumIterationsLimit + 1; } },
    { "numberOfCorrections ", [](Settings & s) { s.numberOfCorrections = 21; } },
    { "i0 ", [](Settings & s) { s.i0 = -1.0; } },
    { "i0 ", [](Settings & s) { s.i0 = std::numeric_limits<double>::infinity(); } },
    { "shrinkFactors: ", [](Settings & s) { s.shrinkFactors = { 2 }; } },
    { "restartDegrees ", [](Settings & s) { s.restartDegrees = -0.5; } },
    { "restartDegrees ", [](Settings & s) { s.restartDegrees = std::nan(""); } },
    { "restartDegrees ", [](Settings & s) { s.restartDegrees = Settings::MaximumRestartDegrees + 0.5; } },
    { "restartDegrees ", [](Settings & s) { s.restartDegrees = std::numeric_limits<double>::infinity(); } },
    { "restartRounds ", [](Settings & s) { s.restartRounds = 0; } },
    { "restartRounds ", [](Settings & s) { s.restartRounds = Settings::MaximumRestartRounds + 1; } },
    { "restartSteps ", [](Settings & s) { s.restartSteps = 0; } },
    { "restartSteps ", [](Settings & s) { s.restartSteps = Settings::MaximumRestartSteps + 1; } },
    { "wholeCTFirst (--whole-ct-first): a first registration of the whole CT needs a region",
      [](Settings & s) { s.wholeCTFirst = "mi+gc"; } },
    { "wholeCTFirst (--whole-ct-first): ",
      [](Settings & s) {
        s.ctRegion.HUMin = 100.0;
        s.wholeCTFirst = "mi+xx";
      } },
  };
  auto registration = RegistrationType::New();
  for (const auto & [field, change] : bad)
  {
    Settings settings;
    change(settings);
    std::string refusal = "accepted";
    try
    {
      registration->SetSettings(settings);
    }
    catch (const itk::ExceptionObject & e)
    {
      refusal = e.GetDescription();
    }
    EXPECT_EQ(refusal.rfind(field, 0), 0u) << refusal;
    EXPECT_EQ(refusal.find('\n'), std::string::npos) << "one line: " << refusal;
  }
  EXPECT_EQ(registration->GetSettings().range, Settings{}.range) << "the settings before are kept";
  EXPECT_EQ(registration->GetSettings().stepTolerance, Settings{}.stepTolerance);
}

// The projector comes from the factory: the default renders the light field with a slab and ray casts without;
// a factory of the caller's is asked once per view and level, and once per view for the polarity's DRR at the start,
// and gives the default's registration to the bit.
TEST(RadiographRegistration, InterpolatorFactoryChoosesTheProjector)
{
  using LightFieldType = itk::LightFieldInterpolateImageFunction<CTType, double>;
  using RayCastType = itk::ExactRayCastInterpolateImageFunction<CTType, double>;
  const auto defaults = RegistrationType::MakeDefaultInterpolatorFactory(true, 0.02);
  EXPECT_NE(dynamic_cast<LightFieldType *>(defaults(MakeView(0)).GetPointer()), nullptr);
  EXPECT_NE(dynamic_cast<RayCastType *>(defaults(MakeView(0, false)).GetPointer()), nullptr);

  auto reference = MakeRegistration({ MakeView(0), MakeView(1) });
  EXPECT_FALSE(reference->GetInterpolatorFactory()) << "none set: the default";
  reference->Update();
  unsigned int calls = 0;
  auto         counted = MakeRegistration({ MakeView(0), MakeView(1) });
  counted->SetInterpolatorFactory([&calls, defaults](const RegistrationType::View & view) {
    ++calls;
    return defaults(view);
  });
  counted->Update();
  EXPECT_EQ(calls, 4u) << "two views, one level: each view's DRR at the start (its polarity) and its metric's";
  EXPECT_EQ(counted->GetPose(), reference->GetPose());
  EXPECT_EQ(counted->GetCost(), reference->GetCost());
  EXPECT_EQ(counted->GetNumberOfEvaluations(), reference->GetNumberOfEvaluations());

  // The result as data, and its JSON.
  const itk::RegistrationResult & result = counted->GetResult();
  EXPECT_EQ(result.method, RegistrationType::MethodEnum::LightField);
  EXPECT_EQ(result.metric, "mi");
  EXPECT_FALSE(result.correctionRounds) << "no CT: nothing to correct by";
  EXPECT_EQ(result.levels, std::vector<unsigned int>{ 1 });
  ASSERT_EQ(result.views.size(), 2u);
  EXPECT_EQ(result.views[1].name, "lateral");
  EXPECT_EQ(result.views[1].weight, 1.0);
  const auto & truth = TheCase().pose;
  EXPECT_EQ(counted->GetResultAsJSON(&truth),
            itk::RegistrationResultJSON::Format(result, &truth, counted->GetView(0).geometry));
  // The errors a physicist reads: per axis, and how far the isocenter lands from where it belongs.
  const auto known = nlohmann::json::parse(counted->GetResultAsJSON(&truth));
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_EQ(known["error_per_axis"][a].get<double>(), result.pose[a] - truth[a]) << a;
  }
  EXPECT_DOUBLE_EQ(
    known["isocenter_error_mm"].get<double>(),
    itk::PoseErrorMeasures::MeanTargetRegistrationError(
      *counted->GetView(0).geometry, truth, result.pose, { counted->GetView(0).geometry->GetIsocenter() }));
  EXPECT_FALSE(known.contains("mtre_mm")) << "no CT: no target points";
  EXPECT_EQ(known["status"], "ok");
  const auto json = nlohmann::json::parse(counted->GetResultAsJSON());
  EXPECT_FALSE(json.contains("correction_rounds"));
  EXPECT_EQ(json["pose"][0].get<double>(), result.pose[0]);

  auto none = MakeRegistration({ MakeView(0) });
  none->SetInterpolatorFactory(
    [](const RegistrationType::View &) { return RegistrationType::InterpolatorType::Pointer(); });
  EXPECT_NE(RefusalOf(none).find("the interpolator factory made no interpolator"), std::string::npos)
    << RefusalOf(none);
}

// A radiograph prepared as a fixed image, and binned 2 x 2: a block is used only if all its pixels are.
TEST(RadiographPreparation, MasksAndBins)
{
  const Case & c = TheCase();
  auto         mask = RegistrationType::MaskImageType::New();
  mask->CopyInformation(c.radiographs[0]);
  mask->SetRegions(c.radiographs[0]->GetLargestPossibleRegion());
  mask->Allocate();
  for (unsigned int j = 0; j < 48; ++j)
  {
    for (unsigned int i = 0; i < 64; ++i)
    {
      mask->GetBufferPointer()[j * 64 + i] = i >= 15 ? 1 : 0; // column 15 starts a block at an odd pixel
    }
  }
  auto preparation = itk::RadiographPreparation::New();
  preparation->SetRadiograph(c.radiographs[0]);
  preparation->SetGeometry(c.geometries[0]);
  preparation->SetMask(mask);
  preparation->CollimatorOff();
  preparation->Update();
  const auto & prepared = preparation->GetOutput();
  EXPECT_EQ(prepared.usedPixels, 49u * 48u);
  ASSERT_TRUE(prepared.mask);
  EXPECT_EQ(prepared.fixed->GetLargestPossibleRegion().GetSize(), (CTType::SizeType{ { 64, 48, 1 } }));
  EXPECT_EQ(prepared.fixed->GetPixel({ { 20, 10, 0 } }), c.radiographs[0]->GetPixel({ { 20, 10 } }));

  const auto binned = itk::RadiographPreparation::Bin(prepared, 2);
  EXPECT_EQ(binned.usedPixels, 24u * 24u) << "blocks from column 16 on: the one at 14-15 is half left out";
  const float * p = c.radiographs[0]->GetBufferPointer();
  const double  mean = (double(p[20 * 64 + 30]) + p[20 * 64 + 31] + p[21 * 64 + 30] + p[21 * 64 + 31]) / 4.0;
  EXPECT_EQ(binned.lineIntegrals->GetPixel({ { 15, 10 } }), static_cast<float>(mean));

  preparation->SetRadiograph(nullptr);
  EXPECT_THROW(preparation->Update(), itk::ExceptionObject);
}

// What holds no pose is refused before registering: a mask of fewer pixels than MinimumUsedPixels, a constant or
// all-zero radiograph; the registration says so, naming the view.
TEST(RadiographPreparation, DegenerateImagesAreRefused)
{
  const Case & c = TheCase();
  auto         mask = RegistrationType::MaskImageType::New();
  mask->CopyInformation(c.radiographs[0]);
  mask->SetRegions(c.radiographs[0]->GetLargestPossibleRegion());
  mask->Allocate();
  auto preparation = itk::RadiographPreparation::New();
  preparation->SetRadiograph(c.radiographs[0]);
  preparation->SetGeometry(c.geometries[0]);
  preparation->SetName("ap.mha");
  preparation->CollimatorOff();
  auto refusal = [&preparation]() -> std::string {
    try
    {
      preparation->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      return e.GetDescription();
    }
    return "";
  };
  for (const unsigned int used : { 1u, 63u, 64u })
  {
    mask->FillBuffer(0);
    for (unsigned int k = 0; k < used; ++k)
    {
      mask->GetBufferPointer()[20 * 64 + 10 + k] = 1;
    }
    preparation->SetMask(mask);
    if (used < itk::RadiographPreparation::MinimumUsedPixels)
    {
      EXPECT_EQ(refusal(),
                "ap.mha: the mask and the collimated borders leave " + std::to_string(used) +
                  " pixels; at least 64 are needed to register");
    }
    else
    {
      EXPECT_EQ(refusal(), "");
    }
  }
  preparation->SetMask(nullptr);
  for (const float value : { 0.0f, 2.5f })
  {
    auto flat = RegistrationType::RadiographType::New();
    flat->CopyInformation(c.radiographs[0]);
    flat->SetRegions(c.radiographs[0]->GetLargestPossibleRegion());
    flat->Allocate();
    flat->FillBuffer(value);
    preparation->SetRadiograph(flat);
    EXPECT_NE(refusal().find("ap.mha: the radiograph's line integrals are " + std::string(value == 0 ? "0" : "2.5") +
                             " at every pixel used"),
              std::string::npos)
      << value;
  }
}

// RenderDRR: a view's DRR at any pose by the registration's own projector: the ray caster's is the radiograph's
// (rendered by RayCastDRRImageFilter at that pose), the light field's at the answer is the answer's DRR; the review's
// view holds the radiograph as compared, normalised over the pixels used.
TEST(RadiographRegistration, RenderDRRUsesTheViewsProjector)
{
  const Case & c = TheCase();
  auto         rayCast = MakeRegistration({ MakeView(0, false) });
  rayCast->SetCT(c.ct);
  const auto exact = rayCast->RenderDRR(0, c.pose);
  const auto size = exact->GetLargestPossibleRegion().GetSize();
  ASSERT_EQ(size[0], 64u);
  ASSERT_EQ(size[1], 48u);
  for (std::size_t k = 0; k < 64 * 48; ++k)
  {
    ASSERT_FLOAT_EQ(exact->GetBufferPointer()[k], c.radiographs[0]->GetBufferPointer()[k]) << k;
  }
  auto lightField = MakeRegistration({ MakeView(0), MakeView(1) });
  lightField->Update();
  for (unsigned int v = 0; v < 2; ++v)
  {
    const auto   drr = lightField->RenderDRR(v, lightField->GetPose());
    const auto * answer = lightField->GetViewResult(v).finalDRR->GetBufferPointer();
    const float  peak = *std::max_element(answer, answer + 64 * 48);
    for (std::size_t k = 0; k < 64 * 48; ++k)
    {
      ASSERT_NEAR(drr->GetBufferPointer()[k], answer[k], 1e-5 * peak) << v << " " << k;
    }
  }
  EXPECT_NE(lfdrr_test::Refusal([&] { lightField->RenderDRR(2, lightField->GetPose()); }).find("no view 3"),
            std::string::npos);
  // Outside the slab's range the light field cannot render.
  EXPECT_FALSE(lfdrr_test::Refusal([&] { lightField->RenderDRR(0, { { 50, 0, 0, 0, 0, 0 } }); }).empty());

  const auto row = itk::RegistrationReview::Make(*lightField, 1, 0);
  EXPECT_EQ(row.name, "lateral");
  EXPECT_NEAR(row.gantry, 90.0, 1e-9);
  EXPECT_EQ(row.square, 8u); // 64 / 8
  EXPECT_EQ(row.orientation.right, "P");
  EXPECT_NEAR(row.scaleBarPixels, 10.0 * 1.5 / 6.0, 1e-9);
  EXPECT_NEAR(row.similarity, lightField->GetViewResult(1).similarity, 0.0);
  double sum = 0.0, squares = 0.0, used = 0.0;
  for (std::size_t k = 0; k < row.use.size(); ++k)
  {
    if (row.use[k])
    {
      sum += row.radiograph->GetBufferPointer()[k];
      squares += row.radiograph->GetBufferPointer()[k] * row.radiograph->GetBufferPointer()[k];
      used += 1.0;
    }
  }
  EXPECT_EQ(used, lightField->GetViewResult(1).usedPixels);
  EXPECT_NEAR(sum / used, 0.0, 1e-5);
  EXPECT_NEAR(squares / used, 1.0, 1e-5);
  // At the answer the registered DRR matches the radiograph far better than at the start (the nominal pose).
  double start = 0.0, answer = 0.0;
  for (std::size_t k = 0; k < row.use.size(); ++k)
  {
    const double r = row.radiograph->GetBufferPointer()[k];
    start += (r - row.startDRR->GetBufferPointer()[k]) * (r - row.startDRR->GetBufferPointer()[k]);
    answer += row.difference->GetBufferPointer()[k] * row.difference->GetBufferPointer()[k];
  }
  // (by about 3.5 times: the coarse light field's DRR differs from the ray-cast radiograph even at the pose).
  EXPECT_LT(answer, 0.5 * start) << answer << " " << start;
  EXPECT_GT(std::count(row.edges->GetBufferPointer(), row.edges->GetBufferPointer() + 64 * 48, 1), 30);
}
