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
// The detector simulator (lfdrrDetectorSimulator.h) on synthetic line integrals, against what each effect must
// give analytically or statistically; no real data, no plastimatch.
#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "itkImageFileReader.h"

#include <cstring>
#include <filesystem>
#include <numeric>

namespace
{
using itk::ProjectionGeometry;
using lfdrr::DetectorImageType;
using lfdrr::DetectorModel;

ProjectionGeometry::Pointer
Geometry(unsigned int n, double gantry = 0.0)
{
  return ProjectionGeometry::FromConventional(
    1000, 1500, gantry, ProjectionGeometry::PointType(0.0), { { n, n } }, ProjectionGeometry::SpacingType(1.0));
}

DetectorImageType::Pointer
Constant(const ProjectionGeometry & g, float p)
{
  auto image = DetectorImageType::New();
  g.SetDetectorGridOf(image.GetPointer());
  image->SetRegions(image->GetLargestPossibleRegion());
  image->Allocate();
  image->FillBuffer(p);
  return image;
}

// Only the effect under test: no couch, scatter, blur, beam hardening or noise.
DetectorModel
Bare()
{
  DetectorModel m;
  m.scatterToPrimary = 0.0;
  m.blurPixels = 0.0;
  m.beamHardening = 0.0;
  m.couch = false;
  m.collimatorFraction = 0.0;
  m.noise = false;
  return m;
}
} // namespace

TEST(DetectorSimulator, OpenFieldMeanIsI0TimesTransmissionTimesOnePlusSPRAndVarianceIsTheMean)
{
  // Constant p = 2 with the default model less the couch: the mean over the open field is
  // i0 exp(-(p - b p^2)) (1 + SPR) by the scatter's scaling; the detector blur moves about 0.3 % of it into the
  // collimated bands (a sixth of the edge rows' counts), hence 1 %. Noise: (c - E)^2 / E averages 1 (Poisson),
  // within 3 % for ~51 000 pixels (the estimate's standard deviation is 0.6 %).
  const auto    g = Geometry(256);
  DetectorModel model;
  model.couch = false;
  const double p = 2.0;
  const auto   line = Constant(*g, p);
  const auto   expected = lfdrr::ExpectedCounts(line, *g, model);
  const auto   counts = lfdrr::SimulateDetector(line, *g, model, 1234);
  double       sumE = 0, sumC = 0, chi = 0;
  std::size_t  open = 0;
  for (unsigned int j = 0; j < 256; ++j)
  {
    for (unsigned int i = 0; i < 256; ++i)
    {
      if (lfdrr::IsCollimated(i, j, 256, 256, model.collimatorFraction))
      {
        continue;
      }
      const std::size_t k = i + 256 * j;
      const double      c = counts->GetBufferPointer()[k];
      ++open;
      sumE += expected[k];
      sumC += c;
      chi += (c - expected[k]) * (c - expected[k]) / expected[k];
    }
  }
  const double analytic = model.i0 * std::exp(-(p - model.beamHardening * p * p)) * (1.0 + model.scatterToPrimary);
  std::cout << "open field: " << open << " pixels, mean " << sumC / open << " counts (expected " << sumE / open
            << ", analytic " << analytic << "), variance / mean " << chi / open << std::endl;
  EXPECT_EQ(open, 226u * 226u);
  EXPECT_NEAR(sumE / open / analytic, 1.0, 0.01);
  EXPECT_NEAR(sumC / open / analytic, 1.0, 0.01);
  EXPECT_NEAR(chi / open, 1.0, 0.03);
}

