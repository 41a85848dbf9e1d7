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
#include "itkRayCastDRRImageFilter.h"
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkResampleImageFilter.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkCommand.h"
#include "itkRadiographPreparation.h"
#include "lfdrrTestUtilities.h"

#include <algorithm>
#include <cstring>

using namespace lfdrr_test;

namespace
{
using FilterType = itk::RayCastDRRImageFilter<VolumeType, DRRType>;
using itk::ProjectionGeometry;

VolumeType::Pointer
Phantom(unsigned int n)
{
  auto source = itk::AnthropomorphicPhantomImageSource<VolumeType>::New();
  source->SetSize(n);
  source->Update();
  return source->GetOutput();
}

ProjectionGeometry::Pointer
Geometry(double gantry, unsigned int n, double pixel)
{
  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  return ProjectionGeometry::FromConventional(
    1000, 1500, gantry, iso, { { n, n } }, ProjectionGeometry::SpacingType(pixel));
}

DRRType::Pointer
Render(const VolumeType * ct, const ProjectionGeometry * g, const itk::Transform<double, 3, 3> * pose, int threads,
       bool serial = false, const itk::ImageRegion<2> & window = {})
{
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->SetTransform(pose);
  filter->SetNumberOfThreads(threads);
  filter->SetSerial(serial);
  filter->SetRenderWindow(window);
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  return filter->GetOutput();
}

bool
BitIdentical(const DRRType * a, const DRRType * b)
{
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  return n == b->GetBufferedRegion().GetNumberOfPixels() &&
         std::memcmp(a->GetBufferPointer(), b->GetBufferPointer(), n * sizeof(float)) == 0;
}
} // namespace

TEST(RayCastDRRImageFilter, PixelsEqualSingleRayCasts)
{
  auto ct = Phantom(64);
  auto g = Geometry(30, 40, 8.0);
  auto drr = Render(ct, g, nullptr, 0);
  auto caster = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>::New();
  caster->ConvertHUToAttenuationOn();
  caster->SetInputImage(ct);
  for (unsigned int j = 0; j < 40; j += 3)
  {
    for (unsigned int i = 0; i < 40; i += 3)
    {
      const float expected = static_cast<float>(caster->IntegrateRay(g->GetSourcePoint(), g->GetPixelCenter(i, j)));
      EXPECT_EQ(drr->GetPixel({ { i, j } }), expected);
    }
  }
  EXPECT_EQ(drr->GetLargestPossibleRegion().GetSize()[0], 40u);
  EXPECT_DOUBLE_EQ(drr->GetSpacing()[0], 8.0);
  EXPECT_GT(drr->GetPixel({ { 20, 20 } }), 1.0); // the body attenuates
}

TEST(RayCastDRRImageFilter, SameImageWhateverTheThreadCount)
{
  auto       ct = Phantom(64);
  auto       g = Geometry(45, 61, 6.0);
  const auto pose = g->MakePoseTransform({ 3, -2, 4, 2, -3, 1.5 });
  auto       serial = Render(ct, g, pose, 1, true);
  for (int threads : { 1, 2, 3, 8 })
  {
    EXPECT_TRUE(BitIdentical(serial, Render(ct, g, pose, threads))) << threads << " threads";
  }
}

TEST(RayCastDRRImageFilter, ARenderWindowHoldsTheWholeDRRsBitsAndZerosElsewhere)
{
  auto       ct = Phantom(64);
  auto       g = Geometry(45, 61, 6.0);
  const auto pose = g->MakePoseTransform({ 3, -2, 4, 2, -3, 1.5 });
  const auto whole = Render(ct, g, pose, 2);
  for (const itk::ImageRegion<2> & window : { itk::ImageRegion<2>({ { 5, 7 } }, { { 40, 33 } }),
                                              itk::ImageRegion<2>({ { 60, 0 } }, { { 1, 61 } }),
                                              itk::ImageRegion<2>({ { 16, 16 } }, { { 16, 16 } }) })
  {
    for (const int threads : { 1, 2 })
    {
      const auto part = Render(ct, g, pose, threads, false, window);
      int        differ = 0, notZero = 0;
      for (unsigned int j = 0; j < 61; ++j)
      {
        for (unsigned int i = 0; i < 61; ++i)
        {
          const float a = part->GetPixel({ { i, j } });
          const float b = whole->GetPixel({ { i, j } });
          if (window.IsInside(itk::Index<2>{ { i, j } }))
          {
            differ += std::memcmp(&a, &b, sizeof(float)) != 0;
          }
          else
          {
            notZero += a != 0.0f;
          }
        }
      }
      EXPECT_EQ(differ, 0) << window << ", " << threads << " threads";
      EXPECT_EQ(notZero, 0) << window;
    }
  }
}

