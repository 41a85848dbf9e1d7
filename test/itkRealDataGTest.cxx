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
// Tests on the real CT volumes (../shared/data, or LFDRR_DATA_DIR): direction cosines honoured, pose and
// determinism on anatomy, and agreement with an independent renderer (plastimatch drr -i exact).
// Under CI (CI=true) a missing volume fails the test; elsewhere it skips.
#include "itkPoseErrorMeasures.h"
#include "itkCTVolumeReader.h"
#include "itkRayCastDRRImageFilter.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkResampleImageFilter.h"
#include "itkLinearInterpolateImageFunction.h"
#include "lfdrrTestUtilities.h"

#include <cstring>
#include <random>
#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>

using namespace lfdrr_test;

namespace
{
using FilterType = itk::RayCastDRRImageFilter<VolumeType, DRRType>;
using itk::ProjectionGeometry;


VolumeType::Pointer
Read(const std::string & path)
{
  return itk::ReadImage<VolumeType>(path);
}


// The registration tests' geometry: SAD 1000, SID 1500, AP, 128^2 pixels of 2 mm, centred on the CT.
ProjectionGeometry::Pointer
SmallGeometry(const VolumeType * ct)
{
  return ProjectionGeometry::FromConventional(
    1000, 1500, 0, itk::CTVolumeReader::Center(ct), { { 128, 128 } }, ProjectionGeometry::SpacingType(2.0));
}

DRRType::Pointer
Render(const VolumeType * ct, const ProjectionGeometry * g, const itk::Transform<double, 3, 3> * pose = nullptr,
       int threads = 0)
{
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->SetTransform(pose);
  filter->SetNumberOfThreads(threads);
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  return filter->GetOutput();
}

double
MaxAbsDiff(const DRRType * a, const DRRType * b, double & peak)
{
  double       m = 0.0;
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  peak = 0.0;
  for (size_t k = 0; k < n; ++k)
  {
    m = std::max(m, static_cast<double>(std::abs(a->GetBufferPointer()[k] - b->GetBufferPointer()[k])));
    peak = std::max(peak, static_cast<double>(std::abs(a->GetBufferPointer()[k])));
  }
  return m;
}
} // namespace

TEST(RealData, DirectionCosinesAreHonoured)
{
  // abdomen_ct_3mm has direction diag(-1, -1, 1). Rewrite the same voxels with identity direction (indices
  // flipped in x and y, origin at the old far corner): the same object in space, so the same DRR.
  LFDRR_REQUIRE_DATA(path, "abdomen_ct_3mm.nii.gz");
  const auto flipped = Read(path);
  ASSERT_LT(flipped->GetDirection()[0][0], 0.0);
  ASSERT_LT(flipped->GetDirection()[1][1], 0.0);
  const auto                size = flipped->GetLargestPossibleRegion().GetSize();
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  VolumeType::IndexType far = { { static_cast<long>(size[0]) - 1, static_cast<long>(size[1]) - 1, 0 } };
  PointType             origin;
  flipped->TransformIndexToPhysicalPoint(far, origin);
  auto                                          plain = MakeVolume(size, flipped->GetSpacing(), origin, identity);
  itk::ImageRegionIteratorWithIndex<VolumeType> it(plain, plain->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    auto i = it.GetIndex();
    i[0] = size[0] - 1 - i[0];
    i[1] = size[1] - 1 - i[1];
    it.Set(flipped->GetPixel(i));
  }
  for (double gantry : { 0.0, 90.0, 30.0 })
  {
    auto g = ProjectionGeometry::FromConventional(
      1000, 1500, gantry, itk::CTVolumeReader::Center(flipped), { { 128, 96 } }, ProjectionGeometry::SpacingType(3.0));
    const auto   pose = g->MakePoseTransform({ 3, -4, 2, 2, -3, 4 });
    const auto   a = Render(flipped, g, pose);
    const auto   b = Render(plain, g, pose);
    double       peak;
    const double diff = MaxAbsDiff(a, b, peak);
    EXPECT_GT(peak, 1.0);
    EXPECT_LE(diff, 1e-5 * peak) << "gantry " << gantry;
  }
}

