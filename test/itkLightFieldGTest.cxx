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
// The light field: slab geometry fitted to a pose range, slab samples against direct ray casts,
// quadrilinear interpolation against a linear field, the light-field interpolator inside ResampleImageFilter
// against LightFieldImageFilter, poses outside the slab, and slab files.
#include "itkLightSlabFileIO.h"
#include "itkCTVolumeReader.h"
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightFieldInterpolateImageFunction.h"
#include "itkLightSlabImageFilter.h"
#include "itkRayCastDRRImageFilter.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkMetaDataObject.h"
#include "itkResampleImageFilter.h"
#include "lfdrrHostBusGuard.h"
#include "lfdrrTestUtilities.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <unistd.h>

using namespace lfdrr_test;

namespace
{
using itk::LightSlab;
using itk::LightSlabGeometry;
using itk::ProjectionGeometry;

struct Scene
{
  VolumeType::Pointer         ct;
  ProjectionGeometry::Pointer geometry;
  LightSlabGeometry::Pointer  slabGeometry;
  LightSlab::Pointer          slab;
};

// A 48^3 phantom, a 40x32 detector and a small slab: quick, and every code path.
const Scene &
GetScene()
{
  static Scene scene;
  if (scene.slab)
  {
    return scene;
  }
  auto phantom = itk::AnthropomorphicPhantomImageSource<VolumeType>::New();
  phantom->SetSize(48);
  phantom->Update();
  scene.ct = phantom->GetOutput();
  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  scene.geometry =
    ProjectionGeometry::FromConventional(1000, 1500, 20, iso, { { 40, 32 } }, ProjectionGeometry::SpacingType(10.0));
  scene.slabGeometry = LightSlabGeometry::New();
  scene.slabGeometry->Fit(
    *scene.geometry, itk::ProjectionGeometry::ImageCorners(scene.ct), { { 5, 5, 5, 5, 5, 5 } }, 6, 5, 48, 40);
  auto filter = itk::LightSlabImageFilter<VolumeType>::New();
  filter->SetInput(scene.ct);
  filter->SetSlabGeometry(scene.slabGeometry);
  filter->Update();
  scene.slab = filter->GetSlab();
  return scene;
}

itk::ProjectionGeometry::PoseType
RandomPose(std::mt19937 & rng, double scale)
{
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  itk::ProjectionGeometry::PoseType      pose;
  for (auto & p : pose)
  {
    p = scale * unit(rng);
  }
  return pose;
}
} // namespace

TEST(LightSlabGeometry, EveryRayOfEveryPoseInTheRangeFallsInsideTheSlab)
{
  const Scene & s = GetScene();
  std::mt19937  rng(11);
  const auto &  n = s.slabGeometry->GetSize();
  for (int k = 0; k < 200; ++k)
  {
    const auto pose = RandomPose(rng, 5.0);
    auto       inverse = s.geometry->MakePoseTransform(pose)->GetInverseTransform();
    const auto src = inverse->TransformPoint(s.geometry->GetSourcePoint());
    for (unsigned int j = 0; j < 32; j += 31)
    {
      for (unsigned int i = 0; i < 40; ++i)
      {
        LightSlabGeometry::ContinuousIndexType c;
        ASSERT_TRUE(s.slabGeometry->RayToSlab(src, inverse->TransformPoint(s.geometry->GetPixelCenter(i, j)), c));
        for (int a = 0; a < 4; ++a)
        {
          EXPECT_GE(c[a], 0.0);
          EXPECT_LE(c[a], n[a] - 1.0);
        }
      }
    }
  }
  EXPECT_THROW(LightSlabGeometry::New()->Fit(
                 *s.geometry, itk::ProjectionGeometry::ImageCorners(s.ct), { { 5, 5, 5, 5, 5, 5 } }, 1, 5, 8, 8),
               itk::ExceptionObject);
}

TEST(LightSlab, SamplesEqualDirectRayCasts)
{
  const Scene & s = GetScene();
  auto          caster = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>::New();
  caster->ConvertHUToAttenuationOn();
  caster->SetInputImage(s.ct);
  const auto &  n = s.slabGeometry->GetSize();
  const float * data = s.slab->GetData()->GetBufferPointer();
  int           nonZero = 0;
  for (unsigned int v = 0; v < n[1]; ++v)
    for (unsigned int u = 0; u < n[0]; ++u)
      for (unsigned int t = 0; t < n[3]; t += 3)
        for (unsigned int c = 0; c < n[2]; c += 2)
        {
          const auto   f = s.slabGeometry->FocalPoint(u, v);
          const auto   p = s.slabGeometry->VirtualPoint(c, t);
          const double expected = caster->IntegrateRay(f, p);
          const float  stored = data[c + n[2] * (t + n[3] * (u + n[0] * v))];
          ASSERT_EQ(stored, static_cast<float>(expected));
          // A ray through sample points interpolates to the sample itself.
          bool         inside = false;
          const double looked = s.slab->EvaluateRay(f, p, inside);
          ASSERT_TRUE(inside);
          EXPECT_NEAR(looked, expected, 1e-5 * std::max(1.0, expected));
          nonZero += expected > 0;
        }
  EXPECT_GT(nonZero, 100);
}

