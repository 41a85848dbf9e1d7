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
// Analytic oracles for the Siddon-Jacobs ray caster: voxelised boxes and ellipsoids of known attenuation,
// whose exact chord lengths come from the slab method in the box's own frame (an independent computation).
// Tolerance: 1e-4 relative (values are ~1e-2 to 1; float weights and double sums give ~1e-7).
#include "itkExactRayCastInterpolateImageFunction.h"
#include "itkImageRegionIterator.h"
#include "itkRayCastInterpolateImageFunction.h"
#include "itkResampleImageFilter.h"
#include "itkEuler3DTransform.h"
#include "itkVersorRigid3DTransform.h"
#include "lfdrrTestUtilities.h"

#include <random>
#include <vector>

using namespace lfdrr_test;

namespace
{
using InterpolatorType = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>;
constexpr double kRelTol = 1e-4;
constexpr float  kMu = 0.02f;

VolumeType::DirectionType
RotationDirection(double ax, double ay, double az, bool flip)
{
  auto t = itk::Euler3DTransform<double>::New();
  t->SetRotation(ax, ay, az);
  VolumeType::DirectionType d = t->GetMatrix();
  if (flip)
  {
    for (int r = 0; r < 3; ++r)
    {
      d[r][0] = -d[r][0];
      d[r][1] = -d[r][1];
    }
  }
  return d;
}

struct BoxCase
{
  VolumeType::Pointer image;
  int                 lo[3]{ 4, 5, 3 };
  int                 hi[3]{ 15, 19, 12 };
};

BoxCase
MakeBoxCase(const VolumeType::SpacingType & spacing, const VolumeType::DirectionType & direction)
{
  BoxCase               c;
  VolumeType::SizeType  size = { { 20, 24, 16 } };
  VolumeType::PointType origin;
  origin[0] = -12.5;
  origin[1] = 7.0;
  origin[2] = -3.0;
  c.image = MakeVolume(size, spacing, origin, direction);
  FillBox(c.image, c.lo, c.hi, kMu);
  return c;
}

InterpolatorType::Pointer
MakeInterpolator(const VolumeType * image)
{
  auto interp = InterpolatorType::New();
  interp->SetInputImage(image);
  return interp;
}

// Centre and radius of the volume's bounding sphere.
void
Bounds(const VolumeType * image, PointType & centre, double & radius)
{
  const auto &                    size = image->GetLargestPossibleRegion().GetSize();
  itk::ContinuousIndex<double, 3> mid;
  for (int d = 0; d < 3; ++d)
  {
    mid[d] = 0.5 * (size[d] - 1.0);
  }
  image->TransformContinuousIndexToPhysicalPoint(mid, centre);
  radius = 0.0;
  for (int d = 0; d < 3; ++d)
  {
    radius += (size[d] * image->GetSpacing()[d]) * (size[d] * image->GetSpacing()[d]);
  }
  radius = 0.5 * std::sqrt(radius);
}

void
ExpectRelNear(double actual, double expected, double scale, const std::string & what)
{
  EXPECT_NEAR(actual, expected, kRelTol * std::max(std::abs(expected), scale)) << what;
}

// The world point at continuous index (i, j, k).
PointType
AtIndex(const VolumeType * image, double i, double j, double k)
{
  itk::ContinuousIndex<double, 3> ci;
  ci[0] = i;
  ci[1] = j;
  ci[2] = k;
  PointType p;
  image->TransformContinuousIndexToPhysicalPoint(ci, p);
  return p;
}

// What the octant checks share: the interpolator, the volume's bounding sphere and seeded draws.
struct OctantDraws
{
  OctantDraws(const BoxCase & c, unsigned int seed)
    : interp(MakeInterpolator(c.image))
    , rng(seed)
  {
    Bounds(c.image, centre, radius);
  }
  InterpolatorType::Pointer              interp;
  PointType                              centre;
  double                                 radius{ 0.0 };
  std::mt19937                           rng;
  std::uniform_real_distribution<double> unit{ -1.0, 1.0 };
  std::uniform_real_distribution<double> jitter{ 0.3, 1.0 };
};

// Random rays from a source in every octant around the volume to points inside it; returns how many hit.
int
CheckOctantRays(const BoxCase & c, unsigned int seed)
{
  OctantDraws draws(c, seed);
  int         hits = 0;
  for (int octant = 0; octant < 8; ++octant)
  {
    for (int k = 0; k < 150; ++k)
    {
      PointType s, p;
      for (int d = 0; d < 3; ++d)
      {
        const double sign = (octant >> d) & 1 ? 1.0 : -1.0;
        s[d] = draws.centre[d] + sign * draws.jitter(draws.rng) * 3.0 * draws.radius;
        p[d] = draws.centre[d] + draws.unit(draws.rng) * 0.8 * draws.radius;
      }
      const double expected = kMu * BoxChord(c.image, c.lo, c.hi, s, p);
      const double actual = draws.interp->IntegrateRay(s, p);
      hits += expected > 0.0;
      ExpectRelNear(actual, expected, kMu, "octant " + std::to_string(octant) + " ray " + std::to_string(k));
    }
  }
  return hits;
}

// The same rays as CheckOctantRays, cast as packets from one source per octant (IntegrateRays): each result
// within the analytic tolerance and bit for bit the ray cast alone.
int
CheckOctantPackets(const BoxCase & c, unsigned int seed)
{
  OctantDraws draws(c, seed);
  int         hits = 0;
  for (int octant = 0; octant < 8; ++octant)
  {
    PointType s;
    for (int d = 0; d < 3; ++d)
    {
      s[d] = draws.centre[d] + ((octant >> d) & 1 ? 1.0 : -1.0) * draws.jitter(draws.rng) * 3.0 * draws.radius;
    }
    std::vector<PointType> targets(150);
    for (auto & p : targets)
    {
      for (int d = 0; d < 3; ++d)
      {
        p[d] = draws.centre[d] + draws.unit(draws.rng) * 0.8 * draws.radius;
      }
    }
    std::vector<double> out(targets.size());
    draws.interp->IntegrateRays(s, targets.data(), static_cast<unsigned int>(targets.size()), out.data());
    for (std::size_t k = 0; k < targets.size(); ++k)
    {
      const double expected = kMu * BoxChord(c.image, c.lo, c.hi, s, targets[k]);
      hits += expected > 0.0;
      ExpectRelNear(out[k], expected, kMu, "packet, octant " + std::to_string(octant) + " ray " + std::to_string(k));
      EXPECT_EQ(out[k], draws.interp->IntegrateRay(s, targets[k])) << "octant " << octant << " ray " << k;
    }
  }
  return hits;
}
} // namespace