TEST(RayCastDRRImageFilter, PoseEqualsTheDRROfTheMovedCT)
{
  // DRR(v) must be the projection of the CT moved by G(v): compare with the DRR at the identity pose of the
  // CT resampled by ITK (output(p) = CT(G^-1 p), linear interpolation).
  auto       ct = Phantom(128);
  auto       g = Geometry(0, 96, 4.0);
  const auto pose = g->MakePoseTransform({ 4, -3, 5, 3, -4, 5 });
  auto       moved = itk::ResampleImageFilter<VolumeType, VolumeType>::New();
  moved->SetInput(ct);
  moved->SetReferenceImage(ct);
  moved->UseReferenceImageOn();
  moved->SetTransform(pose->GetInverseTransform());
  moved->SetInterpolator(itk::LinearInterpolateImageFunction<VolumeType, double>::New());
  moved->SetDefaultPixelValue(-1000);
  moved->Update();

  auto         atPose = Render(ct, g, pose, 0);
  auto         ofMoved = Render(moved->GetOutput(), g, nullptr, 0);
  auto         atRest = Render(ct, g, nullptr, 0);
  const double ncc = NCC(atPose.GetPointer(), ofMoved.GetPointer());
  std::cout << "NCC(DRR at pose, DRR of moved CT) = " << ncc
            << ", NCC(DRR at pose, DRR at rest) = " << NCC(atPose.GetPointer(), atRest.GetPointer()) << std::endl;
  EXPECT_GT(ncc, 0.999);
  EXPECT_GT(ncc, NCC(atPose.GetPointer(), atRest.GetPointer()) + 0.005) << "the pose visibly moves the DRR";
  // Per pixel, within the blur of one linear resampling.
  double       sumDiff = 0, sum = 0;
  const size_t n = atPose->GetBufferedRegion().GetNumberOfPixels();
  for (size_t k = 0; k < n; ++k)
  {
    sumDiff += std::abs(atPose->GetBufferPointer()[k] - ofMoved->GetBufferPointer()[k]);
    sum += atPose->GetBufferPointer()[k];
  }
  EXPECT_LT(sumDiff / sum, 0.01);
}

// The rays' transform (a registration's, G^-1) is used as it is: the DRR of the motion G, to within the rounding
// of one matrix inversion; SetTransform and SetPose clear it.
TEST(RayCastDRRImageFilter, RayTransformIsTheInverseMotion)
{
  auto       ct = Phantom(64);
  auto       g = Geometry(0, 48, 8.0);
  const auto motion = g->MakePoseTransform({ 4, -3, 5, 3, -4, 5 });
  const auto rays = motion->GetInverseTransform();
  auto       filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->ConvertHUToAttenuationOn();
  filter->SetRayTransform(rays);
  EXPECT_TRUE(filter->GetTransformMovesTheRays());
  filter->Update();
  DRRType::Pointer byRays = filter->GetOutput();
  byRays->DisconnectPipeline();
  filter->SetTransform(motion);
  EXPECT_FALSE(filter->GetTransformMovesTheRays());
  filter->Update();
  const DRRType * byMotion = filter->GetOutput();
  const size_t    n = byMotion->GetBufferedRegion().GetNumberOfPixels();
  double          worst = 0.0, peak = 0.0;
  for (size_t k = 0; k < n; ++k)
  {
    worst = std::max(worst, double(std::abs(byRays->GetBufferPointer()[k] - byMotion->GetBufferPointer()[k])));
    peak = std::max(peak, double(byMotion->GetBufferPointer()[k]));
  }
  EXPECT_GT(peak, 1.0);
  EXPECT_LE(worst, 1e-5 * peak) << "the same DRR but for the last bits of the inversion";
  filter->SetRayTransform(rays);
  filter->SetPose({ 0, 0, 0, 0, 0, 0 });
  EXPECT_FALSE(filter->GetTransformMovesTheRays());
  EXPECT_EQ(filter->GetTransform(), nullptr);
}

TEST(RayCastDRRImageFilter, SourceInsideTheCTIsRefused)
{
  auto                          ct = Phantom(32);
  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  auto g = ProjectionGeometry::FromConventional(100, 1500, 0, iso, { { 8, 8 } }, ProjectionGeometry::SpacingType(1.0));
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  try
  {
    filter->Update();
    FAIL() << "accepted a source inside the CT";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("source lies inside the CT"), std::string::npos);
  }
  auto noGeometry = FilterType::New();
  noGeometry->SetInput(ct);
  EXPECT_THROW(noGeometry->Update(), itk::ExceptionObject);
}