TEST(LightSlab, QuadrilinearInterpolationIsExactForALinearField)
{
  const Scene & s = GetScene();
  const auto &  n = s.slabGeometry->GetSize();
  auto          data = LightSlab::DataType::New();
  data->SetRegions(LightSlab::DataType::SizeType{ { n[2], n[3], n[0], n[1] } });
  data->Allocate();
  auto field = [](double u, double v, double ss, double t) { return 1.5 + 0.25 * u - 0.5 * v + 0.125 * ss + 0.75 * t; };
  float * p = data->GetBufferPointer();
  for (unsigned int v = 0; v < n[1]; ++v)
    for (unsigned int u = 0; u < n[0]; ++u)
      for (unsigned int t = 0; t < n[3]; ++t)
        for (unsigned int c = 0; c < n[2]; ++c)
        {
          *p++ = static_cast<float>(field(u, v, c, t));
        }
  auto slab = LightSlab::New();
  slab->SetGeometryAndData(s.slabGeometry, data);
  std::mt19937                           rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 1000; ++k)
  {
    LightSlabGeometry::ContinuousIndexType c;
    for (int a = 0; a < 4; ++a)
    {
      c[a] = unit(rng) * (n[a] - 1);
    }
    bool inside = false;
    EXPECT_NEAR(slab->Evaluate(c, inside), field(c[0], c[1], c[2], c[3]), 1e-5);
    EXPECT_TRUE(inside);
  }
  // Outside: reported, not read.
  bool                                   inside = true;
  LightSlabGeometry::ContinuousIndexType out{ { -0.5, 1, 1, 1 } };
  EXPECT_EQ(slab->Evaluate(out, inside), 0.0);
  EXPECT_FALSE(inside);
  out = { { 1, 1, n[2] - 0.9, 1 } };
  slab->Evaluate(out, inside);
  EXPECT_FALSE(inside);
}

TEST(LightSlab, LineKernelsAgreeBitForBitAndWithEvaluate)
{
  // Random samples, and lines of rays that enter, cross and leave the slab, lie on its faces, or have a pole.
  const Scene & s = GetScene();
  const auto &  n = s.slabGeometry->GetSize();
  auto          data = LightSlab::DataType::New();
  data->SetRegions(LightSlab::DataType::SizeType{ { n[2], n[3], n[0], n[1] } });
  data->Allocate();
  std::mt19937                           rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (float *p = data->GetBufferPointer(), *e = p + data->GetBufferedRegion().GetNumberOfPixels(); p != e; ++p)
  {
    *p = static_cast<float>(100.0 * unit(rng));
  }
  auto slab = LightSlab::New();
  slab->SetGeometryAndData(s.slabGeometry, data);
  using Kernel = LightSlab::LineKernel;
  std::vector<Kernel> kernels{ Kernel::Portable };
  for (Kernel k : { Kernel::AVX2, Kernel::AVX512 })
  {
    if (LightSlab::IsLineKernelAvailable(k))
    {
      kernels.push_back(k);
    }
  }
  std::cout << "line kernels compared: " << kernels.size() << std::endl;
  long long inside = 0, outside = 0;
  for (int trial = 0; trial < 500; ++trial)
  {
    // The last 100: lines like detector rows, across s at about a cell a ray, their t cell changing every few
    // rays and their u and v cells seldom (the float path and its blocks of shared rows).
    const bool         row = trial >= 400;
    const int          count = row ? static_cast<int>(n[2]) : 1 + static_cast<int>(unit(rng) * 300);
    LightSlab::RayLine line{};
    if (row)
    {
      line.x0 = 0.0;
      line.dx = 1.0 / count;
      line.y0 = unit(rng) - 0.5;
      line.dy = (unit(rng) - 0.5) * 0.4 / count;
      line.z0 = 1.0;
      line.dz = (unit(rng) - 0.5) * 2e-3 / count;
      const double across[4] = { (unit(rng) - 0.5) * 0.6, (unit(rng) - 0.5) * 2.0, n[2] - 2.0, n[3] * 0.75 };
      for (int k = 0; k < 4; ++k)
      {
        line.scale[k] = across[k];
        line.offset[k] = k == 2 ? 0.5 : k == 3 ? 0.5 * (n[3] - 1) : 0.2 + unit(rng) * (n[k] - 1.4);
      }
    }
    else
    {
      line.x0 = unit(rng) * 2 - 1;
      line.dx = (unit(rng) * 4 - 2) / count;
      line.y0 = unit(rng) * 2 - 1;
      line.dy = (unit(rng) * 4 - 2) / count;
      line.z0 = 1.0;
      line.dz = trial % 10 == 0 ? -2.0 / count : (unit(rng) - 0.5) / count; // a pole in every tenth
      for (int k = 0; k < 4; ++k)
      {
        line.offset[k] = unit(rng) * (n[k] - 1);
        line.scale[k] = trial % 7 == 0 ? 0.0 : (unit(rng) - 0.5) * n[k]; // constant rays in every seventh
      }
      if (trial % 14 == 0)
      {
        line.offset[trial % 4] = trial % 28 == 0 ? 0.0 : n[trial % 4] - 1.0; // on a face of the slab
      }
    }
    std::vector<float> reference(count);
    const auto         missed = slab->EvaluateLine(line, count, reference.data(), -7.0f, Kernel::Portable);
    for (Kernel k : kernels)
    {
      std::vector<float> values(count);
      EXPECT_EQ(slab->EvaluateLine(line, count, values.data(), -7.0f, k), missed);
      EXPECT_EQ(0, std::memcmp(values.data(), reference.data(), count * sizeof(float)))
        << "kernel " << static_cast<int>(k);
      // A part of the line (a render window): its rays' bits as in the whole line, nothing else written, the
      // misses of its own rays.
      for (int w = 0; w < 3; ++w)
      {
        const int          first = static_cast<int>(unit(rng) * count);
        const int          last = first + 1 + static_cast<int>(unit(rng) * (count - first));
        std::vector<float> part(count, 12345.0f);
        const auto         partMissed = slab->EvaluateLine(line, count, first, last, part.data(), -7.0f, k);
        EXPECT_EQ(
          partMissed,
          static_cast<itk::SizeValueType>(std::count(reference.begin() + first, reference.begin() + last, -7.0f)));
        EXPECT_EQ(0, std::memcmp(part.data() + first, reference.data() + first, (last - first) * sizeof(float)))
          << "kernel " << static_cast<int>(k) << ", rays " << first << " to " << last << " of " << count;
        EXPECT_EQ(std::count(part.begin(), part.end(), 12345.0f), count - (last - first));
      }
    }
    itk::SizeValueType expectedMissed = 0;
    for (int i = 0; i < count; ++i)
    {
      const double                           z = line.z0 + line.dz * i;
      const double                           x = (line.x0 + line.dx * i) / z, y = (line.y0 + line.dy * i) / z;
      LightSlabGeometry::ContinuousIndexType c;
      for (int k = 0; k < 4; ++k)
      {
        c[k] = line.offset[k] + line.scale[k] * (k % 2 ? y : x);
      }
      bool         in = false;
      const double expected = slab->Evaluate(c, in);
      expectedMissed += !in;
      if (std::abs(z) < 1e-9) // at the pole, rounding decides (a fused multiply-add or not)
      {
        expectedMissed += (reference[i] == -7.0f) - !in;
        continue;
      }
      if (in)
      {
        ++inside;
        EXPECT_NEAR(reference[i], expected, 2e-5 * std::max(1.0, std::abs(expected))) << trial << ", " << i;
      }
      else
      {
        ++outside;
        EXPECT_EQ(reference[i], -7.0f) << trial << ", " << i;
      }
    }
    EXPECT_EQ(missed, expectedMissed) << trial;
  }
  std::cout << "rays inside " << inside << ", outside " << outside << std::endl;
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
}