TEST(RealData, SameImageWhateverTheThreadCountOnChest)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  const auto ct = Read(path);
  auto       g = ProjectionGeometry::FromConventional(
    1000, 1500, 20, itk::CTVolumeReader::Center(ct), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
  const auto   pose = g->MakePoseTransform({ 1, 2, -3, 1.5, -2, 3 });
  const auto   one = Render(ct, g, pose, 1);
  const auto   two = Render(ct, g, pose, 2);
  const auto   five = Render(ct, g, pose, 5);
  const size_t bytes = one->GetBufferedRegion().GetNumberOfPixels() * sizeof(float);
  EXPECT_EQ(std::memcmp(one->GetBufferPointer(), two->GetBufferPointer(), bytes), 0);
  EXPECT_EQ(std::memcmp(one->GetBufferPointer(), five->GetBufferPointer(), bytes), 0);
}

TEST(RealData, PoseEqualsTheDRROfTheMovedChest)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  const auto ct = Read(path);
  auto       g = SmallGeometry(ct);
  const auto pose = g->MakePoseTransform({ 4, -3, 5, 3, -4, 5 });
  auto       moved = itk::ResampleImageFilter<VolumeType, VolumeType>::New();
  moved->SetInput(ct);
  // A grid 24 voxels wider on each side, so that no moved voxel falls off it.
  constexpr long pad = 24;
  auto           size = ct->GetLargestPossibleRegion().GetSize();
  for (auto & s : size)
  {
    s += 2 * pad;
  }
  PointType origin;
  ct->TransformIndexToPhysicalPoint({ { -pad, -pad, -pad } }, origin);
  moved->SetSize(size);
  moved->SetOutputOrigin(origin);
  moved->SetOutputSpacing(ct->GetSpacing());
  moved->SetOutputDirection(ct->GetDirection());
  moved->SetTransform(pose->GetInverseTransform());
  moved->SetDefaultPixelValue(-1000);
  moved->Update();
  const auto   atPose = Render(ct, g, pose);
  const double ncc = NCC(atPose.GetPointer(), Render(moved->GetOutput(), g).GetPointer());
  // Controls: the DRR at rest, and at the inverse motion (a sign error in the convention would match it).
  const double rest = NCC(atPose.GetPointer(), Render(ct, g).GetPointer());
  const double inverse = NCC(atPose.GetPointer(), Render(ct, g, pose->GetInverseTransform()).GetPointer());
  std::cout << "NCC(DRR at pose, DRR of the moved chest) = " << ncc << "; controls: at rest " << rest
            << ", inverse pose " << inverse << std::endl;
  // Linear resampling smooths the 1.5 mm anatomy (ribs, vessels), which costs about 1e-3 of NCC here.
  EXPECT_GT(ncc, 0.998);
  EXPECT_LT(rest, ncc - 0.01);
  EXPECT_LT(inverse, ncc - 0.01);
}

namespace
{
// Runs a program quietly, from its argument vector (no shell); returns its exit status.
int
Quietly(const std::vector<std::string> & argv)
{
  return lfdrr_test::RunProgram(argv);
}

// plastimatch drr writes <prefix>0000.raw: columns x rows little-endian float32, row 0 first; its (row r,
// column c) is our pixel (i = c, j = r).
DRRType::Pointer
ReadPlastimatchRaw(const std::string & file, unsigned int nu, unsigned int nv)
{
  auto image = DRRType::New();
  image->SetRegions(DRRType::SizeType{ { nu, nv } });
  image->Allocate();
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char *>(image->GetBufferPointer()), std::streamsize(nu) * nv * sizeof(float));
  EXPECT_TRUE(in.good()) << "cannot read " << file;
  return image;
}
} // namespace

// Fails under CI, skips elsewhere, when plastimatch is not installed.
#define LFDRR_REQUIRE_PLASTIMATCH()                                                                                    \
  if (lfdrr_test::FindProgram("plastimatch").empty())                                                                  \
  {                                                                                                                    \
    if (UnderCI())                                                                                                     \
    {                                                                                                                  \
      FAIL() << "plastimatch is not installed (apt-get install plastimatch)";                                          \
    }                                                                                                                  \
    GTEST_SKIP() << "plastimatch is not installed";                                                                    \
  }