TEST(ExactRayCast, AxisAlignedRaysThroughCentresAndFaces)
{
  VolumeType::SpacingType spacing;
  spacing[0] = 1.0;
  spacing[1] = 0.5;
  spacing[2] = 2.0;
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  const BoxCase c = MakeBoxCase(spacing, identity);
  auto          interp = MakeInterpolator(c.image);
  // Along each axis, through voxel centres, and through voxel faces (the half-open convention).
  for (int axis = 0; axis < 3; ++axis)
  {
    const int a1 = (axis + 1) % 3;
    const int a2 = (axis + 2) % 3;
    for (double offset : { 0.0, 0.5, 0.25 })
    {
      for (int i1 = 0; i1 < 24; ++i1)
      {
        itk::ContinuousIndex<double, 3> ci;
        ci[axis] = -30.0;
        ci[a1] = i1 + offset - 2.0;
        ci[a2] = 6.0 + offset;
        PointType s, p;
        c.image->TransformContinuousIndexToPhysicalPoint(ci, s);
        ci[axis] = 10.0;
        c.image->TransformContinuousIndexToPhysicalPoint(ci, p);
        const double expected = kMu * BoxChord(c.image, c.lo, c.hi, s, p);
        ExpectRelNear(interp->IntegrateRay(s, p), expected, kMu, "axis " + std::to_string(axis));
        // The same ray walked in the opposite direction.
        ci[axis] = 60.0;
        PointType s2;
        c.image->TransformContinuousIndexToPhysicalPoint(ci, s2);
        ExpectRelNear(interp->IntegrateRay(s2, p), kMu * BoxChord(c.image, c.lo, c.hi, s2, p), kMu, "reverse");
      }
    }
  }
  // A ray along x through the middle of the box crosses exactly (hi - lo) voxels of 1 mm.
  itk::ContinuousIndex<double, 3> ci;
  ci[0] = -40;
  ci[1] = 10;
  ci[2] = 7;
  PointType s, p;
  c.image->TransformContinuousIndexToPhysicalPoint(ci, s);
  ci[0] = 0;
  c.image->TransformContinuousIndexToPhysicalPoint(ci, p);
  EXPECT_NEAR(interp->IntegrateRay(s, p), kMu * 11.0 * 1.0, 1e-7);
}

TEST(ExactRayCast, ObliqueRaysFromEveryOctantIsotropic)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  EXPECT_GT(CheckOctantRays(MakeBoxCase(spacing, identity), 1), 250);
}

TEST(ExactRayCast, ObliqueRaysAnisotropicSpacing)
{
  VolumeType::SpacingType spacing;
  spacing[0] = 0.7;
  spacing[1] = 1.3;
  spacing[2] = 2.1;
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  EXPECT_GT(CheckOctantRays(MakeBoxCase(spacing, identity), 2), 250);
}

TEST(ExactRayCast, ObliqueRaysRotatedAndFlippedDirection)
{
  VolumeType::SpacingType spacing;
  spacing[0] = 0.9;
  spacing[1] = 1.6;
  spacing[2] = 1.1;
  EXPECT_GT(CheckOctantRays(MakeBoxCase(spacing, RotationDirection(0.5, -0.3, 0.2, false)), 3), 250);
  EXPECT_GT(CheckOctantRays(MakeBoxCase(spacing, RotationDirection(0.0, 0.0, 0.0, true)), 4), 250);
  EXPECT_GT(CheckOctantRays(MakeBoxCase(spacing, RotationDirection(-1.1, 0.4, 2.5, true)), 5), 250);
}

TEST(ExactRayCast, PacketsOfRaysMeetTheOracleAndEqualRaysAloneBitForBit)
{
  RecordProperty("simd_packets", itk::AttenuationVolume::ProcessorHasPacketWalk() ? "AVX-512" : "none (scalar walk)");
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  EXPECT_GT(CheckOctantPackets(MakeBoxCase(spacing, identity), 11), 250);
  spacing[0] = 0.7;
  spacing[1] = 1.3;
  spacing[2] = 2.5;
  EXPECT_GT(CheckOctantPackets(MakeBoxCase(spacing, RotationDirection(0.5, -0.3, 0.2, false)), 12), 250);
  EXPECT_GT(CheckOctantPackets(MakeBoxCase(spacing, RotationDirection(-1.1, 0.4, 2.5, true)), 13), 250);
}

