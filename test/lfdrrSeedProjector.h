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
#ifndef lfdrrSeedProjector_h
#define lfdrrSeedProjector_h

// Gold seeds projected analytically: the line integrals of gold cylinders (lfdrr::GoldSeed) on a detector, for
// radiographs that none of the project's renderers made. The anatomy's line integrals come from plastimatch
// (RenderPlastimatch), whose HU conversion holds any voxel no denser than bone's top; the seeds' are added here
// from their exact chords, with gold's attenuation, then the detector model (SimulateDetector) makes the image:
//
//   p(i, j) = p_plastimatch(i, j) - ln( mean over the pixel's area of exp(-mu_excess L(ray)) )
//
// L(ray) the ray's chord through the seeds (exact ray-cylinder intersection, the seeds' lengths along one ray
// added), the mean over n x n sub-rays through the midpoints of an n x n grid of the pixel's cell: a detector
// integrates the transmitted photons over its pixel, and a seed 1.5 pixels wide covers some pixels in part (the
// mean of the line integrals would make its edge pixels far too dark). The anatomy is taken as constant over a
// pixel (plastimatch casts one ray a pixel), so its factor comes out of the mean.
//
// Header-only, like lfdrrDetectorSimulator.h, whose GoldSeed, SeedCT and detector model it uses.
#include "lfdrrDetectorSimulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace lfdrr
{
/** Gold's mass attenuation coefficient at 60 keV, cm^2/g (with coherent scattering): J. H. Hubbell and S. M.
 * Seltzer, "Tables of X-Ray Mass Attenuation Coefficients and Mass Energy-Absorption Coefficients", NIST Standard
 * Reference Database 126 (NISTIR 5632), Table 3, Z = 79, 6.0E-02 MeV: 4.528. 60 keV is the effective energy of a
 * kV imaging beam of about 100-120 kVp; gold's K edge (80.7 keV) lies above it. */
constexpr double GoldMassAttenuation60keV = 4.528;
/** Gold's density, g/cm^3 (the same table's Table 1: 19.32). */
constexpr double GoldDensity = 19.32;
/** Water's mass attenuation coefficient at 60 keV, cm^2/g (the same database, Table 4, "Water, Liquid": 0.2059). */
constexpr double WaterMassAttenuation60keV = 0.2059;
/** The seed's attenuation over the tissue it displaces, /mm: (4.528 x 19.32 - 0.2059 x 1.0) / 10 = 8.7275 (gold's
 * 8.748 /mm less water's 0.0206). A 1 mm chord lets exp(-8.7) = 1.6e-4 of the primary through. */
constexpr double GoldExcessAttenuation60keV =
  (GoldMassAttenuation60keV * GoldDensity - WaterMassAttenuation60keV * 1.0) / 10.0;

/** The length (mm) of the part of the segment `from` + t `direction`, t in [0, tMax], inside the cylinder of `seed`
 * (its diameter, length, centre and axis; flat ends). `direction` is a unit vector. Exact: the segment's interval
 * inside the infinite cylinder (a quadratic in t) intersected with the interval between the end planes. */
inline double
SeedChordLength(const itk::Point<double, 3> & from, const itk::Vector<double, 3> & direction, double tMax,
                const GoldSeed & seed)
{
  itk::Vector<double, 3> a = seed.axis;
  a.Normalize();
  const double radius = 0.5 * seed.diameter, half = 0.5 * seed.length;
  // Parameters about the ray's point nearest the centre, t = t0 + s: the numbers stay of the seed's size.
  const itk::Vector<double, 3> toCentre = seed.centre - from;
  const double                 t0 = toCentre * direction;
  const itk::Vector<double, 3> w = (from + direction * t0) - seed.centre; // that point, from the centre
  const double                 wa = w * a, da = direction * a;
  double                       lo = -t0, hi = tMax - t0; // s of the segment's ends
  // Between the end planes: |wa + s da| <= half.
  if (std::abs(da) < 1e-15)
  {
    if (std::abs(wa) > half)
    {
      return 0.0;
    }
  }
  else
  {
    double s1 = (-half - wa) / da, s2 = (half - wa) / da;
    if (s1 > s2)
    {
      std::swap(s1, s2);
    }
    lo = std::max(lo, s1);
    hi = std::min(hi, s2);
  }
  // Within the radius: |w_perp + s d_perp|^2 <= radius^2.
  const itk::Vector<double, 3> wp = w - a * wa, dp = direction - a * da;
  const double                 A = dp * dp, B = wp * dp, C = wp * wp - radius * radius;
  if (A < 1e-30)
  {
    if (C > 0.0)
    {
      return 0.0;
    }
  }
  else
  {
    const double disc = B * B - A * C;
    if (!(disc > 0.0))
    {
      return 0.0;
    }
    const double root = std::sqrt(disc);
    lo = std::max(lo, (-B - root) / A);
    hi = std::min(hi, (-B + root) / A);
  }
  return hi > lo ? hi - lo : 0.0;
}

/** The seeds moved by the CT's motion at `pose` (ProjectionGeometry::MakePoseTransform): centres and axes, as the
 * anatomy around them moves. */
inline std::vector<GoldSeed>
PosedSeeds(const std::vector<GoldSeed> & seeds, const itk::ProjectionGeometry & geometry,
           const itk::ProjectionGeometry::PoseType & pose)
{
  const auto            motion = geometry.MakePoseTransform(pose);
  std::vector<GoldSeed> posed = seeds;
  for (auto & s : posed)
  {
    s.centre = motion->TransformPoint(s.centre);
    s.axis = motion->TransformVector(s.axis);
  }
  return posed;
}

/** The seeds' total chord (mm) along the ray from the geometry's source to the detector point of fractional pixel
 * (i, j). */
inline double
SeedsChordOfRay(const itk::ProjectionGeometry & geometry, const std::vector<GoldSeed> & seeds, double i, double j)
{
  const auto &           source = geometry.GetSourcePoint();
  itk::Vector<double, 3> d = geometry.GetPixelCenter(i, j) - source;
  const double           length = d.GetNorm();
  d /= length;
  double chord = 0.0;
  for (const auto & s : seeds)
  {
    chord += SeedChordLength(source, d, length, s);
  }
  return chord;
}

/** The seeds' line integral of pixel (i, j): -ln of the mean of exp(-mu L) over `samples` x `samples` sub-rays
 * through the midpoints of the pixel's cell [i - 1/2, i + 1/2] x [j - 1/2, j + 1/2]; `seeds` already posed. */
inline double
SeedPixelLineIntegral(const itk::ProjectionGeometry & geometry, const std::vector<GoldSeed> & seeds, unsigned int i,
                      unsigned int j, double mu = GoldExcessAttenuation60keV, unsigned int samples = 32)
{
  double transmitted = 0.0;
  for (unsigned int b = 0; b < samples; ++b)
  {
    for (unsigned int a = 0; a < samples; ++a)
    {
      const double fi = i - 0.5 + (a + 0.5) / samples, fj = j - 0.5 + (b + 0.5) / samples;
      transmitted += std::exp(-mu * SeedsChordOfRay(geometry, seeds, fi, fj));
    }
  }
  return -std::log(transmitted / (double(samples) * samples));
}

/** The pixels (i0, j0, i1, j1, inclusive, within the detector) that a ray through `seed` can reach: the bounding
 * rectangle of the projections of its bounding box's corners (a box's central projection lies within its corners'
 * convex hull), one pixel wider each way; i1 < i0 where none. */
inline std::array<long, 4>
SeedFootprint(const itk::ProjectionGeometry & geometry, const GoldSeed & seed)
{
  const double reach = 0.5 * std::hypot(seed.length, seed.diameter) + 1e-6;
  double       lo[2] = { std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity() };
  double       hi[2] = { -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity() };
  for (int corner = 0; corner < 8; ++corner)
  {
    itk::Point<double, 3> p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = seed.centre[d] + ((corner >> d) & 1 ? reach : -reach);
    }
    std::array<double, 2> ij;
    if (!geometry.ProjectToPixel(p, ij))
    {
      lfdrrExceptionMacro("SeedFootprint: a seed reaches behind the source");
    }
    for (unsigned int d = 0; d < 2; ++d)
    {
      lo[d] = std::min(lo[d], ij[d]);
      hi[d] = std::max(hi[d], ij[d]);
    }
  }
  const auto & n = geometry.GetDetectorSize();
  return { { std::max(0L, static_cast<long>(std::floor(lo[0])) - 1),
             std::max(0L, static_cast<long>(std::floor(lo[1])) - 1),
             std::min(static_cast<long>(n[0]) - 1, static_cast<long>(std::ceil(hi[0])) + 1),
             std::min(static_cast<long>(n[1]) - 1, static_cast<long>(std::ceil(hi[1])) + 1) } };
}