TEST(RealData, AgreesWithPlastimatchExact)
{
  // plastimatch drr -i exact (an independent exact ray tracer) at the same geometry. Mapping:
  //   --sad/--sid as ours; -o the isocenter; --nrm (sin g, -cos g, 0) points from the isocenter to our source
  //   at gantry g; the default --vup (0,0,1) and image centre (N-1)/2 put its pixel centres on ours, with
  //   its columns along our u and rows along our v; -r and -z take "columns rows".
  //   Its HU conversion differs (0.022 (1 + HU/1000) above -800 HU, 0 below, then a factor 1/10), so the
  //   exact comparison feeds it the attenuation map 10 max(0, 0.02 (1 + HU/1000)) made by plastimatch adjust
  //   and turns its conversion off (-P none): then its output is our DRR.
  //   plastimatch ignores the direction matrix; this volume's is the identity.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_REQUIRE_PLASTIMATCH();
  const std::string dir = OutputDir();
  const std::string mu = dir + "/chest_mu10.mha";
  ASSERT_EQ(
    Quietly(
      { "plastimatch", "adjust", "--input", path, "--output", mu, "--pw-linear", "-inf,0,-1000,0,0,0.2,inf,0.0002" }),
    0);
  const auto ct = Read(path);
  const auto iso = itk::CTVolumeReader::Center(ct);
  char       isoText[128];
  std::snprintf(isoText, sizeof(isoText), "%.6f %.6f %.6f", iso[0], iso[1], iso[2]);
  for (double gantry : { 0.0, 30.0 })
  {
    const unsigned int nu = 256, nv = 200;
    auto               g = ProjectionGeometry::FromConventional(
      1000, 1500, gantry, iso, { { nu, nv } }, ProjectionGeometry::SpacingType(1.0));
    const double t = gantry * itk::Math::pi / 180.0;
    char         nrm[128];
    std::snprintf(nrm, sizeof(nrm), "%.12f %.12f 0", std::sin(t), -std::cos(t));
    const std::string prefix = dir + "/plastimatch_g" + std::to_string(int(gantry)) + "_";
    const std::string size = std::to_string(nu) + " " + std::to_string(nv);
    ASSERT_EQ(
      Quietly({ "plastimatch", "drr",  "-i",    "exact", "-P",    "none", "-t", "raw",   "-r", size,   "-z", size,
                "--sad",       "1000", "--sid", "1500",  "--nrm", nrm,    "-o", isoText, "-O", prefix, mu }),
      0);
    const auto   theirs = ReadPlastimatchRaw(prefix + "0000.raw", nu, nv);
    const auto   ours = Render(ct, g);
    double       peak;
    const double diff = MaxAbsDiff(ours, theirs, peak);
    const double ncc = NCC(ours.GetPointer(), theirs.GetPointer());
    std::cout << "gantry " << gantry << ": NCC(ours, plastimatch exact) = " << ncc
              << ", max |diff| / peak = " << diff / peak << std::endl;
    EXPECT_GE(ncc, 0.999);
    // plastimatch's exact tracer loses about one voxel of path per ray (see the uniform-volume test below),
    // about 1/126 of an AP ray here; everything else agrees.
    double sumOurs = 0, sumTheirs = 0;
    for (size_t k = 0; k < size_t(nu) * nv; ++k)
    {
      sumOurs += ours->GetBufferPointer()[k];
      sumTheirs += theirs->GetBufferPointer()[k];
    }
    EXPECT_NEAR(sumOurs / sumTheirs, 1.0, 0.015);
    EXPECT_LE(diff, 0.03 * peak);
  }
}