TEST(LightFieldImageFilter, CloseToTheRayCastAndEqualToTheInterpolatorInResample)
{
  const Scene & s = GetScene();
  const auto    pose = s.geometry->MakePoseTransform({ 2, -3, 1, 3, -2, 4 });
  auto          lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(s.slab);
  lf->SetGeometry(s.geometry);
  lf->SetTransform(pose);
  lf->Update();
  EXPECT_EQ(lf->GetNumberOfRaysOutside(), 0u);
  auto rc = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  rc->SetInput(s.ct);
  rc->SetGeometry(s.geometry);
  rc->SetTransform(pose);
  rc->ConvertHUToAttenuationOn();
  rc->Update();
  EXPECT_GT(NCC(lf->GetOutput(), rc->GetOutput()), 0.95) << "a coarse slab still renders the same anatomy";

  // The same rays through ResampleImageFilter: output grid = the detector, transform = inverse motion.
  auto interp = itk::LightFieldInterpolateImageFunction<VolumeType, double>::New();
  auto inverse = itk::Euler3DTransform<double>::New();
  pose->GetInverse(inverse);
  interp->SetSlab(s.slab);
  interp->SetTransform(inverse);
  interp->SetFocalPoint(s.geometry->GetSourcePoint());
  auto resample = itk::ResampleImageFilter<VolumeType, VolumeType>::New();
  resample->SetInput(s.ct);
  resample->SetTransform(inverse);
  resample->SetInterpolator(interp);
  resample->SetSize({ { 40, 32, 1 } });
  VolumeType::SpacingType spacing;
  spacing.Fill(10.0);
  resample->SetOutputSpacing(spacing);
  VolumeType::DirectionType direction;
  for (int r = 0; r < 3; ++r)
  {
    direction[r][0] = s.geometry->GetDetectorU()[r];
    direction[r][1] = s.geometry->GetDetectorV()[r];
    direction[r][2] = s.geometry->GetDetectorNormal()[r];
  }
  resample->SetOutputDirection(direction);
  resample->SetOutputOrigin(s.geometry->GetDetectorOrigin());
  resample->Update();
  double maxDiff = 0, peak = 0;
  for (unsigned int j = 0; j < 32; ++j)
  {
    for (unsigned int i = 0; i < 40; ++i)
    {
      const double a = lf->GetOutput()->GetPixel({ { i, j } });
      const double b = resample->GetOutput()->GetPixel({ { i, j, 0 } });
      maxDiff = std::max(maxDiff, std::abs(a - b));
      peak = std::max(peak, a);
    }
  }
  EXPECT_GT(peak, 1.0);
  EXPECT_LE(maxDiff, 1e-5 * peak);
  EXPECT_EQ(interp->GetNumberOfRaysOutside(), 0u);
}

TEST(LightFieldImageFilter, PosesOutsideTheSlabAreReportedNotCrashed)
{
  const Scene & s = GetScene();
  auto          lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(s.slab);
  lf->SetGeometry(s.geometry);
  auto pose = s.geometry->MakePoseTransform({ 0, 0, 0, 0, 0, 30 });
  lf->SetTransform(pose);
  lf->SetOutsideValue(-1.0f);
  lf->Update();
  EXPECT_GT(lf->GetNumberOfRaysOutside(), 100u);
  int marked = 0;
  for (unsigned int k = 0; k < 40 * 32; ++k)
  {
    marked += lf->GetOutput()->GetBufferPointer()[k] == -1.0f;
  }
  EXPECT_EQ(static_cast<unsigned>(marked), lf->GetNumberOfRaysOutside());
  // Changing the transform's parameters re-executes the filter.
  pose->SetParameters(s.geometry->MakePoseTransform({ 0, 0, 0, 0, 0, 0 })->GetParameters());
  lf->Update();
  EXPECT_EQ(lf->GetNumberOfRaysOutside(), 0u);
  // Serial and parallel agree to the bit.
  auto serial = itk::LightFieldImageFilter<DRRType>::New();
  serial->SetInput(s.slab);
  serial->SetGeometry(s.geometry);
  serial->SetTransform(pose);
  serial->SerialOn();
  serial->Update();
  EXPECT_EQ(std::memcmp(serial->GetOutput()->GetBufferPointer(), lf->GetOutput()->GetBufferPointer(), 40 * 32 * 4), 0);
}