TEST(ExactRayCast, PacketsEqualRaysAloneOnRandomWeightsAxisParallelAndGrazingRays)
{
  // Every voxel its own random weight (a wrong voxel in any lane shows), thin volumes (1 voxel on an axis), and
  // packets that mix rays parallel to an axis, rays in voxel-face planes and rays that miss.
  std::mt19937                           rng(21);
  std::uniform_real_distribution<float>  value(0.0f, 1.0f);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const VolumeType::SizeType             sizes[] = { { { 17, 13, 11 } }, { { 1, 9, 7 } }, { { 6, 1, 1 } } };
  for (const auto & size : sizes)
  {
    VolumeType::SpacingType spacing;
    spacing[0] = 0.9;
    spacing[1] = 1.1;
    spacing[2] = 1.7;
    VolumeType::PointType origin;
    origin.Fill(-5.0);
    auto image = MakeVolume(size, spacing, origin, RotationDirection(0.3, 0.2, -0.4, true));
    for (itk::ImageRegionIterator<VolumeType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
    {
      it.Set(value(rng) < 0.2f ? 0.0f : value(rng));
    }
    auto      interp = MakeInterpolator(image);
    PointType centre;
    double    radius;
    Bounds(image, centre, radius);
    auto at = [&](double i, double j, double k) { return AtIndex(image, i, j, k); };
    for (int source = 0; source < 12; ++source)
    {
      // Sources on the index axes' lines through voxel faces as well as anywhere around.
      const PointType s =
        source < 6
          ? at(source % 3 == 0 ? -40.0 : 2.5, source % 3 == 1 ? -40.0 : 1.5, source % 3 == 2 ? -40.0 : -0.5 + source)
          : at(unit(rng) * 40.0, unit(rng) * 40.0, 30.0 + unit(rng) * 10.0);
      std::vector<PointType> targets;
      for (int k = 0; k < 37; ++k)
      {
        PointType p;
        for (int d = 0; d < 3; ++d)
        {
          p[d] = centre[d] + unit(rng) * 1.2 * radius;
        }
        targets.push_back(p);
      }
      // Rays parallel to each index axis from this source, and rays to voxel corners.
      itk::ContinuousIndex<double, 3> cs;
      image->TransformPhysicalPointToContinuousIndex(s, cs);
      targets.push_back(at(cs[0] + 10.0, cs[1], cs[2]));
      targets.push_back(at(cs[0], cs[1] + 10.0, cs[2]));
      targets.push_back(at(cs[0], cs[1], cs[2] + 10.0));
      targets.push_back(at(0.5, 0.5, 0.5));
      targets.push_back(at(-0.5, -0.5, -0.5));
      targets.push_back(at(size[0] - 0.5, size[1] - 0.5, size[2] - 0.5));
      std::vector<double> out(targets.size());
      interp->IntegrateRays(s, targets.data(), static_cast<unsigned int>(targets.size()), out.data());
      for (std::size_t k = 0; k < targets.size(); ++k)
      {
        EXPECT_EQ(out[k], interp->IntegrateRay(s, targets[k]))
          << "size " << size << " source " << source << " ray " << k;
      }
    }
  }
}

TEST(ExactRayCast, RaysThatMissGiveZero)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  const BoxCase c = MakeBoxCase(spacing, identity);
  c.image->FillBuffer(kMu); // the whole volume is dense: any hit would show
  auto      interp = MakeInterpolator(c.image);
  PointType s, p;
  // Passing beside the volume.
  s[0] = -100;
  s[1] = 0;
  s[2] = 0;
  p[0] = 100;
  p[1] = 0;
  p[2] = 0;
  EXPECT_EQ(interp->IntegrateRay(s, p), 0.0);
  // Pointing away from the volume: the half-line starts at the source.
  itk::ContinuousIndex<double, 3> ci;
  ci.Fill(8.0);
  PointType inside;
  c.image->TransformContinuousIndexToPhysicalPoint(ci, inside);
  s = inside;
  s[0] -= 100.0;
  p = s;
  p[0] -= 50.0;
  EXPECT_EQ(interp->IntegrateRay(s, p), 0.0);
  // The same line pointing towards it crosses all 20 voxels along x.
  p = inside;
  EXPECT_NEAR(interp->IntegrateRay(s, p), kMu * 20.0, 1e-6);
}