TEST(DetectorSimulator, CollimatedBandsTransmitTheirFraction)
{
  // round(0.06 x 256) = 15 pixels on each side. Primary only: the bands hold 2 % of the open field's counts
  // (Poisson: ~14 500 band pixels at ~29 counts, relative error ~0.2 %; 2 % tolerance).
  const auto    g = Geometry(256);
  DetectorModel model = Bare();
  model.collimatorFraction = 0.06;
  model.noise = true;
  EXPECT_EQ(lfdrr::CollimatorBand(256, 0.06), 15u);
  const auto   counts = lfdrr::SimulateDetector(Constant(*g, 1.0f), *g, model, 7);
  const auto * c = counts->GetBufferPointer();
  double       band = 0, open = 0;
  std::size_t  nBand = 0, nOpen = 0;
  for (unsigned int j = 0; j < 256; ++j)
  {
    for (unsigned int i = 0; i < 256; ++i)
    {
      const bool collimated = i < 15 || i >= 241 || j < 15 || j >= 241;
      EXPECT_EQ(collimated, lfdrr::IsCollimated(i, j, 256, 256, 0.06));
      (collimated ? band : open) += c[i + 256 * j];
      ++(collimated ? nBand : nOpen);
    }
  }
  const double primary = model.i0 * std::exp(-1.0);
  std::cout << "open " << open / nOpen << ", band " << band / nBand << " counts: transmission "
            << (band / nBand) / (open / nOpen) << std::endl;
  EXPECT_NEAR(open / nOpen / primary, 1.0, 0.005);
  EXPECT_NEAR((band / nBand) / (open / nOpen), model.collimatorTransmission, 0.02 * model.collimatorTransmission);

  // With scatter: scatter comes from the collimated primary, so a band pixel gets more than the leaves'
  // transmission but less than the open field's scatter, and less at a corner than in the middle of a side.
  model.noise = false;
  model.scatterToPrimary = 0.25;
  const auto   e = lfdrr::ExpectedCounts(Constant(*g, 1.0f), *g, model);
  const double side = e[7 + 256 * 128], corner = e[7 + 256 * 7], centre = e[128 + 256 * 128];
  std::cout << "with scatter: centre " << centre << ", band at a side " << side << ", corner " << corner << std::endl;
  EXPECT_GT(side, model.collimatorTransmission * primary);
  EXPECT_LT(side, model.collimatorTransmission * primary + 0.25 * primary);
  EXPECT_LT(corner, side);
  EXPECT_GT(centre, primary * 1.2);
}

TEST(DetectorSimulator, CouchAddsItsAnalyticChord)
{
  // AP (source anterior at y = -1000, detector at y = +500): the couch, 12 mm from y = 100, is crossed by every
  // ray over 12 / cos(angle to the y axis) mm, so -ln(E / i0) = mu 12 |D - S| / 1500 at every pixel.
  const auto    g = Geometry(65);
  DetectorModel model = Bare();
  model.couch = true;
  model.couchTop = 100.0;
  const auto e = lfdrr::ExpectedCounts(Constant(*g, 0.0f), *g, model);
  double     largest = 0;
  for (unsigned int j = 0; j < 65; j += 8)
  {
    for (unsigned int i = 0; i < 65; i += 8)
    {
      const auto   d = g->GetPixelCenter(i, j) - g->GetSourcePoint();
      const double analytic = model.couchAttenuation * 12.0 * d.GetNorm() / d[1];
      EXPECT_NEAR(-std::log(e[i + 65 * j] / model.i0), analytic, 1e-9) << "pixel " << i << ", " << j;
      largest = std::max(largest, analytic);
    }
  }
  EXPECT_GT(largest, model.couchAttenuation * 12.0 * 1.0004); // the corners (1.00046) are oblique enough to tell
  // Lateral (gantry 90: source at x = +1000, rays along -x near the centre): the central ray runs inside the
  // couch (top at y = -6) across its whole width, 520 mm: p = 2.6. The couch is in the room frame: its chord
  // depends on the geometry only.
  const auto lateral = Geometry(65, 90.0);
  model.couchTop = -6.0;
  const auto el = lfdrr::ExpectedCounts(Constant(*lateral, 0.0f), *lateral, model);
  EXPECT_NEAR(-std::log(el[32 + 65 * 32] / model.i0), model.couchAttenuation * model.couchWidth, 1e-9);
  // The first column's ray (towards y = -32 mm at the detector) is anterior of the couch (y < -6) wherever x is
  // within the couch's width: it misses it.
  EXPECT_DOUBLE_EQ(el[0 + 65 * 32], model.i0);
  // Unset position with the couch on: refused.
  model.couchTop = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lfdrr::ExpectedCounts(Constant(*g, 0.0f), *g, model), itk::ExceptionObject);
}