TEST(RayCastDRRImageFilter, ReExecutesOnNewPoseAndReportsProgress)
{
  auto ct = Phantom(48);
  auto g = Geometry(0, 48, 8.0);
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->ConvertHUToAttenuationOn();
  std::vector<float> progress;
  auto               observer = itk::CStyleCommand::New();
  observer->SetClientData(&progress);
  observer->SetCallback([](itk::Object * caller, const itk::EventObject &, void * data) {
    static_cast<std::vector<float> *>(data)->push_back(static_cast<itk::ProcessObject *>(caller)->GetProgress());
  });
  filter->AddObserver(itk::ProgressEvent(), observer);
  // Serial: an event per 16x16 tile (9 here) between 0 and 1. In parallel only thread 0 reports, and it may
  // get no tile at all on a loaded machine, so there only 0 and 1 are certain.
  filter->SerialOn();
  filter->Update();
  ASSERT_GE(progress.size(), 11u);
  EXPECT_FLOAT_EQ(progress.front(), 0.0f);
  EXPECT_FLOAT_EQ(progress.back(), 1.0f);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  filter->SerialOff();
  progress.clear();
  filter->Modified();
  filter->Update();
  ASSERT_GE(progress.size(), 2u);
  EXPECT_FLOAT_EQ(progress.back(), 1.0f);
  const float first = filter->GetOutput()->GetPixel({ { 24, 24 } });
  auto        pose = g->MakePoseTransform({ 0, 0, 0, 0, 0, 20 });
  filter->SetTransform(pose);
  filter->Update();
  EXPECT_NE(filter->GetOutput()->GetPixel({ { 24, 24 } }), first);
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("NumberOfThreads"), std::string::npos);
}

// A bone-only, boxed DRR is the same bits whatever the thread count, differs from the full one, and is zero
// outside the box's shadow in Inside mode.
TEST(RayCastDRRImageFilter, WindowedAndBoxedDRRSameWhateverTheThreadCount)
{
  auto          ct = Phantom(64);
  auto          g = Geometry(30, 61, 6.0);
  const auto    pose = g->MakePoseTransform({ 2, -1, 3, 1, -2, 0.5 });
  itk::CTRegion region;
  region.HUMin = 200.0;
  region.HasBox = true;
  region.Box = { { -60, -80, -50, 40, 60, 70 } };
  region.BoxMode = itk::CTRegion::BoxModeEnum::Inside;
  auto render = [&](int threads, bool serial, const itk::CTRegion & r) {
    auto filter = FilterType::New();
    filter->SetInput(ct);
    filter->SetGeometry(g);
    filter->SetTransform(pose);
    filter->SetNumberOfThreads(threads);
    filter->SetSerial(serial);
    filter->ConvertHUToAttenuationOn();
    filter->SetCTRegion(r);
    filter->Update();
    DRRType::Pointer out = filter->GetOutput();
    out->DisconnectPipeline();
    return out;
  };
  const auto serial = render(1, true, region);
  for (int threads : { 1, 2, 3, 8 })
  {
    EXPECT_TRUE(BitIdentical(serial, render(threads, false, region))) << threads << " threads";
  }
  const auto   full = render(2, false, itk::CTRegion());
  const auto   n = serial->GetBufferedRegion().GetNumberOfPixels();
  const float *a = serial->GetBufferPointer(), *f = full->GetBufferPointer();
  double       sumBoxed = 0.0, sumFull = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    EXPECT_LE(a[k], f[k] + 1e-6f) << k; // fewer voxels attenuate, none more
    sumBoxed += a[k];
    sumFull += f[k];
  }
  EXPECT_GT(sumBoxed, 0.0);
  EXPECT_LT(sumBoxed, 0.8 * sumFull);
}