TEST(ExactRayCast, GrazingFacesEdgesAndCorners)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  const BoxCase c = MakeBoxCase(spacing, identity);
  auto          interp = MakeInterpolator(c.image);
  auto          at = [&](double i, double j, double k) { return AtIndex(c.image, i, j, k); };
  const double  x0 = c.lo[0] - 0.5, x1 = c.hi[0] - 0.5;
  const double  y0 = c.lo[1] - 0.5, y1 = c.hi[1] - 0.5;
  const double  z0 = c.lo[2] - 0.5, z1 = c.hi[2] - 0.5;
  // Touching a vertical edge of the box only (in the plane z = middle): zero length.
  {
    const PointType s = at(x0 - 30, y0 + 30, 7);
    const PointType p = at(x0, y0, 7);
    EXPECT_NEAR(interp->IntegrateRay(s, p), 0.0, 1e-12);
  }
  // Touching a corner only.
  {
    const PointType s = at(x0 - 20, y0 + 20, z0 + 20);
    const PointType p = at(x0, y0, z0);
    EXPECT_NEAR(interp->IntegrateRay(s, p), 0.0, 1e-12);
  }
  // Lying in the lower x face: voxels are half-open, so the face belongs to the box (the oracle agrees).
  {
    const PointType s = at(x0, -20, 7.3);
    const PointType p = at(x0, 0, 7.3);
    const double    expected = kMu * BoxChord(c.image, c.lo, c.hi, s, p);
    EXPECT_NEAR(expected, kMu * (y1 - y0), 1e-9);
    EXPECT_NEAR(interp->IntegrateRay(s, p), expected, 1e-7);
  }
  // Lying in the upper x face: outside.
  {
    const PointType s = at(x1, -20, 7.3);
    const PointType p = at(x1, 0, 7.3);
    EXPECT_EQ(BoxChord(c.image, c.lo, c.hi, s, p), 0.0);
    EXPECT_NEAR(interp->IntegrateRay(s, p), 0.0, 1e-12);
  }
  // Along the lower edge (x = x0, y = y0) in z.
  {
    const PointType s = at(x0, y0, -30);
    const PointType p = at(x0, y0, 0);
    EXPECT_NEAR(interp->IntegrateRay(s, p), kMu * (z1 - z0), 1e-7);
  }
  // The space diagonal through voxel corners: every plane crossing is a triple crossing.
  {
    const PointType s = at(x0 - 5, y0 - 5, z0 - 5);
    const PointType p = at(x0 + 1, y0 + 1, z0 + 1);
    const double    side = std::min({ x1 - x0, y1 - y0, z1 - z0 });
    EXPECT_NEAR(interp->IntegrateRay(s, p), kMu * side * std::sqrt(3.0), 1e-7);
  }
}

TEST(ExactRayCast, VoxelisedEllipsoidWithDistinctVoxelValues)
{
  // Each voxel inside the ellipsoid has its own value, so a walk that visits a wrong voxel fails. The
  // oracle sums value x chord over every voxel box (brute force, independent of the walk).
  VolumeType::SpacingType spacing;
  spacing[0] = 1.2;
  spacing[1] = 0.8;
  spacing[2] = 1.5;
  VolumeType::SizeType  size = { { 18, 22, 14 } };
  VolumeType::PointType origin;
  origin.Fill(3.0);
  auto                            image = MakeVolume(size, spacing, origin, RotationDirection(0.3, 0.7, -0.4, true));
  std::vector<std::array<int, 3>> voxels;
  std::vector<float>              values;
  itk::ImageRegionIteratorWithIndex<VolumeType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    const double e =
      std::pow((i[0] - 8.5) / 7.0, 2) + std::pow((i[1] - 10.0) / 9.0, 2) + std::pow((i[2] - 6.5) / 5.5, 2);
    if (e <= 1.0)
    {
      const float v = 0.01f + 0.0005f * static_cast<float>((i[0] * 7 + i[1] * 13 + i[2] * 29) % 31);
      it.Set(v);
      voxels.push_back({ static_cast<int>(i[0]), static_cast<int>(i[1]), static_cast<int>(i[2]) });
      values.push_back(v);
    }
  }
  ASSERT_GT(voxels.size(), 1000u);
  auto      interp = MakeInterpolator(image);
  PointType centre;
  double    radius;
  Bounds(image, centre, radius);
  std::mt19937                           rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int                                    hits = 0;
  for (int k = 0; k < 300; ++k)
  {
    PointType s, p;
    for (int d = 0; d < 3; ++d)
    {
      s[d] = centre[d] + ((k >> (d % 3)) & 1 ? 1 : -1) * (2.0 + unit(rng)) * radius;
      p[d] = centre[d] + 0.6 * radius * unit(rng);
    }
    double expected = 0.0;
    for (size_t v = 0; v < voxels.size(); ++v)
    {
      const int hi[3] = { voxels[v][0] + 1, voxels[v][1] + 1, voxels[v][2] + 1 };
      expected += values[v] * BoxChord(image, voxels[v].data(), hi, s, p);
    }
    hits += expected > 0;
    ExpectRelNear(interp->IntegrateRay(s, p), expected, 0.01, "ellipsoid ray " + std::to_string(k));
  }
  EXPECT_GT(hits, 120);
}