TEST(DetectorSimulator, BeamHardeningIsTheQuadratic)
{
  EXPECT_NEAR(lfdrr::BeamHardened(3.0, 0.01), 2.91, 1e-12); // 3 % at p = 3
  EXPECT_NEAR(lfdrr::BeamHardened(0.0, 0.01), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(lfdrr::BeamHardened(80.0, 0.01), 25.0); // held at 1/(4b) beyond 1/(2b)
  EXPECT_DOUBLE_EQ(lfdrr::BeamHardened(3.0, 0.0), 3.0);
  const auto    g = Geometry(16);
  DetectorModel model = Bare();
  model.beamHardening = 0.01;
  const auto e = lfdrr::ExpectedCounts(Constant(*g, 3.0f), *g, model);
  EXPECT_NEAR(e[5], model.i0 * std::exp(-2.91), 1e-9 * model.i0);
}

TEST(DetectorSimulator, SameSeedSameImageAnotherSeedAnother)
{
  const auto    g = Geometry(128);
  DetectorModel model;
  model.couchTop = 150.0;
  const auto   line = Constant(*g, 1.5f);
  const auto   a = lfdrr::SimulateDetector(line, *g, model, 42);
  const auto   b = lfdrr::SimulateDetector(line, *g, model, 42);
  const auto   c = lfdrr::SimulateDetector(line, *g, model, 43);
  const size_t n = 128 * 128;
  EXPECT_EQ(std::memcmp(a->GetBufferPointer(), b->GetBufferPointer(), n * sizeof(float)), 0);
  std::size_t differ = 0;
  for (size_t k = 0; k < n; ++k)
  {
    differ += a->GetBufferPointer()[k] != c->GetBufferPointer()[k];
  }
  // Counts of ~1100 have a standard deviation of 33: two draws agree on ~1 % of the open pixels.
  EXPECT_GT(differ, n * 9 / 10);
  // The output lies on the input's grid.
  EXPECT_EQ(a->GetSpacing(), line->GetSpacing());
  EXPECT_EQ(a->GetOrigin(), line->GetOrigin());
  EXPECT_EQ(a->GetBufferedRegion(), line->GetBufferedRegion());
  // A line-integral image off the detector grid is refused.
  EXPECT_THROW(lfdrr::SimulateDetector(Constant(*Geometry(64), 1.0f), *g, model, 1), itk::ExceptionObject);
}

TEST(DetectorSimulator, BlurConservesTheTotal)
{
  // Random values on 37 x 23 pixels: the detector's blur (0.6 px) and a kernel wider than the image (30 px)
  // keep the sum to rounding (1e-12 relative); in the middle, a point becomes the kernel's outer product.
  std::mt19937_64                        rng(5);
  std::uniform_real_distribution<double> unit(0.0, 100.0);
  std::vector<double>                    image(37 * 23);
  for (auto & v : image)
  {
    v = unit(rng);
  }
  const double total = std::accumulate(image.begin(), image.end(), 0.0);
  for (const double sigma : { 0.6, 30.0 })
  {
    auto blurred = image;
    lfdrr::BlurConservingTotal(blurred, 37, 23, sigma, sigma);
    EXPECT_NEAR(std::accumulate(blurred.begin(), blurred.end(), 0.0) / total, 1.0, 1e-12) << "sigma " << sigma;
    double change = 0;
    for (std::size_t k = 0; k < image.size(); ++k)
    {
      change = std::max(change, std::abs(blurred[k] - image[k]));
    }
    EXPECT_GT(change, 1.0) << "sigma " << sigma;
  }
  auto same = image;
  lfdrr::BlurConservingTotal(same, 37, 23, 0.0, 0.0);
  EXPECT_EQ(same, image);
  std::vector<double> point(37 * 23, 0.0);
  point[18 + 37 * 11] = 1.0;
  lfdrr::BlurConservingTotal(point, 37, 23, 0.6, 0.6);
  const auto kernel = lfdrr::GaussianKernel(0.6);
  const int  r = static_cast<int>(kernel.size() / 2);
  EXPECT_EQ(r, 3);
  EXPECT_NEAR(point[18 + 37 * 11], kernel[r] * kernel[r], 1e-15);
  EXPECT_NEAR(point[19 + 37 * 12], kernel[r + 1] * kernel[r + 1], 1e-15);
  EXPECT_NEAR(point[18 + 37 * 13], kernel[r] * kernel[r + 2], 1e-15);
}

TEST(DetectorSimulator, IdentityDirectionCopyKeepsEveryVoxelInPlace)
{
  // A CT with direction diag(-1, -1, 1), as the abdomen volume: its copy for plastimatch has the identity
  // direction and holds at every voxel's physical point the value the CT has there (no interpolation).
  using lfdrr_test::VolumeType;
  VolumeType::DirectionType flipped;
  flipped.SetIdentity();
  flipped[0][0] = -1;
  flipped[1][1] = -1;
  VolumeType::SpacingType spacing;
  spacing[0] = 1.5;
  spacing[1] = 2.0;
  spacing[2] = 3.0;
  VolumeType::PointType origin;
  origin[0] = 20;
  origin[1] = 30;
  origin[2] = -5;
  auto ct = lfdrr_test::MakeVolume({ { 7, 5, 4 } }, spacing, origin, flipped);
  for (std::size_t k = 0; k < 7 * 5 * 4; ++k)
  {
    ct->GetBufferPointer()[k] = static_cast<float>(k);
  }
  const std::string folder = itk::PlastimatchProjector::MakeWorkFolder();
  const std::string path = lfdrr::IdentityDirectionCopy("flipped.mha", ct, folder);
  EXPECT_EQ(path, folder + "/ct_identity_direction.mha");
  const auto copy = itk::ReadImage<VolumeType>(path);
  EXPECT_TRUE(copy->GetDirection().GetVnlMatrix().is_identity());
  EXPECT_EQ(copy->GetSpacing(), spacing);
  itk::ImageRegionConstIteratorWithIndex<VolumeType> it(ct, ct->GetLargestPossibleRegion());
  std::size_t                                        checked = 0;
  for (; !it.IsAtEnd(); ++it)
  {
    VolumeType::PointType point;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), point);
    VolumeType::IndexType index;
    ASSERT_TRUE(copy->TransformPhysicalPointToIndex(point, index));
    EXPECT_EQ(copy->GetPixel(index), it.Get());
    ++checked;
  }
  EXPECT_EQ(checked, 140u);
  // The identity needs no copy; an oblique direction cannot be copied exactly.
  ct->SetDirection(VolumeType::DirectionType::GetIdentity());
  EXPECT_EQ(lfdrr::IdentityDirectionCopy("plain.mha", ct, folder), "plain.mha");
  VolumeType::DirectionType oblique;
  oblique.SetIdentity();
  oblique[0][0] = oblique[1][1] = std::sqrt(0.5);
  oblique[0][1] = -std::sqrt(0.5);
  oblique[1][0] = std::sqrt(0.5);
  ct->SetDirection(oblique);
  EXPECT_THROW(lfdrr::IdentityDirectionCopy("oblique.mha", ct, folder), itk::ExceptionObject);
  itk::PlastimatchProjector::RemoveWorkFolder(folder);
}