TEST(RealData, UniformVolumeOursIsExactPlastimatchLosesAVoxel)
{
  // The chest's grid filled with a constant: the central AP ray crosses all 126 voxels of 1.5 mm in y, so
  // its exact integral is 0.02 x 189 mm. plastimatch (-P none divides by 10) gives 187.5 mm: one voxel less.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_REQUIRE_PLASTIMATCH();
  const auto ct = Read(path);
  ct->FillBuffer(0.2f);
  const std::string uniform = OutputDir() + "/uniform_0p2.mha";
  itk::WriteImage(ct, uniform);
  const auto iso = itk::CTVolumeReader::Center(ct);
  auto       g =
    ProjectionGeometry::FromConventional(1000, 1500, 0, iso, { { 65, 65 } }, ProjectionGeometry::SpacingType(1.0));
  auto filter = FilterType::New();
  filter->SetInput(ct);
  filter->SetGeometry(g);
  filter->SetSumStoredValues(true);
  filter->Update();
  const double ours = filter->GetOutput()->GetPixel({ { 32, 32 } });
  EXPECT_NEAR(ours, 0.2 * 126 * 1.5, 1e-5 * ours);
  char isoText[128];
  std::snprintf(isoText, sizeof(isoText), "%.6f %.6f %.6f", iso[0], iso[1], iso[2]);
  const std::string prefix = OutputDir() + "/plastimatch_uniform_";
  ASSERT_EQ(
    Quietly({ "plastimatch", "drr",  "-i",    "exact", "-P",    "none",   "-t", "raw",   "-r", "65 65", "-z",   "65 65",
              "--sad",       "1000", "--sid", "1500",  "--nrm", "0 -1 0", "-o", isoText, "-O", prefix,  uniform }),
    0);
  const double theirs = 10.0 * ReadPlastimatchRaw(prefix + "0000.raw", 65, 65)->GetPixel({ { 32, 32 } });
  std::cout << "central ray: exact " << 0.2 * 189 << ", ours " << ours << ", plastimatch " << theirs << std::endl;
  EXPECT_NEAR(theirs, 0.2 * 125 * 1.5, 1e-3);
}

#include "itkLightFieldImageFilter.h"
#include "itkLightSlabImageFilter.h"

namespace
{
// A light slab over +/-5 mm, 5 degrees with focal x focal and image x image samples.
itk::LightSlab::Pointer
MakeSlab(const VolumeType * ct, const ProjectionGeometry & g, const std::array<PointType, 8> & corners,
         unsigned int focal, unsigned int image)
{
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(g, corners, { { 5, 5, 5, 5, 5, 5 } }, focal, focal, image, image);
  auto slabFilter = itk::LightSlabImageFilter<VolumeType>::New();
  slabFilter->SetInput(ct);
  slabFilter->SetSlabGeometry(slabGeometry);
  slabFilter->Update();
  return slabFilter->GetSlab();
}
} // namespace