TEST(ExactRayCast, HounsfieldConversionAndThreshold)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  BoxCase c = MakeBoxCase(spacing, identity);
  c.image->FillBuffer(-1000.0f);
  FillBox(c.image, c.lo, c.hi, 1000.0f); // bone-like: mu = 2 mu_water
  PointType                       s, p;
  itk::ContinuousIndex<double, 3> ci;
  ci[0] = -40;
  ci[1] = 10;
  ci[2] = 7;
  c.image->TransformContinuousIndexToPhysicalPoint(ci, s);
  ci[0] = 0;
  c.image->TransformContinuousIndexToPhysicalPoint(ci, p);
  auto interp = InterpolatorType::New();
  interp->SetInputImage(c.image);
  interp->SetSumStoredValues(true);
  // Raw: the stored values are summed, air included (20 voxels along x, 11 of them in the box).
  EXPECT_NEAR(interp->IntegrateRay(s, p), 11 * 1000.0 - 9 * 1000.0, 1e-3);
  interp->ConvertHUToAttenuationOn();
  interp->SetSumStoredValues(false);
  interp->SetThreshold(0.0);
  EXPECT_NEAR(interp->IntegrateRay(s, p), 11 * 0.04, 1e-6);
  interp->SetWaterAttenuation(0.03);
  EXPECT_NEAR(interp->IntegrateRay(s, p), 11 * 0.06, 1e-6);
  // As ITK's ray caster: values above the threshold count (value - threshold).
  interp->SetThreshold(0.05);
  EXPECT_NEAR(interp->IntegrateRay(s, p), 11 * 0.01, 1e-6);
}

namespace
{
// The DRR set-up of ITK's DigitallyReconstructedRadiograph1 example: a one-slice output image in the CT's
// space, a transform on the CT and a focal point, with any interpolator.
template <typename TInterpolator>
VolumeType::Pointer
ResampleDRR(const VolumeType * ct, TInterpolator * interp, const itk::Euler3DTransform<double> * transform,
            const PointType & focal, double planeZ, unsigned int n, double pixel)
{
  interp->SetTransform(const_cast<itk::Euler3DTransform<double> *>(transform));
  interp->SetFocalPoint(focal);
  interp->SetThreshold(0.0);
  auto resample = itk::ResampleImageFilter<VolumeType, VolumeType>::New();
  resample->SetInput(ct);
  resample->SetTransform(transform);
  resample->SetInterpolator(interp);
  resample->SetDefaultPixelValue(0);
  VolumeType::SizeType size = { { n, n, 1 } };
  resample->SetSize(size);
  VolumeType::SpacingType spacing;
  spacing[0] = pixel;
  spacing[1] = pixel;
  spacing[2] = 1.0;
  resample->SetOutputSpacing(spacing);
  VolumeType::PointType origin;
  origin[0] = focal[0] - 0.5 * (n - 1) * pixel;
  origin[1] = focal[1] - 0.5 * (n - 1) * pixel;
  origin[2] = planeZ;
  resample->SetOutputOrigin(origin);
  resample->Update();
  return resample->GetOutput();
}
} // namespace

TEST(ExactRayCast, DropInForResampleImageFilterAndExactWhereBuiltInIsNot)
{
  // A box phantom, identity direction (ITK's built-in ray caster ignores the direction matrix).
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  const BoxCase c = MakeBoxCase(spacing, identity);
  PointType     centre;
  double        radius;
  Bounds(c.image, centre, radius);
  PointType focal = centre;
  focal[2] += 400.0;
  const double planeZ = centre[2] - 300.0;
  auto         transform = itk::Euler3DTransform<double>::New();
  transform->SetCenter(centre);
  transform->SetRotation(0.2, -0.15, 0.3);

  auto ours = InterpolatorType::New();
  ours->SetInputImage(c.image);
  auto builtIn = itk::RayCastInterpolateImageFunction<VolumeType, double>::New();
  builtIn->SetInputImage(c.image);
  const auto drrOurs = ResampleDRR(c.image, ours.GetPointer(), transform, focal, planeZ, 48, 1.0);
  const auto drrITK = ResampleDRR(c.image, builtIn.GetPointer(), transform, focal, planeZ, 48, 1.0);

  // The analytic value of each pixel: the ray from T(focal) to T(pixel centre).
  const PointType                               tf = transform->TransformPoint(focal);
  double                                        maxErrOurs = 0.0, maxErrITK = 0.0, peak = 0.0;
  itk::ImageRegionIteratorWithIndex<VolumeType> it(drrOurs, drrOurs->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType pixel;
    drrOurs->TransformIndexToPhysicalPoint(it.GetIndex(), pixel);
    const double expected = kMu * BoxChord(c.image, c.lo, c.hi, tf, transform->TransformPoint(pixel));
    peak = std::max(peak, expected);
    maxErrOurs = std::max(maxErrOurs, std::abs(it.Get() - expected));
    maxErrITK = std::max(maxErrITK, std::abs(drrITK->GetPixel(it.GetIndex()) - expected));
  }
  ASSERT_GT(peak, 0.1);
  EXPECT_LT(maxErrOurs, kRelTol * peak) << "ours is exact";
  EXPECT_GT(maxErrITK, 100 * kRelTol * peak) << "ITK's trilinear ray caster is not exact at the box edges";
  // Both see the same object.
  EXPECT_GT(NCC(drrOurs.GetPointer(), drrITK.GetPointer()), 0.97);
  std::cout << "max |error| / peak: ours " << maxErrOurs / peak << ", ITK built-in " << maxErrITK / peak << std::endl;
}

