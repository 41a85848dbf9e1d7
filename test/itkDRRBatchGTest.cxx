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
// DRRBatchImageSource: every slice bit for bit the projector's DRR of its pose alone, whatever the threads;
// the poses' CSV and the refusals.
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkCTVolumeReader.h"
#include "itkDRRBatchImageSource.h"
#include "itkAtomicFileWriter.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightSlabImageFilter.h"
#include "itkRayCastDRRImageFilter.h"

#include "gtest/gtest.h"

#include <cstdio>
#include <fstream>
#include <string>

namespace
{
using CTType = itk::Image<float, 3>;
using DRRType = itk::Image<float, 2>;
using PoseType = itk::DRRBatchImageSource::PoseType;

struct Case
{
  CTType::Pointer                  ct;
  itk::ProjectionGeometry::Pointer geometry;
  itk::LightSlab::ConstPointer     slab;
};

const Case &
TheCase()
{
  static const Case c = [] {
    Case c;
    auto phantom = itk::AnthropomorphicPhantomImageSource<CTType>::New();
    phantom->SetSize(40);
    phantom->Update();
    c.ct = phantom->GetOutput();
    // A non-square detector: rows and columns cannot be confused.
    c.geometry = itk::ProjectionGeometry::FromConventional(
      1000, 1500, 30, itk::CTVolumeReader::Center(c.ct), { { 40, 28 } }, itk::ProjectionGeometry::SpacingType(7.0));
    auto slabGeometry = itk::LightSlabGeometry::New();
    slabGeometry->Fit(*c.geometry, c.ct.GetPointer(), { { 5, 5, 5, 5, 5, 5 } }, 6, 6, 40, 28);
    auto slab = itk::LightSlabImageFilter<CTType>::New();
    slab->SetInput(c.ct);
    slab->SetSlabGeometry(slabGeometry);
    slab->Update();
    c.slab = slab->GetSlab();
    return c;
  }();
  return c;
}

const std::vector<PoseType> Poses{ { { 0, 0, 0, 0, 0, 0 } },
                                   { { 1.5, -2, 0.5, 2, -1, 3 } },
                                   { { -3, 1, 2, -1.5, 4, -2 } },
                                   { { 4.9, 4.9, -4.9, 4.9, -4.9, 4.9 } },
                                   { { 0.25, 0, 0, 0, 0, -0.5 } } };

// The batch of `projector` equals `projector` rendering each pose alone, bit for bit.
void
ExpectSlicesEqualSingleRenders(itk::DRRBatchImageSource::ProjectorType * projector, int threads)
{
  projector->SetNumberOfThreads(threads);
  auto batch = itk::DRRBatchImageSource::New();
  batch->SetProjector(projector);
  batch->SetPoses(Poses);
  batch->Update();
  const auto * stack = batch->GetOutput();
  const auto   size = stack->GetLargestPossibleRegion().GetSize();
  ASSERT_EQ(size[0], 40u);
  ASSERT_EQ(size[1], 28u);
  ASSERT_EQ(size[2], Poses.size());
  EXPECT_DOUBLE_EQ(stack->GetSpacing()[0], 7.0);
  EXPECT_DOUBLE_EQ(stack->GetSpacing()[2], 1.0);
  EXPECT_GE(batch->GetRenderSeconds(), 0.0);
  const std::size_t pixels = size[0] * size[1];
  for (std::size_t k = 0; k < Poses.size(); ++k)
  {
    projector->SetPose(Poses[k]);
    projector->Update();
    const float * single = projector->GetOutput()->GetBufferPointer();
    EXPECT_TRUE(std::equal(single, single + pixels, stack->GetBufferPointer() + k * pixels))
      << "pose " << k << ", " << threads << " threads";
    EXPECT_GT(*std::max_element(single, single + pixels), 0.0f); // the phantom is in view
  }
}
} // namespace

TEST(DRRBatchImageSource, LightFieldSlicesAreTheSingleDRRs)
{
  const Case & c = TheCase();
  for (int threads : { 1, 2, 3 })
  {
    auto lf = itk::LightFieldImageFilter<DRRType>::New();
    lf->SetInput(c.slab);
    lf->SetGeometry(c.geometry);
    ExpectSlicesEqualSingleRenders(lf, threads);
  }
}

// The batch renders in the order of FocalIndex: where the moved source meets the focal plane. For a motion
// parallel to that plane the moved source lies in it, so every ray of the pose crosses the plane there.
TEST(LightFieldImageFilter, FocalIndexIsWhereTheMovedSourceMeetsTheFocalPlane)
{
  const Case & c = TheCase();
  auto         lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(c.slab);
  lf->SetGeometry(c.geometry);
  const auto &   sg = *c.slab->GetGeometry();
  const auto     inPlane = sg.GetAxis1() * 3.0 - sg.GetAxis2() * 2.0; // mm, in the focal plane
  const PoseType pose{ { inPlane[0], inPlane[1], inPlane[2], 0, 0, 0 } };
  const auto     inverse = c.geometry->MakePoseTransform(pose)->GetInverseTransform();
  const auto     source = inverse->TransformPoint(c.geometry->GetSourcePoint());
  for (const auto & pixel : { c.geometry->GetPixelCenter(0, 0), c.geometry->GetPixelCenter(39, 27) })
  {
    itk::LightSlabGeometry::ContinuousIndexType index;
    ASSERT_TRUE(sg.RayToSlab(source, inverse->TransformPoint(pixel), index));
    const auto focal = lf->FocalIndex(pose);
    EXPECT_NEAR(focal[0], index[0], 1e-9);
    EXPECT_NEAR(focal[1], index[1], 1e-9);
  }
  // 3 mm and 2 mm of motion move it by that many focal cells' spacings, against the motion.
  const auto still = lf->FocalIndex({ { 0, 0, 0, 0, 0, 0 } }), moved = lf->FocalIndex(pose);
  EXPECT_NEAR((still[0] - moved[0]) * sg.GetSpacing()[0], 3.0, 1e-9);
  EXPECT_NEAR((still[1] - moved[1]) * sg.GetSpacing()[1], -2.0, 1e-9);
}