TEST(RealData, LightFieldPSNRAtTheDefaultResolution)
{
  // The light-field DRR against the ray-cast DRR for seeded random poses inside the +/-5 mm, 5 degree range:
  // PSNR = 20 log10(max(ray cast) / RMSE) >= 40 dB (Russakoff et al. report a median above 43 dB).
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  const auto ct = Read(path);
  auto       g = ProjectionGeometry::FromConventional(
    1000, 1500, 0, itk::CTVolumeReader::Center(ct), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
  auto lf = itk::LightFieldImageFilter<DRRType>::New();
  lf->SetInput(MakeSlab(ct,
                        *g,
                        itk::ProjectionGeometry::ImageCorners(ct),
                        itk::LightSlabGeometry::DefaultFocalSize,
                        itk::LightSlabGeometry::DefaultImageSize));
  lf->SetGeometry(g);
  const auto poses = RandomPoses(42, 5, 5.0);
  for (int k = 0; k < 5; ++k)
  {
    ProjectionGeometry::PoseType pose = poses[k];
    const auto                   motion = g->MakePoseTransform(pose);
    lf->SetTransform(motion);
    lf->Update();
    const auto rc = Render(ct, g, motion);
    double     se = 0, peak = 0;
    const auto n2 = rc->GetBufferedRegion().GetNumberOfPixels();
    for (size_t p = 0; p < n2; ++p)
    {
      const double d = lf->GetOutput()->GetBufferPointer()[p] - rc->GetBufferPointer()[p];
      se += d * d;
      peak = std::max(peak, static_cast<double>(rc->GetBufferPointer()[p]));
    }
    const double psnr = 20.0 * std::log10(peak / std::sqrt(se / n2));
    std::cout << "pose " << k << ": PSNR " << psnr << " dB, rays outside " << lf->GetNumberOfRaysOutside() << std::endl;
    EXPECT_EQ(lf->GetNumberOfRaysOutside(), 0u);
    EXPECT_GE(psnr, 40.0);
  }
}

#include "itkRadiographRegistration.h"


TEST(RealData, RegistrationWithMutualInformationAndTheLightField)
{
  // Radiographs rendered by the exact ray caster at seeded poses within +/-4 mm, 4 degrees, and one on the
  // box's boundary; registered from the nominal pose with MI and a 16^2 x 256^2 light slab; 128^2 DRRs keep
  // this quick (the large runs are benchmarks). Then CC with the light field and MI with the ray caster once
  // each, and the refusals.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  const auto ct = Read(path);
  auto       g = SmallGeometry(ct);
  const auto slab = MakeSlab(ct, *g, itk::ProjectionGeometry::ImageCorners(ct), 16, 256);
  const auto poses = RandomPoses(7, 8, 4.0);
  for (int k = 0; k < 8; ++k)
  {
    ProjectionGeometry::PoseType exact = poses[k];
    if (k == 5)
    {
      exact[0] = 5.0; // a solution on the box's boundary
      exact[5] = -5.0;
    }
    const auto radiograph = Render(ct, g, g->MakePoseTransform(exact));
    auto       registration = itk::RadiographRegistration::New();
    registration->SetGeometry(g);
    registration->SetRadiograph(radiograph);
    if (k == 6)
    {
      auto settings = registration->GetSettings();
      settings.similarity = "cc";
      registration->SetSettings(settings);
    }
    if (k == 7)
    {
      registration->SetCT(ct); // the exact ray caster
    }
    else
    {
      registration->SetSlab(slab);
    }
    registration->Update();
    const auto & found = registration->GetPose();
    const double xi = itk::PoseErrorMeasures::TotalError(exact, found, { { 5, 5, 5, 5, 5, 5 } });
    std::cout << "pose " << k << ": xi " << xi << " %, " << registration->GetNumberOfEvaluations() << " DRRs, "
              << registration->GetSeconds() << " s; errors";
    for (int a = 0; a < 6; ++a)
    {
      std::cout << " " << exact[a] - found[a];
    }
    std::cout << std::endl;
    EXPECT_LT(xi, k == 7 ? 1.0 : 2.0);
  }
  auto bad = itk::RadiographRegistration::New();
  bad->SetGeometry(g);
  bad->SetSlab(slab);
  auto small = DRRType::New();
  small->SetRegions(DRRType::SizeType{ { 64, 64 } });
  small->Allocate();
  bad->SetRadiograph(small);
  EXPECT_THROW(bad->Update(), itk::ExceptionObject);
  bad->SetRadiograph(Render(ct, g));
  auto outside = bad->GetSettings();
  outside.initialPose = { { 0, 0, 0, 0, 6, 0 } };
  EXPECT_THROW(bad->SetSettings(outside), itk::ExceptionObject) << "an initial pose outside the range";
}

TEST(RealData, RegistrationOfAPlastimatchRadiograph)
{
  // The radiograph comes from an independent renderer, plastimatch drr -i exact with its own HU conversion:
  // a pose v of the CT is the inverse motion of its geometry (isocenter G^-1(c), normal and up vector R^T n,
  // R^T up). Registered with MI and the light field, which do not need the two renderers to agree in scale.
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  LFDRR_REQUIRE_PLASTIMATCH();
  const auto ct = Read(path);
  auto       g = SmallGeometry(ct);
  const auto slab = MakeSlab(ct, *g, itk::ProjectionGeometry::ImageCorners(ct), 16, 256);

  const ProjectionGeometry::PoseType exact{ { 2.5, -1.0, -3.0, 2.0, -3.0, 1.5 } };
  const auto                         inverse = g->MakePoseTransform(exact)->GetInverseTransform();
  const auto                         iso = inverse->TransformPoint(g->GetIsocenter());
  const auto                         nrm = inverse->TransformVector(g->GetSourcePoint() - g->GetIsocenter()) / 1000.0;
  const auto                         up = inverse->TransformVector(-g->GetDetectorV());
  char                               isoText[128], nrmText[128], upText[128];
  std::snprintf(isoText, sizeof(isoText), "%.6f %.6f %.6f", iso[0], iso[1], iso[2]);
  std::snprintf(nrmText, sizeof(nrmText), "%.9f %.9f %.9f", nrm[0], nrm[1], nrm[2]);
  std::snprintf(upText, sizeof(upText), "%.9f %.9f %.9f", up[0], up[1], up[2]);
  const std::string prefix = OutputDir() + "/plastimatch_pose_";
  ASSERT_EQ(Quietly({ "plastimatch", "drr",     "-i",    "exact", "-t",    "raw",  "-r", "128 128",
                      "-z",          "256 256", "--sad", "1000",  "--sid", "1500", "-o", isoText,
                      "--nrm",       nrmText,   "--vup", upText,  "-O",    prefix, path }),
            0);
  const auto radiograph = ReadPlastimatchRaw(prefix + "0000.raw", 128, 128);
  // Sanity: plastimatch's image is ours at that pose.
  EXPECT_GT(NCC(radiograph.GetPointer(), Render(ct, g, g->MakePoseTransform(exact)).GetPointer()), 0.99);
  auto registration = itk::RadiographRegistration::New();
  registration->SetSlab(slab);
  registration->SetGeometry(g);
  registration->SetRadiograph(radiograph);
  registration->Update();
  const auto & found = registration->GetPose();
  const double xi = itk::PoseErrorMeasures::TotalError(exact, found, { { 5, 5, 5, 5, 5, 5 } });
  std::cout << "plastimatch radiograph: xi " << xi << " %, errors";
  for (int a = 0; a < 6; ++a)
  {
    std::cout << " " << exact[a] - found[a];
  }
  std::cout << std::endl;
  // plastimatch's HU conversion and its one-voxel shortfall per ray change the image's scale along the beam,
  // which costs about half a millimetre of depth (ty, the magnification); every other axis stays within
  // 0.2 mm or 0.2 degrees. Success in the paper's sense is xi < 10 %.
  EXPECT_LT(xi, 5.0);
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_LT(std::abs(exact[a] - found[a]), a == 1 ? 1.0 : 0.2) << "axis " << a;
  }
}