TEST(ExactRayCast, EvaluateIsConstAndThreadSafe)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  const BoxCase c = MakeBoxCase(spacing, identity);
  auto          interp = MakeInterpolator(c.image);
  PointType     focal;
  focal.Fill(-200.0);
  interp->SetFocalPoint(focal);
  auto transform = itk::Euler3DTransform<double>::New();
  transform->SetTranslation(itk::Euler3DTransform<double>::OutputVectorType(2.0));
  interp->SetTransform(transform);
  PointType p;
  p.Fill(30.0);
  const double expected = kMu * BoxChord(c.image, c.lo, c.hi, transform->TransformPoint(focal), p);
  ExpectRelNear(interp->Evaluate(p), expected, kMu, "Evaluate");
  // EvaluateAtContinuousIndex converts the index with the image geometry first.
  InterpolatorType::ContinuousIndexType ci;
  c.image->TransformPhysicalPointToContinuousIndex(p, ci);
  ExpectRelNear(interp->EvaluateAtContinuousIndex(ci), expected, kMu, "EvaluateAtContinuousIndex");
  EXPECT_TRUE(interp->IsInsideBuffer(p));
  EXPECT_EQ(interp->GetRadius(), c.image->GetLargestPossibleRegion().GetSize());
  std::ostringstream os;
  interp->Print(os);
  EXPECT_NE(os.str().find("FocalPoint"), std::string::npos);
}

namespace
{
// A ray caster of HU converted to attenuation (threshold 0) through `region` of `image`.
InterpolatorType::Pointer
MakeRegionInterpolator(const VolumeType * image, const itk::CTRegion & region)
{
  auto interp = InterpolatorType::New();
  interp->ConvertHUToAttenuationOn();
  interp->SetThreshold(0.0);
  interp->SetCTRegion(region);
  interp->SetInputImage(image);
  return interp;
}
} // namespace

// The HU window and the CT box (CTRegion) against analytic chords: a bone box (1000 HU, mu 0.04/mm) and a
// disjoint soft-tissue box (0 HU, mu 0.02/mm) in air, on an anisotropic grid with a flipped axis. Each oblique
// ray's integral with a window or a box equals mu times the chord through the voxels the window or box keeps
// (BoxChord over their index box), to 1e-5 mm^-1 * mm; the box in Shadow mode changes nothing.
TEST(ExactRayCast, HUWindowAndCTBoxCountOnlyTheVoxelsInside)
{
  VolumeType::SpacingType spacing;
  spacing[0] = 1.0;
  spacing[1] = 1.5;
  spacing[2] = 0.75;
  VolumeType::DirectionType direction;
  direction.SetIdentity();
  direction[1][1] = -1.0;
  VolumeType::SizeType  size = { { 30, 28, 24 } };
  VolumeType::PointType origin;
  origin[0] = -12.5;
  origin[1] = 7.0;
  origin[2] = -3.0;
  auto      image = MakeVolume(size, spacing, origin, direction, -1000.0f);
  const int boneLo[3] = { 3, 4, 2 }, boneHi[3] = { 14, 19, 12 };
  const int softLo[3] = { 17, 6, 9 }, softHi[3] = { 27, 25, 21 };
  FillBox(image, boneLo, boneHi, 1000.0f);
  FillBox(image, softLo, softHi, 0.0f);
  // The CT box: the world box of the voxel centres of indices [6, 20) x [8, 16) x [5, 18), grown by a quarter voxel.
  const int     cutLo[3] = { 6, 8, 5 }, cutHi[3] = { 20, 16, 18 };
  itk::CTRegion boxed;
  boxed.HasBox = true;
  boxed.BoxMode = itk::CTRegion::BoxModeEnum::Inside;
  {
    itk::Index<3> a, b;
    for (int d = 0; d < 3; ++d)
    {
      a[d] = cutLo[d];
      b[d] = cutHi[d] - 1;
    }
    PointType pa, pb;
    image->TransformIndexToPhysicalPoint(a, pa);
    image->TransformIndexToPhysicalPoint(b, pb);
    for (int d = 0; d < 3; ++d)
    {
      boxed.Box[d] = std::min(pa[d], pb[d]) - 0.25 * spacing[d];
      boxed.Box[d + 3] = std::max(pa[d], pb[d]) + 0.25 * spacing[d];
    }
  }
  auto intersect = [](const int * lo1, const int * hi1, const int * lo2, const int * hi2, int * lo, int * hi) {
    for (int d = 0; d < 3; ++d)
    {
      lo[d] = std::max(lo1[d], lo2[d]);
      hi[d] = std::max(lo[d], std::min(hi1[d], hi2[d]));
    }
  };
  int boneCutLo[3], boneCutHi[3], softCutLo[3], softCutHi[3];
  intersect(boneLo, boneHi, cutLo, cutHi, boneCutLo, boneCutHi);
  intersect(softLo, softHi, cutLo, cutHi, softCutLo, softCutHi);

  auto          make = [&](const itk::CTRegion & region) { return MakeRegionInterpolator(image, region); };
  itk::CTRegion bone;
  bone.HUMin = 200.0;
  itk::CTRegion soft;
  soft.HUMin = -100.0;
  soft.HUMax = 100.0;
  itk::CTRegion boneBoxed = boxed;
  boneBoxed.HUMin = 200.0;
  itk::CTRegion shadow = boxed;
  shadow.BoxMode = itk::CTRegion::BoxModeEnum::Shadow;
  const auto all = make(itk::CTRegion());
  const auto b = make(bone);
  const auto s = make(soft);
  const auto c = make(boxed);
  const auto bc = make(boneBoxed);
  const auto sh = make(shadow);

  PointType centre;
  double    radius;
  Bounds(image, centre, radius);
  std::mt19937                           rng(20261220);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int                                    hitBone = 0, hitCut = 0;
  for (int k = 0; k < 400; ++k)
  {
    itk::Vector<double, 3> d, o;
    for (int a = 0; a < 3; ++a)
    {
      d[a] = unit(rng);
      o[a] = 0.6 * radius * unit(rng);
    }
    d.Normalize();
    const PointType src = centre + o - d * (3.0 * radius);
    const PointType tgt = centre + o;
    const double    lBone = BoxChord(image, boneLo, boneHi, src, tgt);
    const double    lSoft = BoxChord(image, softLo, softHi, src, tgt);
    const double    lBoneCut = BoxChord(image, boneCutLo, boneCutHi, src, tgt);
    const double    lSoftCut = BoxChord(image, softCutLo, softCutHi, src, tgt);
    hitBone += lBone > 0.0;
    hitCut += lBoneCut > 0.0;
    const double tolerance = 1e-5;
    EXPECT_NEAR(all->IntegrateRay(src, tgt), 0.04 * lBone + 0.02 * lSoft, tolerance) << k;
    EXPECT_NEAR(b->IntegrateRay(src, tgt), 0.04 * lBone, tolerance) << k;
    EXPECT_NEAR(s->IntegrateRay(src, tgt), 0.02 * lSoft, tolerance) << k;
    EXPECT_NEAR(c->IntegrateRay(src, tgt), 0.04 * lBoneCut + 0.02 * lSoftCut, tolerance) << k;
    EXPECT_NEAR(bc->IntegrateRay(src, tgt), 0.04 * lBoneCut, tolerance) << k;
    EXPECT_EQ(sh->IntegrateRay(src, tgt), all->IntegrateRay(src, tgt)) << k;
  }
  EXPECT_GT(hitBone, 80); // the rays do cross what they test (97 and 40 of the 400 with this seed)
  EXPECT_GT(hitCut, 30);
  // The window and the box shrink the stored box of non-zero weights to what they keep.
  const int * low = bc->GetAttenuationVolume()->GetLow();
  const int * stored = bc->GetAttenuationVolume()->GetSize();
  for (int d = 0; d < 3; ++d)
  {
    EXPECT_EQ(low[d], boneCutLo[d]) << d;
    EXPECT_EQ(stored[d], boneCutHi[d] - boneCutLo[d]) << d;
  }
}

