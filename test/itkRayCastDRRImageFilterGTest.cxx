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
       bool serial = false)
{
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->SetTransform(pose);
  filter->SetNumberOfThreads(threads);
  filter->SetSerial(serial);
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