/** A copy of the line-integral image `anatomy` (on the geometry's detector grid) with the seeds' line integrals
 * added (SeedPixelLineIntegral, `samples`^2 sub-rays a pixel), the seeds moved by `pose` as the anatomy was. Only
 * the pixels of the seeds' footprints are touched (elsewhere no ray meets a seed). */
inline DetectorImageType::Pointer
AddSeedLineIntegrals(const DetectorImageType * anatomy, const itk::ProjectionGeometry & geometry,
                     const itk::ProjectionGeometry::PoseType & pose, const std::vector<GoldSeed> & seeds,
                     double mu = GoldExcessAttenuation60keV, unsigned int samples = 32)
{
  detail::CheckGrid(anatomy, geometry);
  auto image = DetectorImageType::New();
  image->CopyInformation(anatomy);
  image->SetRegions(anatomy->GetBufferedRegion());
  image->Allocate();
  const std::size_t count = anatomy->GetBufferedRegion().GetNumberOfPixels();
  std::copy(anatomy->GetBufferPointer(), anatomy->GetBufferPointer() + count, image->GetBufferPointer());
  const auto        posed = PosedSeeds(seeds, geometry, pose);
  const std::size_t nu = geometry.GetDetectorSize()[0];
  // The union of the footprints, each pixel once (seeds' footprints may overlap).
  std::vector<char> done(count, 0);
  for (const auto & s : posed)
  {
    const auto box = SeedFootprint(geometry, s);
    for (long j = box[1]; j <= box[3]; ++j)
    {
      for (long i = box[0]; i <= box[2]; ++i)
      {
        const std::size_t k = static_cast<std::size_t>(i) + nu * static_cast<std::size_t>(j);
        if (!done[k])
        {
          done[k] = 1;
          image->GetBufferPointer()[k] +=
            static_cast<float>(SeedPixelLineIntegral(geometry, posed, unsigned(i), unsigned(j), mu, samples));
        }
      }
    }
  }
  return image;
}
} // namespace lfdrr

#endif