// The box's shadow: the corners projected through the source, their bounding rectangle grown by
// CTRegion::ShadowMarginPixels (8). Gantry 0: source at (0, -1000, 0), detector plane y = 500, columns along +x,
// rows along -z, 101x101 pixels of 2 mm centred on the beam axis (pixel 50). Box x 0 to 20, y -10 to 10, z 0 to
// 30: by hand, the nearest face (y = -10) magnifies 1500 / 990; x 20 -> column 50 + 20 * 1500/990 / 2 = 65.15,
// x 0 -> 50; z 30 -> row 50 - 22.73 = 27.27, z 0 -> 50. Pixels touched: columns 50 to 65, rows 27 to 50; with the
// margin columns 42 to 73, rows 19 to 58.
TEST(CTRegion, BoxShadowIsTheRectangleOfTheProjectedCorners)
{
  auto          g = Geometry(0, 101, 2.0);
  itk::CTRegion region;
  EXPECT_EQ(region.ShadowRectangle(*g), (std::array<long long, 4>{ { 0, 0, 100, 100 } })); // no box: everything
  region.HasBox = true;
  region.Box = { { 0, -10, 0, 20, 10, 30 } };
  EXPECT_EQ(region.ShadowRectangle(*g), (std::array<long long, 4>{ { 42, 19, 73, 58 } }));
  const auto use = region.ShadowOnDetector(*g);
  EXPECT_EQ(std::count(use.begin(), use.end(), 1), (73 - 42 + 1) * (58 - 19 + 1));
  EXPECT_EQ(use[19 * 101 + 42], 1);
  EXPECT_EQ(use[19 * 101 + 41], 0);
  EXPECT_EQ(use[59 * 101 + 42], 0);
  // Clipped to the detector.
  region.Box = { { 100, -10, 0, 400, 10, 30 } };
  const auto clipped = region.ShadowRectangle(*g);
  EXPECT_EQ(clipped[2], 100);
  // A box reaching the source has no shadow.
  region.Box = { { -10, -1100, -10, 10, 10, 10 } };
  EXPECT_NE(Refusal([&] { region.ShadowRectangle(*g); }).find("has no shadow"), std::string::npos);
}

// A ROI drawn on the radiograph, and the box shadow, in the pixels a view compares (usedPixels): a rectangle
// x0,y0,x1,y1 keeps the pixels whose centres lie inside, edges included; a polygon by the even-odd rule; both
// intersect the box's shadow and the mask. A ROI off the detector is refused.
TEST(RadiographPreparation, ROIAndBoxShadowChooseThePixelsCompared)
{
  using Preparation = itk::RadiographPreparation;
  auto g = Geometry(0, 101, 2.0);
  auto radiograph = DRRType::New();
  radiograph->SetRegions(DRRType::SizeType{ { 101, 101 } });
  radiograph->Allocate();
  for (std::size_t k = 0; k < 101 * 101; ++k)
  {
    radiograph->GetBufferPointer()[k] = static_cast<float>((k * 7919) % 101) / 10.0f;
  }
  auto used = [&](const Preparation::ROIType & roi, const itk::CTRegion & region) {
    auto p = Preparation::New();
    p->SetRadiograph(radiograph);
    p->SetGeometry(g);
    p->SetCollimator(false);
    p->SetROI(roi);
    p->SetCTRegion(region);
    p->Update();
    return p->GetOutput().usedPixels;
  };
  EXPECT_EQ(used({}, itk::CTRegion()), 101u * 101u);
  EXPECT_EQ(used(Preparation::ParseROI("10,20,30,40"), itk::CTRegion()), 21u * 21u);
  EXPECT_EQ(used(Preparation::ParseROI("10.5,20.5;30.5,20.5;30.5,40.5;10.5,40.5"), itk::CTRegion()), 20u * 20u);
  // The triangle x >= -0.5, y >= -0.5, x + y < 19.5: the pixels with i + j <= 19, 20 * 21 / 2.
  EXPECT_EQ(used(Preparation::ParseROI("-0.5,-0.5;20,-0.5;-0.5,20"), itk::CTRegion()), 210u);
  itk::CTRegion region;
  region.HasBox = true;
  region.Box = { { 0, -10, 0, 20, 10, 30 } }; // shadow columns 42 to 73, rows 19 to 58
  EXPECT_EQ(used({}, region), 32u * 40u);
  EXPECT_EQ(used(Preparation::ParseROI("30,10,50,30"), region), 9u * 12u); // columns 42-50, rows 19-30
  EXPECT_NE(Refusal([&] {
              used(Preparation::ParseROI("0,0,101,10"), region);
            }).find("the ROI: the point (101, 10) lies outside the 101x101 detector"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { Preparation::ParseROI("1,2,3"); }).find("expected a rectangle x0,y0,x1,y1 or a polygon"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { Preparation::ParseROI("1,2;3,4"); }).find("a polygon needs at least three points"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { Preparation::ParseROI("5,2,3,4"); }).find("x0 < x1 and y0 < y1"), std::string::npos);
  EXPECT_NE(Refusal([&] { Preparation::ParseROI("1,nan,3,4"); }).find("'nan' is not a finite number"),
            std::string::npos);
}