namespace
{
// A CT of 64^3 voxels of 2.5 mm, voxel centres from -80 to 77.5 mm on each axis, of -1000 HU, with a 10 mm cube
// of 1000 HU about `cube` (voxel centres within 5 mm of it, per axis) and a posterior "spine" box.
lfdrr::CTImageType::Pointer
BreathingTestCT(const std::array<double, 3> & cube)
{
  auto                            ct = lfdrr::CTImageType::New();
  lfdrr::CTImageType::SizeType    size = { { 64, 64, 64 } };
  lfdrr::CTImageType::PointType   origin;
  lfdrr::CTImageType::SpacingType spacing(2.5);
  origin.Fill(-80.0);
  ct->SetRegions(lfdrr::CTImageType::RegionType(size));
  ct->SetOrigin(origin);
  ct->SetSpacing(spacing);
  ct->Allocate();
  itk::ImageRegionIteratorWithIndex<lfdrr::CTImageType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    lfdrr::CTImageType::PointType p;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const bool inCube =
      std::abs(p[0] - cube[0]) <= 5.0 && std::abs(p[1] - cube[1]) <= 5.0 && std::abs(p[2] - cube[2]) <= 5.0;
    // The "spine": bone at the posterior side, inside the rigid box below.
    const bool inSpine = std::abs(p[0]) <= 10.0 && p[1] >= 55.0 && p[1] <= 70.0;
    it.Set(inCube || inSpine ? 1000.0f : -1000.0f);
  }
  return ct;
}