TEST(RealData, RayCastCorrectionOfTheLightField)
{
  // The coarse head CT (3.2 mm voxels), where the light field's interpolation biases the depth. First the
  // metric: with the correction RC(x) - LF(x) made at x, the light-field cost at x is the exact ray-cast cost
  // (to float rounding). Then registrations from seeded poses within +/-4 mm, 4 degrees with the slab and the
  // CT: every xi stays below 1.5 %, and the worst one drops (2026-12-14: 1.29 % without the correction,
  // 0.82 % with it; the others are at the exact ray caster's own level for MI on this CT, 0.4-0.8 %).
  LFDRR_REQUIRE_DATA(path, "head_ct_headsq.mha");
  const auto ct = Read(path);
  auto       g = SmallGeometry(ct);
  const auto slab = MakeSlab(ct, *g, itk::ProjectionGeometry::ImageCorners(ct), 16, 256);

  using MetricType = itk::DRRImageToImageMetric<VolumeType, VolumeType>;
  using TransformType = itk::RadiographRegistration::TransformType;
  const ProjectionGeometry::PoseType pose{ { 1.0, -2.0, 0.5, -1.5, 2.0, 1.0 } };
  const auto                         parameters = g->MakeRegistrationParameters(pose);
  const auto                         radiograph = Render(ct, g, g->MakePoseTransform({ { 0, 1, 0, 0, 0, 0 } }));
  auto                               fixed = VolumeType::New();
  fixed->SetRegions(VolumeType::SizeType{ { 128, 128, 1 } });
  fixed->Allocate();
  std::copy(radiograph->GetBufferPointer(), radiograph->GetBufferPointer() + 128 * 128, fixed->GetBufferPointer());
  auto value = [&](auto interpolator, const DRRType * correction) {
    auto transform = TransformType::New();
    transform->SetComputeZYX(true);
    transform->SetCenter(g->GetIsocenter());
    transform->SetParameters(parameters);
    auto metric = MetricType::New();
    metric->SetGeometry(g);
    metric->SetFixedImage(fixed);
    metric->SetMovingImage(ct);
    metric->SetTransform(transform);
    interpolator->SetFocalPoint(g->GetSourcePoint());
    metric->SetInterpolator(interpolator);
    metric->SetCorrection(correction);
    metric->Initialize();
    const double v = metric->GetValue(parameters);
    auto         drr = DRRType::New();
    drr->Graft(const_cast<DRRType *>(metric->GetLastDRR()));
    return std::make_pair(v, drr);
  };
  auto lfInterpolator = [&] {
    auto lf = itk::LightFieldInterpolateImageFunction<VolumeType, double>::New();
    lf->SetSlab(slab);
    return lf;
  };
  auto rayCaster = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>::New();
  rayCaster->SetConvertHUToAttenuation(true); // as the slab's samples
  const auto exact = value(rayCaster, nullptr);
  const auto field = value(lfInterpolator(), nullptr);
  auto       correction = DRRType::New();
  correction->CopyInformation(exact.second);
  correction->SetRegions(exact.second->GetBufferedRegion());
  correction->Allocate();
  for (std::size_t k = 0; k < 128 * 128; ++k)
  {
    correction->GetBufferPointer()[k] = exact.second->GetBufferPointer()[k] - field.second->GetBufferPointer()[k];
  }
  const auto corrected = value(lfInterpolator(), correction);
  std::cout << "MI at the pose: ray cast " << exact.first << ", light field " << field.first << ", corrected "
            << corrected.first << std::endl;
  EXPECT_GT(std::abs(field.first - exact.first), 1e-4);
  EXPECT_NEAR(corrected.first, exact.first, 1e-6);
  auto wrong = DRRType::New();
  wrong->SetRegions(DRRType::SizeType{ { 64, 128 } });
  wrong->Allocate();
  EXPECT_THROW(MetricType::New()->SetCorrection(wrong), itk::ExceptionObject); // no geometry yet
  auto sized = MetricType::New();
  sized->SetGeometry(g);
  EXPECT_THROW(sized->SetCorrection(wrong), itk::ExceptionObject);

  double     worst[2] = { 0.0, 0.0 };
  const auto poses = RandomPoses(11, 4, 4.0);
  for (int k = 0; k < 4; ++k)
  {
    ProjectionGeometry::PoseType truth = poses[k];
    const auto                   image = Render(ct, g, g->MakePoseTransform(truth));
    double                       xi[2];
    for (int corrected = 0; corrected < 2; ++corrected)
    {
      auto registration = itk::RadiographRegistration::New();
      registration->SetGeometry(g);
      registration->SetRadiograph(image);
      registration->SetSlab(slab);
      registration->SetCT(ct);
      auto settings = registration->GetSettings();
      settings.numberOfCorrections = corrected ? 4 : 0;
      registration->SetSettings(settings);
      registration->Update();
      xi[corrected] = itk::PoseErrorMeasures::TotalError(truth, registration->GetPose(), { { 5, 5, 5, 5, 5, 5 } });
      EXPECT_EQ(registration->GetNumberOfCorrectionRounds() > 0, corrected == 1);
      EXPECT_LE(registration->GetNumberOfCorrectionRounds(), 4u);
    }
    std::cout << "pose " << k << ": xi " << xi[0] << " % with the light field alone, " << xi[1]
              << " % with the ray-cast correction" << std::endl;
    EXPECT_LT(xi[1], 1.5);
    worst[0] = std::max(worst[0], xi[0]);
    worst[1] = std::max(worst[1], xi[1]);
  }
  EXPECT_LT(worst[1], worst[0]);
}