// A tapered box (CTRegion::BoxTaper) against its definition: water (0 HU, mu 0.02/mm) on a 1 mm grid, rays along
// x through rows of voxel centres, each voxel's chord 1 mm: the integral is 0.02 times the sum of the voxels'
// weights, each the product over the axes of smoothstep(min(1, distance to the nearer face / taper)), written here
// from the formula, to 1e-6. Taper 0 is the hard box to the bit; the canonical text carries the taper.
TEST(ExactRayCast, ATaperedBoxWeighsEachVoxelBySmoothstepsOfItsDistanceToTheFaces)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(1.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  VolumeType::PointType origin;
  origin.Fill(0.0);
  auto          image = MakeVolume({ { 40, 30, 30 } }, spacing, origin, identity, 0.0f);
  itk::CTRegion hard;
  hard.HasBox = true;
  hard.BoxMode = itk::CTRegion::BoxModeEnum::Inside;
  hard.Box = { { 5.3, 4.6, 6.2, 33.7, 24.1, 22.8 } };
  itk::CTRegion tapered = hard;
  tapered.BoxTaper = 4.5;
  auto       make = [&](const itk::CTRegion & region) { return MakeRegionInterpolator(image, region); };
  const auto h = make(hard);
  const auto t = make(tapered);
  auto       smoothstep = [](double d, double taper) {
    const double u = std::min(1.0, d / taper);
    return u * u * (3.0 - 2.0 * u);
  };
  auto weight = [&](const double p[3]) {
    double w = 1.0;
    for (int a = 0; a < 3; ++a)
    {
      if (p[a] < hard.Box[a] || p[a] > hard.Box[a + 3])
      {
        return 0.0;
      }
      w *= smoothstep(std::min(p[a] - hard.Box[a], hard.Box[a + 3] - p[a]), tapered.BoxTaper);
    }
    return w;
  };
  int partial = 0;
  for (int y = 0; y < 30; y += 3)
  {
    for (int z = 1; z < 30; z += 4)
    {
      PointType src, tgt;
      src[0] = -10.0;
      tgt[0] = 50.0;
      src[1] = tgt[1] = y;
      src[2] = tgt[2] = z;
      double sum = 0.0, count = 0.0;
      for (int x = 0; x < 40; ++x)
      {
        const double p[3] = { static_cast<double>(x), static_cast<double>(y), static_cast<double>(z) };
        sum += weight(p);
        count += hard.Weight(p);
        partial += weight(p) > 0.0 && weight(p) < 1.0;
      }
      EXPECT_NEAR(t->IntegrateRay(src, tgt), 0.02 * sum, 1e-6) << "y " << y << " z " << z;
      EXPECT_NEAR(h->IntegrateRay(src, tgt), 0.02 * count, 1e-6) << "y " << y << " z " << z;
    }
  }
  EXPECT_GT(partial, 100); // the rays cross the taper
  tapered.BoxTaper = 0.0;
  const auto zero = make(tapered);
  PointType  src, tgt;
  src[0] = -10.0;
  tgt[0] = 50.0;
  src[1] = tgt[1] = 15.0;
  src[2] = tgt[2] = 12.0;
  EXPECT_EQ(zero->IntegrateRay(src, tgt), h->IntegrateRay(src, tgt));
  // The taper in the canonical text (a slab's header) and back; the refusals name --box-taper.
  tapered.BoxTaper = 4.5;
  EXPECT_NE(tapered.ToString().find("taper[4.5]"), std::string::npos);
  EXPECT_EQ(itk::CTRegion::FromString(tapered.ToString(), "test").BoxTaper, 4.5);
  EXPECT_NE(tapered, hard);
  itk::CTRegion r = tapered;
  r.BoxTaper = -1.0;
  EXPECT_NE(Refusal([&] { r.Verify(); }).find("--box-taper: must be a finite width"), std::string::npos);
  r.BoxTaper = std::nan("");
  EXPECT_NE(Refusal([&] { r.Verify(); }).find("--box-taper"), std::string::npos);
  r.BoxTaper = 8.0; // half of the z side is 8.3 mm
  EXPECT_EQ(Refusal([&] { r.Verify(); }), "");
  r.BoxTaper = 8.5;
  EXPECT_NE(Refusal([&] { r.Verify(); }).find("more than half the box's side along z"), std::string::npos);
  r.BoxTaper = 2.0;
  r.BoxMode = itk::CTRegion::BoxModeEnum::Shadow;
  EXPECT_NE(Refusal([&] { r.Verify(); }).find("needs a --ct-box with --box-mode inside"), std::string::npos);
}