lfdrr::BreathingDeformation
TestBreathing(std::uint64_t seed, double modulation)
{
  lfdrr::BreathingDeformation d;
  d.rigidBox = { { -15.0, 50.0, -100.0, 15.0, 100.0, 100.0 } };
  d.modulation = modulation;
  d.seed = seed;
  return d;
}

// The centroid (mm) of the voxels above 0 HU with |p - near| < 12 mm per axis.
std::array<double, 3>
Centroid(const lfdrr::CTImageType * ct, const std::array<double, 3> & near)
{
  std::array<double, 3>                                      sum{ { 0, 0, 0 } };
  double                                                     weight = 0.0;
  itk::ImageRegionConstIteratorWithIndex<lfdrr::CTImageType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    lfdrr::CTImageType::PointType p;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double v = it.Get() + 1000.0; // 0 in air, 2000 in the cube
    if (std::abs(p[0] - near[0]) < 12.0 && std::abs(p[1] - near[1]) < 12.0 && std::abs(p[2] - near[2]) < 12.0)
    {
      for (unsigned int i = 0; i < 3; ++i)
      {
        sum[i] += v * p[i];
      }
      weight += v;
    }
  }
  return { { sum[0] / weight, sum[1] / weight, sum[2] / weight } };
}
} // namespace

TEST(DetectorSimulator, BreathingMotionIsZeroInTheRigidBoxAndReachesItsMaximaAtTheFaces)
{
  // Without the seeded wave (modulation 0) the motion is the formula's exactly: (0, -6, -12) mm at the
  // anterior-inferior corner (y = -80, z = -80: a = b = 1, far from the box), none at the posterior-superior
  // corner (a = b = 0); never more than 6 mm anterior or 12 mm inferior; nothing along x; exactly 0 at every voxel
  // centre inside the rigid box, and below 1e-3 mm within 1 mm of it (S(t) ~ 3 t^2). With the wave (0.15), every
  // value lies between 0.85 and 1 times the wave-free one.
  const auto ct = BreathingTestCT({ { 0, 0, 0 } });
  const auto bounds = lfdrr::VoxelCentreBounds(ct);
  EXPECT_EQ(bounds[0], -80.0);
  EXPECT_EQ(bounds[5], 77.5);
  const lfdrr::BreathingMotion plain(TestBreathing(7, 0.0), bounds), waved(TestBreathing(7, 0.15), bounds);
  const double                 corner[3] = { -80.0, -80.0, -80.0 }, far[3] = { -80.0, 77.5, 77.5 };
  const auto                   u = plain.Displacement(corner);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_DOUBLE_EQ(u[1], -6.0);
  EXPECT_DOUBLE_EQ(u[2], -12.0);
  const auto none = plain.Displacement(far);
  EXPECT_EQ(none[1], 0.0);
  EXPECT_EQ(none[2], 0.0);
  double                                                     largest[3] = { 0, 0, 0 };
  unsigned                                                   inside = 0;
  itk::ImageRegionConstIteratorWithIndex<lfdrr::CTImageType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    lfdrr::CTImageType::PointType p;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const auto a = plain.Displacement(p.GetDataPointer());
    const auto b = waved.Displacement(p.GetDataPointer());
    for (unsigned int i = 0; i < 3; ++i)
    {
      largest[i] = std::max(largest[i], std::abs(a[i]));
      EXPECT_LE(std::abs(b[i]), std::abs(a[i]) + 1e-12);
      EXPECT_GE(std::abs(b[i]), 0.85 * std::abs(a[i]) - 1e-12);
    }
    const double d = plain.DistanceToRigidBox(p.GetDataPointer());
    if (d == 0.0)
    {
      ++inside;
      ASSERT_EQ(a[1], 0.0) << p;
      ASSERT_EQ(a[2], 0.0) << p;
      ASSERT_EQ(b[2], 0.0) << p;
    }
    else if (d < 1.0)
    {
      EXPECT_LT(std::abs(a[2]), 1e-2) << p;
    }
  }
  EXPECT_GT(inside, 1000u);
  EXPECT_EQ(largest[0], 0.0);
  EXPECT_DOUBLE_EQ(largest[1], 6.0);
  EXPECT_DOUBLE_EQ(largest[2], 12.0);
}