TEST(LightFieldImageFilter, ARenderWindowHoldsTheWholeDRRsBitsAndZerosElsewhere)
{
  // A detector of 1.6 mm pixels over the scene's field (the float path of detector rows), poses inside the slab
  // and one that leaves it; windows of every shape: a pixel, a row, a column, off the block grid, the whole.
  const Scene &                 s = GetScene();
  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  const auto fine =
    ProjectionGeometry::FromConventional(1000, 1500, 20, iso, { { 250, 203 } }, ProjectionGeometry::SpacingType(1.6));
  const itk::ImageRegion<2> windows[] = { { { { 0, 0 } }, { { 250, 203 } } },   { { { 37, 11 } }, { { 181, 170 } } },
                                          { { { 13, 100 } }, { { 1, 1 } } },    { { { 0, 57 } }, { { 250, 1 } } },
                                          { { { 249, 0 } }, { { 1, 203 } } },   { { { 9, 3 } }, { { 7, 190 } } },
                                          { { { 120, 40 } }, { { 130, 163 } } } };
  for (const ProjectionGeometry::PoseType & pose : { ProjectionGeometry::PoseType{ { 2, -3, 1, 3, -2, 4 } },
                                                     ProjectionGeometry::PoseType{ { 0, 0, 0, 0, 0, 0 } },
                                                     ProjectionGeometry::PoseType{ { 0, 0, 0, 0, 0, 30 } } })
  {
    auto whole = itk::LightFieldImageFilter<DRRType>::New();
    whole->SetInput(s.slab);
    whole->SetGeometry(fine);
    whole->SetTransform(fine->MakePoseTransform(pose));
    whole->SetOutsideValue(-1.0f);
    whole->Update();
    for (const auto & window : windows)
    {
      for (const bool serial : { false, true })
      {
        auto part = itk::LightFieldImageFilter<DRRType>::New();
        part->SetInput(s.slab);
        part->SetGeometry(fine);
        part->SetTransform(fine->MakePoseTransform(pose));
        part->SetOutsideValue(-1.0f);
        part->SetRenderWindow(window);
        part->SetSerial(serial);
        part->Update();
        itk::SizeValueType missed = 0;
        int                differ = 0, notZero = 0;
        for (unsigned int j = 0; j < 203; ++j)
        {
          for (unsigned int i = 0; i < 250; ++i)
          {
            const float a = part->GetOutput()->GetPixel({ { i, j } });
            const float b = whole->GetOutput()->GetPixel({ { i, j } });
            if (window.IsInside(itk::Index<2>{ { i, j } }))
            {
              differ += std::memcmp(&a, &b, sizeof(float)) != 0;
              missed += b == -1.0f;
            }
            else
            {
              notZero += a != 0.0f;
            }
          }
        }
        EXPECT_EQ(differ, 0) << window << " pose rz " << pose[5];
        EXPECT_EQ(notZero, 0) << window;
        EXPECT_EQ(part->GetNumberOfRaysOutside(), missed) << window;
      }
    }
    EXPECT_EQ(whole->GetNumberOfRaysOutside() > 0, pose[5] == 30) << "the last pose leaves the slab";
  }
  auto outside = itk::LightFieldImageFilter<DRRType>::New();
  outside->SetInput(s.slab);
  outside->SetGeometry(fine);
  outside->SetRenderWindow({ { { 200, 0 } }, { { 51, 10 } } });
  try
  {
    outside->Update();
    FAIL() << "a window beyond the detector was rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("does not lie inside the 250x203 detector"), std::string::npos)
      << e.GetDescription();
  }
}

TEST(LightSlab, FilesRoundTripAndBadFilesAreRefused)
{
  const Scene &     s = GetScene();
  const std::string file = OutputDir() + "/slab_roundtrip.nrrd";
  itk::LightSlabFileIO::Write(*s.slab, file);
  const auto back = itk::LightSlabFileIO::Read(file);
  EXPECT_EQ(back->GetGeometry()->ToJSONString(), s.slab->GetGeometry()->ToJSONString());
  // The slab records the CT it was computed from: equal for an equal copy, different for one other voxel or
  // another spacing.
  using SlabFilterType = itk::LightSlabImageFilter<VolumeType>;
  const std::string fingerprint = back->GetGeometry()->GetCTFingerprint();
  EXPECT_EQ(fingerprint, SlabFilterType::CTFingerprint(s.ct));
  const auto & ctSize = s.ct->GetBufferedRegion().GetSize();
  EXPECT_EQ(fingerprint.rfind(std::to_string(ctSize[0]) + "x" + std::to_string(ctSize[1]) + "x" +
                                std::to_string(ctSize[2]) + " fnv1a64:",
                              0),
            0u)
    << fingerprint;
  EXPECT_STREQ(s.slabGeometry->GetCTFingerprint(), ""); // the filter's input geometry is left as it was
  auto copy = VolumeType::New();
  copy->CopyInformation(s.ct);
  copy->SetRegions(s.ct->GetBufferedRegion());
  copy->Allocate();
  std::copy(s.ct->GetBufferPointer(),
            s.ct->GetBufferPointer() + s.ct->GetBufferedRegion().GetNumberOfPixels(),
            copy->GetBufferPointer());
  EXPECT_EQ(SlabFilterType::CTFingerprint(copy), fingerprint);
  copy->GetBufferPointer()[1234] += 1.0f;
  EXPECT_NE(SlabFilterType::CTFingerprint(copy), fingerprint);
  copy->GetBufferPointer()[1234] -= 1.0f;
  auto spacing = copy->GetSpacing();
  spacing[2] *= 1.01;
  copy->SetSpacing(spacing);
  EXPECT_NE(SlabFilterType::CTFingerprint(copy), fingerprint);
  const size_t n = s.slabGeometry->GetNumberOfSamples();
  EXPECT_EQ(std::memcmp(back->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), n * 4), 0);

  auto expectRefused = [](const std::string & path, const std::string & needle) {
    try
    {
      itk::LightSlabFileIO::Read(path);
      ADD_FAILURE() << "accepted " << path;
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(needle), std::string::npos) << e.GetDescription();
    }
  };
  expectRefused(OutputDir() + "/no_such_slab.nrrd", "no such");
  // Truncated: the header and half the samples.
  std::ifstream in(file, std::ios::binary);
  std::string   bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(OutputDir() + "/slab_truncated.nrrd", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expectRefused(OutputDir() + "/slab_truncated.nrrd", "truncated");
  // Inconsistent geometry: sizes that disagree with the data.
  std::string inconsistent = bytes;
  const auto  at = inconsistent.find("\"size\":[6,5,48,40]");
  ASSERT_NE(at, std::string::npos);
  inconsistent.replace(at, 18, "\"size\":[5,6,48,40]");
  std::ofstream(OutputDir() + "/slab_inconsistent.nrrd", std::ios::binary) << inconsistent;
  expectRefused(OutputDir() + "/slab_inconsistent.nrrd", "geometry says");
  // No geometry at all.
  std::string anonymous = bytes;
  anonymous.replace(anonymous.find("LightSlabGeometry:="), 17, "SomethingElseGeom");
  std::ofstream(OutputDir() + "/slab_nogeometry.nrrd", std::ios::binary) << anonymous;
  expectRefused(OutputDir() + "/slab_nogeometry.nrrd", "geometry is missing");
}