TEST(DRRBatchImageSource, RayCastSlicesAreTheSingleDRRs)
{
  const Case & c = TheCase();
  auto         rc = itk::RayCastDRRImageFilter<CTType, DRRType>::New();
  rc->SetInput(c.ct);
  rc->SetGeometry(c.geometry);
  rc->ConvertHUToAttenuationOn();
  ExpectSlicesEqualSingleRenders(rc, 2);
}

TEST(DRRBatchImageSource, RefusesWhatItCannotRender)
{
  const Case & c = TheCase();
  auto         lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(c.slab);
  lf->SetGeometry(c.geometry);
  auto batch = itk::DRRBatchImageSource::New();
  EXPECT_THROW(batch->Update(), itk::ExceptionObject); // no projector
  batch->SetProjector(lf);
  EXPECT_THROW(batch->Update(), itk::ExceptionObject); // no pose
  batch->SetPoses({ Poses[1], { { 0, 0, 0, 0, 0, 5.5 } } });
  try
  {
    batch->Update();
    ADD_FAILURE() << "a pose outside the slab's range was rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("pose 2: "), std::string::npos) << e.GetDescription();
  }
}

// The memory check counts the peak, the copies the caller holds included, and refuses before allocating.
TEST(DRRBatchImageSource, TheMemoryCheckCountsThePeak)
{
  const Case & c = TheCase();
  auto         lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(c.slab);
  lf->SetGeometry(c.geometry);
  auto batch = itk::DRRBatchImageSource::New();
  batch->SetProjector(lf);
  batch->SetPoses(std::vector<PoseType>(1000, Poses[1]));
  const double drr = 4.0 * 40 * 28, stack = 1000 * drr;
  const double alone = batch->GetRequiredBytes();
  EXPECT_GE(alone, stack + drr);
  EXPECT_LT(alone, 1.1 * stack) << "the stack and a little";
  batch->SetStackCopies(itk::AtomicFileWriter::ReadBackCopies);
  EXPECT_DOUBLE_EQ(batch->GetRequiredBytes(), alone + stack);
  batch->SetMemoryLimit(1.5 * stack); // the stack fits, the stack and its copy do not
  try
  {
    batch->Update();
    ADD_FAILURE() << "a batch beyond the memory limit was rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("MiB at its peak (with 1 copy to write and check it)"),
              std::string::npos)
      << e.GetDescription();
  }
  EXPECT_EQ(batch->GetOutput()->GetBufferPointer(), nullptr) << "refused before allocating";
  batch->SetStackCopies(0);
  batch->Update();
  EXPECT_NE(batch->GetOutput()->GetBufferPointer(), nullptr);
}

TEST(DRRBatchImageSource, ReadsThePosesCSV)
{
  const std::string path = ::testing::TempDir() + "lfdrr_batch_poses.csv";
  auto              write = [&path](const std::string & text) { std::ofstream(path, std::ios::binary) << text; };
  write("tx, ty, tz, rx, ry, rz\r\n1,2,3,4,5,6\r\n\r\n  -0.5 , 1e-3,0,0,0,-7.25\n");
  const auto poses = itk::DRRBatchImageSource::ReadPoses(path);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0], (PoseType{ { 1, 2, 3, 4, 5, 6 } }));
  EXPECT_EQ(poses[1], (PoseType{ { -0.5, 1e-3, 0, 0, 0, -7.25 } }));
  write("1,2,3,4,5,6\n");
  EXPECT_EQ(itk::DRRBatchImageSource::ReadPoses(path).size(), 1u); // no header
  const std::vector<std::pair<std::string, std::string>> bad{
    { "1,2,3,4,5\n", "line 1: expected six numbers" },
    { "1,2,3,4,5,6\n1,2,3,4,5,6,7\n", "line 2: expected six numbers" },
    { "tx,ty,tz,rx,ry,rz\n1,2,x,4,5,6\n", "line 2: expected six numbers" },
    { "1,2,3,4,5,6\nheader,late,1,2,3,4\n", "line 2" },
    { "1,2,3,4,5,inf\n", "line 1: the values must be finite" },
    { "tx,ty,tz,rx,ry,rz\n\n", "no pose in the file" },
    { "", "no pose in the file" },
  };
  for (const auto & [text, message] : bad)
  {
    write(text);
    try
    {
      itk::DRRBatchImageSource::ReadPoses(path);
      ADD_FAILURE() << "accepted \"" << text << "\"";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string what = e.GetDescription();
      EXPECT_NE(what.find(path + ": " + message), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  std::remove(path.c_str());
  EXPECT_THROW(itk::DRRBatchImageSource::ReadPoses(path), itk::ExceptionObject);
}