TEST(DetectorSimulator, BreathingWaveIsSeeded)
{
  // The same seed gives the same motion at every point; another seed another (the wave's direction, wavelength
  // and phase), by more than 0.1 mm somewhere.
  const auto                   bounds = lfdrr::VoxelCentreBounds(BreathingTestCT({ { 0, 0, 0 } }));
  const lfdrr::BreathingMotion a(TestBreathing(11, 0.15), bounds), b(TestBreathing(11, 0.15), bounds),
    c(TestBreathing(12, 0.15), bounds);
  double                                 differs = 0.0;
  std::mt19937                           random(3);
  std::uniform_real_distribution<double> coordinate(-80.0, 77.5);
  for (int k = 0; k < 2000; ++k)
  {
    const double p[3] = { coordinate(random), coordinate(random), coordinate(random) };
    const auto   ua = a.Displacement(p), ub = b.Displacement(p), uc = c.Displacement(p);
    for (unsigned int i = 0; i < 3; ++i)
    {
      ASSERT_EQ(ua[i], ub[i]);
      differs = std::max(differs, std::abs(ua[i] - uc[i]));
    }
  }
  EXPECT_GT(differs, 0.1);
}

TEST(DetectorSimulator, BreathingCTMovesTheAnatomyAndLeavesTheRigidBoxAsItWas)
{
  // ITK's WarpImageFilter with the field D = -u: a 10 mm cube at the centre (a = b = 0.5, far from the box) moves
  // by u there, (0, -3, -6) mm without the wave: its centroid to 0.15 mm (to first order; the motion's gradient,
  // 0.06-0.11 /mm there, makes the second-order shift about u . grad u ~ 0.6 mm, so the expected place is the
  // fixed point q = c + u(q), found by iteration). Every voxel inside the rigid box keeps its value exactly.
  const std::array<double, 3>  centre{ { 0, 0, 0 } };
  const auto                   ct = BreathingTestCT(centre);
  const auto                   d = TestBreathing(5, 0.0);
  const auto                   warped = lfdrr::BreathingCT(ct, d);
  const lfdrr::BreathingMotion motion(d, lfdrr::VoxelCentreBounds(ct));
  double                       q[3] = { centre[0], centre[1], centre[2] };
  for (int k = 0; k < 50; ++k)
  {
    const auto u = motion.Displacement(q);
    for (unsigned int i = 0; i < 3; ++i)
    {
      q[i] = centre[i] + u[i];
    }
  }
  const auto moved = Centroid(warped, { { q[0], q[1], q[2] } });
  const auto before = Centroid(ct, centre);
  std::cout << "cube centroid " << before[0] << " " << before[1] << " " << before[2] << " -> " << moved[0] << " "
            << moved[1] << " " << moved[2] << "; fixed point " << q[0] << " " << q[1] << " " << q[2] << std::endl;
  for (unsigned int i = 0; i < 3; ++i)
  {
    EXPECT_NEAR(moved[i], q[i], 0.15) << i;
  }
  EXPECT_NEAR(moved[1] - before[1], -3.0, 0.7);
  EXPECT_NEAR(moved[2] - before[2], -6.0, 0.7);
  unsigned int                                               inside = 0;
  itk::ImageRegionConstIteratorWithIndex<lfdrr::CTImageType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    lfdrr::CTImageType::PointType p;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    if (motion.DistanceToRigidBox(p.GetDataPointer()) == 0.0)
    {
      ++inside;
      ASSERT_EQ(warped->GetPixel(it.GetIndex()), it.Get()) << p;
    }
  }
  EXPECT_GT(inside, 1000u);
}