// Slab files are mapped, not copied: the samples are the file's bytes, which ITK's own NRRD reader reads as the
// same image; files of other writers (ITK's, whose samples may begin at any byte) are read into memory. Mapping
// installs no signal handler (the library is a guest). With a host's SIGBUS handler that asks MappedSlabGuard (as
// lfdrr's does), a file cut while mapped reads as zeros where it was cut, and the DRR rendered from it is refused.
TEST(LightSlab, FilesAreMappedAndACutWhileMappedIsRefused)
{
  const Scene &     s = GetScene();
  const std::string file = OutputDir() + "/slab_mapped.nrrd";
  itk::LightSlabFileIO::Write(*s.slab, file);
  const size_t     n = s.slabGeometry->GetNumberOfSamples();
  struct sigaction before, after;
  ASSERT_EQ(::sigaction(SIGBUS, nullptr, &before), 0);
  const auto mapped = itk::LightSlabFileIO::Read(file);
  ASSERT_TRUE(mapped->IsMapped());
  ASSERT_EQ(::sigaction(SIGBUS, nullptr, &after), 0);
  EXPECT_EQ(after.sa_handler, before.sa_handler) << "mapping a slab changed the host's SIGBUS handler";
  EXPECT_EQ(after.sa_flags, before.sa_flags);
  const HostBusGuard host;
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(mapped->GetData()->GetBufferPointer()) % 64, 0u);
  EXPECT_EQ(std::memcmp(mapped->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), n * 4), 0);

  using DataType = LightSlab::DataType;
  auto itkReader = itk::ImageFileReader<DataType>::New(); // the oracle: ITK's NrrdImageIO reads our file
  itkReader->SetFileName(file);
  itkReader->Update();
  const auto * itkData = itkReader->GetOutput();
  EXPECT_EQ(itkData->GetBufferedRegion(), s.slab->GetData()->GetBufferedRegion());
  EXPECT_EQ(itkData->GetSpacing(), s.slab->GetData()->GetSpacing());
  EXPECT_EQ(itkData->GetOrigin(), s.slab->GetData()->GetOrigin());
  EXPECT_EQ(itkData->GetDirection(), s.slab->GetData()->GetDirection());
  EXPECT_EQ(std::memcmp(itkData->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), n * 4), 0);
  std::string json;
  ASSERT_TRUE(itk::ExposeMetaData<std::string>(itkData->GetMetaDataDictionary(), "LightSlabGeometry", json));
  EXPECT_EQ(json, s.slab->GetGeometry()->ToJSONString());

  // What ITK writes (the format's other writer; here its samples begin at an odd byte): read into memory.
  auto data = DataType::New();
  data->Graft(s.slab->GetData());
  const std::string itkFile = OutputDir() + "/slab_itk.nrrd";
  for (int pad = 0; pad < 4; ++pad) // spaces after the JSON until the samples begin at an odd byte
  {
    itk::MetaDataDictionary dictionary;
    itk::EncapsulateMetaData<std::string>(
      dictionary, "LightSlabGeometry", s.slab->GetGeometry()->ToJSONString() + std::string(pad, ' '));
    data->SetMetaDataDictionary(dictionary);
    auto writer = itk::ImageFileWriter<DataType>::New();
    writer->SetFileName(itkFile);
    writer->SetInput(data);
    writer->Update();
    std::ifstream in(itkFile, std::ios::binary);
    std::string   head(1 << 16, '\0');
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    if ((head.find("\n\n") + 2) % 4 != 0)
    {
      break;
    }
  }
  const auto copied = itk::LightSlabFileIO::Read(itkFile);
  EXPECT_FALSE(copied->IsMapped());
  EXPECT_EQ(std::memcmp(copied->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), n * 4), 0);

  // Cut while mapped: the render reads zeros past the cut, and refuses its DRR.
  auto lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(mapped);
  lf->SetGeometry(s.geometry);
  lf->SetPose({ { 1, -1, 0.5, 1, 0, -1 } });
  lf->Update();
  ASSERT_EQ(::truncate(file.c_str(), 4096), 0);
  lf->SetPose({ { 1, -1, 0.5, 1, 0, -0.5 } });
  try
  {
    lf->Update();
    ADD_FAILURE() << "a DRR of a slab cut while mapped was rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("slab_mapped.nrrd: the light slab file was cut while in use"),
              std::string::npos)
      << e.GetDescription();
  }
  auto interp = itk::LightFieldInterpolateImageFunction<VolumeType, double>::New(); // the same in Resample
  interp->SetSlab(mapped);
  interp->SetFocalPoint(s.geometry->GetSourcePoint());
  EXPECT_THROW(interp->Evaluate(s.geometry->GetPixelCenter(20, 16)), itk::ExceptionObject);
  const float * samples = mapped->GetData()->GetBufferPointer();
  EXPECT_EQ(samples[n - 1], 0.0f) << "past the cut the samples read as zeros";
  // The slab in memory is unaffected, and so is a slab mapped from a file replaced by a rename (what
  // AtomicFileWriter does): the mapping keeps the old file.
  const std::string replaced = OutputDir() + "/slab_replaced.nrrd";
  itk::LightSlabFileIO::Write(*s.slab, replaced);
  const auto kept = itk::LightSlabFileIO::Read(replaced);
  itk::LightSlabFileIO::Write(*s.slab, replaced);
  EXPECT_EQ(std::memcmp(kept->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), n * 4), 0);
  EXPECT_NO_THROW(kept->VerifyMapping());
  // A file cut before it is read is refused as truncated, as before.
  ASSERT_EQ(::truncate(replaced.c_str(), 4096), 0);
  try
  {
    itk::LightSlabFileIO::Read(replaced);
    ADD_FAILURE() << "a truncated slab was read";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("truncated"), std::string::npos) << e.GetDescription();
  }
}