// Bad windows and boxes: one line naming the option; a box that holds no voxel centre of the CT is refused when
// the CT is set.
TEST(ExactRayCast, BadHUWindowsAndCTBoxesAreRefused)
{
  VolumeType::SpacingType spacing;
  spacing.Fill(2.0);
  VolumeType::DirectionType identity;
  identity.SetIdentity();
  BoxCase       c = MakeBoxCase(spacing, identity); // voxel centres x -12.5 to 25.5, y 7 to 53, z -3 to 27
  auto          interp = InterpolatorType::New();
  itk::CTRegion r;
  r.HUMin = 300;
  r.HUMax = 200;
  EXPECT_NE(Refusal([&] { interp->SetCTRegion(r); }).find("--hu-min 300 / --hu-max 200: the HU window is empty"),
            std::string::npos);
  r.HUMax = 300;
  EXPECT_NE(Refusal([&] { interp->SetCTRegion(r); }).find("the HU window is empty"), std::string::npos);
  r = itk::CTRegion();
  r.HUMin = std::nan("");
  EXPECT_EQ(Refusal([&] { interp->SetCTRegion(r); }), "--hu-min: not a number");
  r = itk::CTRegion();
  r.HUMax = std::nan("");
  EXPECT_EQ(Refusal([&] { interp->SetCTRegion(r); }), "--hu-max: not a number");
  r = itk::CTRegion();
  r.HasBox = true;
  r.Box = { { 0, 10, 0, 0, 20, 5 } };
  EXPECT_EQ(Refusal([&] { interp->SetCTRegion(r); }), "--ct-box: the box has zero size along x (0 to 0 mm)");
  r.Box = { { 0, 10, 0, 5, 20, std::nan("") } };
  EXPECT_EQ(Refusal([&] { interp->SetCTRegion(r); }), "--ct-box: value 6 is not a finite number");
  // Outside the CT, and inside its bounding box but between two voxel centres.
  interp->SetInputImage(c.image);
  r.Box = { { 100, 10, 0, 120, 20, 5 } };
  EXPECT_NE(Refusal([&] { interp->SetCTRegion(r); }).find("lies outside the CT"), std::string::npos);
  r.Box = { { 0.1, 10.1, 0.1, 1.0, 10.9, 0.9 } };
  EXPECT_NE(Refusal([&] { interp->SetCTRegion(r); }).find("holds no voxel"), std::string::npos);
  r.Box = { { -0.5, 10.1, 0.1, 1.0, 11.9, 1.9 } }; // holds the centre (-0.5, 11, 1)
  EXPECT_EQ(Refusal([&] { interp->SetCTRegion(r); }), "");
  EXPECT_EQ(Refusal([] { itk::CTRegion::ParseBox("1,2,3,4,5"); }),
            "--ct-box '1,2,3,4,5': expected six numbers x0,y0,z0,x1,y1,z1 (mm)");
  EXPECT_NE(Refusal([] { itk::CTRegion::ParseBox("1,2,3,4,5,x"); }).find("value 6 ('x') is not a finite number"),
            std::string::npos);
  EXPECT_NE(Refusal([] { itk::CTRegion::ParseBoxMode("outside"); }).find("expected inside or shadow"),
            std::string::npos);
  // The canonical text reads back to the same region.
  r.HUMin = 200;
  r.BoxMode = itk::CTRegion::BoxModeEnum::Inside;
  const auto back = itk::CTRegion::FromString(r.ToString(), "test");
  EXPECT_EQ(back.ToString(), r.ToString());
  EXPECT_EQ(back.HUMin, 200);
  EXPECT_EQ(back.HUMax, std::numeric_limits<double>::infinity());
  EXPECT_EQ(back.Box, r.Box);
  EXPECT_EQ(back.BoxMode, itk::CTRegion::BoxModeEnum::Inside);
  EXPECT_EQ(itk::CTRegion().ToString(), "");
}