// A slab is for the geometry it was fitted to, within stated tolerances (1e-3 mm for the source, 1e-6 for the
// unit beam axis): a geometry file written with 3 decimals passes, a source 2e-3 mm away or a beam axis turned
// by 1e-5 does not.
TEST(LightSlabGeometry, AcceptsTheGeometryWithinItsTolerances)
{
  const Scene & s = GetScene();
  const auto &  slabGeometry = *s.slab->GetGeometry();
  auto          fromJSON = [](const std::string & text) {
    auto g = itk::ProjectionGeometry::New();
    g->FromJSONString(text, "g.json");
    return g;
  };
  // The points (source, detector origin, isocenter) as a file with 3 decimals holds them.
  const std::string json = s.geometry->ToJSONString();
  auto              fewerDigits = fromJSON(json);
  auto              round3 = [](itk::ProjectionGeometry::PointType p) {
    for (int d = 0; d < 3; ++d)
    {
      p[d] = std::round(p[d] * 1000.0) / 1000.0;
    }
    return p;
  };
  fewerDigits->SetSourcePoint(round3(s.geometry->GetSourcePoint()));
  fewerDigits->SetDetectorOrigin(round3(s.geometry->GetDetectorOrigin()));
  fewerDigits->SetIsocenter(round3(s.geometry->GetIsocenter()));
  EXPECT_GT(fewerDigits->GetSourcePoint().EuclideanDistanceTo(s.geometry->GetSourcePoint()), 1e-5);
  EXPECT_NO_THROW(slabGeometry.VerifyProjectionGeometry(*fewerDigits, "s.nrrd"));
  auto refused = [&](const itk::ProjectionGeometry & g, const std::string & what) {
    try
    {
      slabGeometry.VerifyProjectionGeometry(g, "s.nrrd");
      ADD_FAILURE() << what << " was accepted";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find("s.nrrd: the light slab was computed for another geometry"),
                std::string::npos)
        << e.GetDescription();
    }
  };
  auto moved = fromJSON(json);
  auto source = moved->GetSourcePoint();
  source[0] += 9e-4;
  moved->SetSourcePoint(source);
  EXPECT_NO_THROW(slabGeometry.VerifyProjectionGeometry(*moved, "s.nrrd"));
  source[0] += 1.1e-3;
  moved->SetSourcePoint(source);
  refused(*moved, "a source 2e-3 mm away");
  // The detector moved across the beam by 1e-5 of the source-detector distance turns the axis by 1e-5.
  auto       turned = fromJSON(json);
  const auto sd = (s.geometry->GetDetectorOrigin() - s.geometry->GetSourcePoint()).GetNorm();
  auto       origin = turned->GetDetectorOrigin();
  origin += s.geometry->GetDetectorU() * (1e-5 * sd);
  turned->SetDetectorOrigin(origin);
  refused(*turned, "a beam axis turned by 1e-5");
}

TEST(LightSlabImageFilter, RefusesASlabLargerThanMemoryBeforeAllocating)
{
  const Scene & s = GetScene();
  auto          g = LightSlabGeometry::New();
  g->Fit(*s.geometry, itk::ProjectionGeometry::ImageCorners(s.ct), { { 5, 5, 5, 5, 5, 5 } }, 4096, 4096, 4096, 4096);
  auto filter = itk::LightSlabImageFilter<VolumeType>::New();
  filter->SetInput(s.ct);
  filter->SetSlabGeometry(g);
  try
  {
    filter->Update();
    FAIL() << "accepted a 2^48-sample slab";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("MiB are available"), std::string::npos) << e.GetDescription();
  }
  EXPECT_EQ(filter->GetOutput()->GetData(), nullptr); // nothing allocated
}

TEST(LightFieldImageFilter, PixelsWhoseRaysAreSlabSamplesEqualTheRayCast)
{
  // A slab laid out by hand so that, at the nominal pose, the source is focal sample (1, 1) and the ray of
  // detector pixel (i, j) crosses the virtual plane (through the isocenter) exactly at sample (i, j): AP,
  // 9 x 7 pixels of 15 mm at SID 1500 are 10 mm apart at SAD 1000.
  const Scene &                 s = GetScene();
  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  auto g =
    ProjectionGeometry::FromConventional(1000, 1500, 0, iso, { { 9, 7 } }, ProjectionGeometry::SpacingType(15.0));
  auto sg = LightSlabGeometry::New();
  sg->FromJSONString("{\"source\":[0,-1000,0],\"normal\":[0,1,0],\"axis1\":[1,0,0],\"axis2\":[0,0,-1],"
                     "\"virtual_plane_distance\":1000,\"effective_plane_distance\":1300,\"size\":[3,3,9,7],"
                     "\"start\":[-5,-5,-40,-30],\"spacing\":[5,5,10,10],\"range\":[1,1,1,1,1,1],"
                     "\"hu_to_attenuation\":true,\"mu_water\":0.02}",
                     "hand-made slab");
  auto slabFilter = itk::LightSlabImageFilter<VolumeType>::New();
  slabFilter->SetInput(s.ct);
  slabFilter->SetSlabGeometry(sg);
  slabFilter->Update();
  auto lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(slabFilter->GetSlab());
  lf->SetGeometry(g);
  lf->Update();
  auto rc = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  rc->SetInput(s.ct);
  rc->SetGeometry(g);
  rc->ConvertHUToAttenuationOn();
  rc->Update();
  for (unsigned int j = 0; j < 7; ++j)
  {
    for (unsigned int i = 0; i < 9; ++i)
    {
      const double expected = rc->GetOutput()->GetPixel({ { i, j } });
      EXPECT_NEAR(lf->GetOutput()->GetPixel({ { i, j } }), expected, 1e-5 * std::max(expected, 1.0)) << i << "," << j;
    }
  }
  EXPECT_GT(rc->GetOutput()->GetPixel({ { 4, 3 } }), 1.0);
}

TEST(LightSlabImageFilter, SameSlabWhateverTheThreadCount)
{
  const Scene & s = GetScene();
  auto          one = itk::LightSlabImageFilter<VolumeType>::New();
  one->SetInput(s.ct);
  one->SetSlabGeometry(s.slabGeometry);
  one->SetNumberOfThreads(1);
  one->Update();
  const size_t bytes = s.slabGeometry->GetNumberOfBytes();
  EXPECT_EQ(std::memcmp(one->GetOutput()->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), bytes),
            0);
}

// The slab filter's output is a LightSlab in the pipeline: updating the DRR computes the slab, and a new slab
// geometry re-executes both. A pose vector (SetPose) renders what its transform renders, and one outside the
// slab's range is refused.
TEST(LightFieldImageFilter, PipelineFromTheCTAndPoseVectors)
{
  const Scene & s = GetScene();
  auto          slabFilter = itk::LightSlabImageFilter<VolumeType>::New();
  slabFilter->SetInput(s.ct);
  slabFilter->SetSlabGeometry(s.slabGeometry);
  auto lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(slabFilter->GetOutput());
  lf->SetGeometry(s.geometry);
  const ProjectionGeometry::PoseType pose{ { 1.0, -2.0, 0.5, 2.0, -1.0, 3.0 } };
  lf->SetPose(pose);
  lf->Update();
  ASSERT_NE(slabFilter->GetOutput()->GetData(), nullptr);
  const auto bytes = s.slab->GetGeometry()->GetNumberOfBytes();
  EXPECT_EQ(
    std::memcmp(slabFilter->GetOutput()->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), bytes),
    0);

  auto byTransform = itk::LightFieldImageFilter<DRRType>::New();
  byTransform->SetInput(s.slab);
  byTransform->SetGeometry(s.geometry);
  byTransform->SetTransform(s.geometry->MakePoseTransform(pose));
  byTransform->Update();
  const auto n = lf->GetOutput()->GetBufferedRegion().GetNumberOfPixels();
  EXPECT_EQ(
    std::memcmp(lf->GetOutput()->GetBufferPointer(), byTransform->GetOutput()->GetBufferPointer(), n * sizeof(float)),
    0);
  // ITK's thread pool instead of OpenMP: the same bits.
  byTransform->UseITKThreadPoolOn();
  byTransform->SetNumberOfThreads(3);
  byTransform->Update();
  EXPECT_EQ(
    std::memcmp(lf->GetOutput()->GetBufferPointer(), byTransform->GetOutput()->GetBufferPointer(), n * sizeof(float)),
    0);
  ProjectionGeometry::PoseType given;
  EXPECT_TRUE(lf->GetPose(given));
  EXPECT_FALSE(byTransform->GetPose(given));

  lf->SetPose({ { 0.0, 0.0, 0.0, 0.0, 0.0, 6.0 } });
  try
  {
    lf->Update();
    ADD_FAILURE() << "a pose outside the slab's range was rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("rz = 6 lies outside the light slab's range"), std::string::npos)
      << e.GetDescription();
  }
}

// A header may claim any size: sizes other than the geometry's, or a text encoding with fewer characters than
// samples, are refused before the samples are allocated (a fuzzer's file claimed 888888882 x 2 x 2 x 2).
TEST(LightSlab, HeaderSizesAreCheckedBeforeAllocating)
{
  const Scene &     s = GetScene();
  const std::string file = OutputDir() + "/slab_header.nrrd";
  itk::LightSlabFileIO::Write(*s.slab, file);
  std::ifstream     in(file, std::ios::binary);
  std::string       text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto &      n = s.slab->GetGeometry()->GetSize();
  const std::string sizes = "sizes: " + std::to_string(n[2]) + " " + std::to_string(n[3]) + " " + std::to_string(n[0]) +
                            " " + std::to_string(n[1]);
  ASSERT_NE(text.find(sizes), std::string::npos);
  auto refused = [&](const std::string & contents, const std::string & reason) {
    const std::string bad = OutputDir() + "/slab_header_bad.nrrd";
    std::ofstream(bad, std::ios::binary) << contents;
    try
    {
      itk::LightSlabFileIO::Read(bad);
      ADD_FAILURE() << "read: " << reason;
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(reason), std::string::npos) << e.GetDescription();
    }
  };
  std::string huge = text;
  huge.replace(huge.find(sizes),
               sizes.size(),
               "sizes: 888888882 " + std::to_string(n[3]) + " " + std::to_string(n[0]) + " " + std::to_string(n[1]));
  refused(huge, "samples but its geometry says");
  std::string ascii = text.substr(0, text.find("\n\n") + 2) + "0 1 2\n";
  ascii.replace(ascii.find("encoding: raw"), std::string("encoding: raw").size(), "encoding: ascii");
  refused(ascii, "truncated");
}

// A bone-only, boxed slab records its window and box in its header (ct_region) and its CT fingerprint; it reads
// back the same; its samples are the same bits whatever the thread count and equal the windowed ray casts; and it
// is refused with one line by VerifyCT for the whole CT or another window or box, and an edited header is refused.
TEST(LightSlab, WindowAndBoxAreRecordedAndAnotherRegionIsRefused)
{
  const Scene & s = GetScene();
  itk::CTRegion region;
  region.HUMin = 200.0;
  region.HasBox = true;
  region.Box = { { -80, -80, -80, 60, 60, 60 } };
  auto compute = [&](int threads) {
    auto filter = itk::LightSlabImageFilter<VolumeType>::New();
    filter->SetInput(s.ct);
    filter->SetSlabGeometry(s.slabGeometry);
    filter->SetCTRegion(region);
    filter->SetNumberOfThreads(threads);
    filter->Update();
    return filter->GetSlab();
  };
  const auto   one = compute(1);
  const auto   three = compute(3);
  const size_t bytes = s.slabGeometry->GetNumberOfBytes();
  EXPECT_EQ(std::memcmp(one->GetData()->GetBufferPointer(), three->GetData()->GetBufferPointer(), bytes), 0);
  EXPECT_NE(std::memcmp(one->GetData()->GetBufferPointer(), s.slab->GetData()->GetBufferPointer(), bytes), 0);
  // The samples are the windowed ray casts.
  auto caster = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>::New();
  caster->ConvertHUToAttenuationOn();
  caster->SetCTRegion(region);
  caster->SetInputImage(s.ct);
  const auto & n = s.slabGeometry->GetSize();
  for (unsigned int k = 0; k < 50; ++k)
  {
    const unsigned int a = (k * 7) % n[0], b = (k * 3) % n[1], c = (k * 11) % n[2], d = (k * 13) % n[3];
    const double expected = caster->IntegrateRay(s.slabGeometry->FocalPoint(a, b), s.slabGeometry->VirtualPoint(c, d));
    const float  sample = one->GetData()->GetBufferPointer()[c + n[2] * (d + n[3] * (a + n[0] * b))];
    EXPECT_EQ(sample, static_cast<float>(expected)) << k;
  }
  const std::string file = OutputDir() + "/slab_region.nrrd";
  itk::LightSlabFileIO::Write(*one, file);
  const auto back = itk::LightSlabFileIO::Read(file);
  EXPECT_EQ(back->GetGeometry()->GetCTRegion().ToString(), region.ToString());
  EXPECT_EQ(back->GetGeometry()->GetCTRegion().ToString(), "hu[200,inf] box[-80,-80,-80,60,60,60] shadow");
  const std::string fingerprint = back->GetGeometry()->GetCTFingerprint();
  EXPECT_EQ(fingerprint, LightSlabGeometry::ComputeCTFingerprint(s.ct.GetPointer()) + " " + region.ToString());
  EXPECT_NE(back->GetGeometry()->ToJSONString().find("\"ct_region\""), std::string::npos);
  EXPECT_EQ(Refusal([&] { back->VerifyCT(s.ct.GetPointer(), "bone.nrrd", "ct.mha", region, "the registration"); }), "");
  EXPECT_EQ(Refusal([&] { back->VerifyCT(s.ct.GetPointer(), "bone.nrrd", "ct.mha"); }),
            "bone.nrrd: the light slab was computed with the HU window [200, inf] and the CT box [-80, -80, -80; 60, "
            "60, 60] mm (shadow), but the CT's settings give no HU window and no CT box; compute the slab with the "
            "same --hu-min, --hu-max and --ct-box");
  itk::CTRegion other = region;
  other.HUMin = 150.0;
  EXPECT_NE(Refusal([&] {
              back->VerifyCT(s.ct.GetPointer(), "bone.nrrd", "ct.mha", other, "x");
            }).find("but x give the HU window [150, inf]"),
            std::string::npos);
  other = region;
  other.Box[0] = -70;
  EXPECT_NE(Refusal([&] { back->GetGeometry()->VerifyCTRegion(other, "bone.nrrd", "x"); }).find("bone.nrrd: "),
            std::string::npos);
  // The whole-CT slab is refused for the region too.
  EXPECT_NE(Refusal([&] {
              s.slab->GetGeometry()->VerifyCTRegion(region, "full.nrrd", "x");
            }).find("full.nrrd: the light slab was computed with no HU window and no CT box"),
            std::string::npos);
  // An edited header: the region without the fingerprint's suffix.
  auto        edited = LightSlabGeometry::New();
  std::string json = back->GetGeometry()->ToJSONString();
  const auto  at = json.find("hu[200,inf]");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 11, "hu[100,inf]");
  EXPECT_NE(Refusal([&] {
              edited->FromJSONString(json, "edited.nrrd");
            }).find("edited.nrrd: the light slab's ct_region and ct_fingerprint disagree"),
            std::string::npos);
  // A box outside the CT is refused before anything is computed.
  auto filter = itk::LightSlabImageFilter<VolumeType>::New();
  filter->SetInput(s.ct);
  filter->SetSlabGeometry(s.slabGeometry);
  itk::CTRegion outside;
  outside.HasBox = true;
  outside.Box = { { 1000, 1000, 1000, 1100, 1100, 1100 } };
  filter->SetCTRegion(outside);
  EXPECT_NE(Refusal([&] { filter->Update(); }).find("--ct-box 1000,1000,1000,1100,1100,1100: the box lies outside"),
            std::string::npos);
}
