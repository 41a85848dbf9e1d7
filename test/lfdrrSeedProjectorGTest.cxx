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
// The analytic seed projector (lfdrrSeedProjector.h) against brute force: chords against points counted along the
// ray, a pixel's transmission against a finer grid of marched rays, and the detector's integral of the chord against
// the seed's volume integral of the projection's Jacobian.
#include "lfdrrSeedProjector.h"

#include "gtest/gtest.h"

#include <random>

namespace
{
using itk::ProjectionGeometry;
using lfdrr::GoldSeed;

ProjectionGeometry::Pointer
Geometry(double gantry = 0.0)
{
  return ProjectionGeometry::FromConventional(
    1000, 1500, gantry, ProjectionGeometry::PointType(0.0), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
}

bool
Inside(const itk::Point<double, 3> & p, const GoldSeed & s)
{
  itk::Vector<double, 3> a = s.axis;
  a.Normalize();
  const itk::Vector<double, 3> r = p - s.centre;
  const double                 t = r * a;
  return std::abs(t) <= 0.5 * s.length && r.GetSquaredNorm() - t * t <= 0.25 * s.diameter * s.diameter;
}

// The chord by counting: midpoints of steps of h along the ray over [t0 - 2, t0 + 2] about the point nearest the
// centre (the seed's bounding sphere has a radius under 1.6 mm), those inside times h.
double
MarchedChord(const itk::Point<double, 3> & from, const itk::Vector<double, 3> & d, const GoldSeed & s, double h)
{
  const double t0 = (s.centre - from) * d;
  const long   steps = std::lround(4.0 / h);
  long         inside = 0;
  for (long k = 0; k < steps; ++k)
  {
    inside += Inside(from + d * (t0 - 2.0 + (k + 0.5) * h), s) ? 1 : 0;
  }
  return inside * h;
}

std::vector<GoldSeed>
SomeSeeds()
{
  std::vector<GoldSeed> seeds(4);
  seeds[0].centre[0] = 0.3;
  seeds[0].centre[1] = 0.2;
  seeds[0].centre[2] = -0.1;
  seeds[0].axis[0] = 0.3;
  seeds[0].axis[1] = 0.5;
  seeds[0].axis[2] = 0.8;
  // Along the AP beam (y), the ends facing the source; across it (x); and a 0.8 mm seed askew.
  seeds[1].axis[0] = 0;
  seeds[1].axis[1] = 1;
  seeds[1].axis[2] = 0;
  seeds[1].centre[0] = 4;
  seeds[2].axis[0] = 1;
  seeds[2].axis[1] = 0;
  seeds[2].axis[2] = 0;
  seeds[2].centre[2] = 5;
  seeds[3].axis[0] = -0.7;
  seeds[3].axis[1] = 0.2;
  seeds[3].axis[2] = 0.4;
  seeds[3].diameter = 0.8;
  seeds[3].centre[0] = -5;
  seeds[3].centre[1] = 3;
  return seeds;
}
} // namespace

// 300 rays from the AP source at points within 2 mm of four seeds (oblique, along the beam, across it, 0.8 mm):
// the exact chord within 2 h of the count of midpoints inside along the ray at steps h = 2e-5 mm (the chord of a
// convex body is one interval; each of its ends is found to h / 2).
TEST(SeedProjector, ChordAgainstPointsCountedAlongTheRay)
{
  const auto                             g = Geometry();
  const auto                             seeds = SomeSeeds();
  std::mt19937_64                        random(7);
  std::uniform_real_distribution<double> aim(-2.0, 2.0);
  constexpr double                       h = 2e-5;
  int                                    hits = 0;
  double                                 worst = 0.0;
  for (int r = 0; r < 300; ++r)
  {
    const GoldSeed &      s = seeds[r % seeds.size()];
    itk::Point<double, 3> target = s.centre;
    for (unsigned int d = 0; d < 3; ++d)
    {
      target[d] += aim(random) * (d == 1 ? 1.0 : 0.6);
    }
    itk::Vector<double, 3> d = target - g->GetSourcePoint();
    d.Normalize();
    const double exact = lfdrr::SeedChordLength(g->GetSourcePoint(), d, 2000.0, s);
    const double counted = MarchedChord(g->GetSourcePoint(), d, s, h);
    EXPECT_NEAR(exact, counted, 2 * h) << "ray " << r;
    worst = std::max(worst, std::abs(exact - counted));
    hits += exact > 0.1 ? 1 : 0;
  }
  std::cout << hits << " of 300 rays through a seed, worst difference " << worst << " mm" << std::endl;
  EXPECT_GT(hits, 80);
  // A segment that stops short of the seed has no chord; one that ends inside it, the part before its end.
  itk::Vector<double, 3> d = seeds[1].centre - g->GetSourcePoint();
  const double           toCentre = d.GetNorm();
  d.Normalize();
  const double slant = 1.0 / std::abs(d[1]); // the ray runs along the seed's axis but for this cosine
  EXPECT_EQ(lfdrr::SeedChordLength(g->GetSourcePoint(), d, toCentre - 2.0, seeds[1]), 0.0);
  EXPECT_NEAR(lfdrr::SeedChordLength(g->GetSourcePoint(), d, toCentre, seeds[1]), 1.5 * slant, 1e-9);
  EXPECT_NEAR(lfdrr::SeedChordLength(g->GetSourcePoint(), d, 2000.0, seeds[1]), 3.0 * slant, 1e-9);
}

// A pixel's line integral (32 x 32 sub-rays of exact chords) against brute force: the mean transmission over 40 x 40
// sub-rays of chords counted at steps of 2e-4 mm, on six pixels of the oblique seed's footprint: the darkest (mostly
// behind the seed) and five it covers in part. The two agree within 1e-3 in transmission (the counted chords' 4e-4 mm
// is 0.35 % of it, the two grids' sampling of the seed's edge the rest). Outside the footprint the image is the
// anatomy's, unchanged.
TEST(SeedProjector, PixelAgainstABruteForceIntegralOverItsArea)
{
  const auto                  g = Geometry();
  const std::vector<GoldSeed> seed = { SomeSeeds()[0] };
  const double                mu = lfdrr::GoldExcessAttenuation60keV;
  EXPECT_NEAR(mu, 8.7275, 1e-4);
  auto anatomy = lfdrr::DetectorImageType::New();
  g->SetDetectorGridOf(anatomy.GetPointer());
  anatomy->SetRegions(anatomy->GetLargestPossibleRegion());
  anatomy->Allocate();
  anatomy->FillBuffer(2.0f);
  const auto image = lfdrr::AddSeedLineIntegrals(anatomy, *g, { { 0, 0, 0, 0, 0, 0 } }, seed);
  const auto box = lfdrr::SeedFootprint(*g, seed[0]);
  ASSERT_LE(box[0], box[2]);
  // Six pixels by brute force (all of the footprint's take half a minute): the darkest and those nearest
  // transmissions 0.1, 0.3, 0.5, 0.7 and 0.9.
  std::vector<std::array<long, 2>> chosen(6);
  std::vector<double>              distance(6, std::numeric_limits<double>::infinity());
  for (long j = box[1]; j <= box[3]; ++j)
  {
    for (long i = box[0]; i <= box[2]; ++i)
    {
      const double p = image->GetPixel({ { i, j } }) - 2.0;
      const double fast = lfdrr::SeedPixelLineIntegral(*g, seed, unsigned(i), unsigned(j));
      EXPECT_NEAR(p, fast, 1e-5);
      const double goals[6] = { 0.0, 0.1, 0.3, 0.5, 0.7, 0.9 };
      for (int c = 0; c < 6; ++c)
      {
        const double off = c == 0 ? -fast : std::abs(std::exp(-fast) - goals[c]);
        if (off < distance[c])
        {
          distance[c] = off;
          chosen[c] = { { i, j } };
        }
      }
    }
  }
  double worst = 0.0;
  for (const auto & ij : chosen)
  {
    const long    i = ij[0], j = ij[1];
    const double  fast = lfdrr::SeedPixelLineIntegral(*g, seed, unsigned(i), unsigned(j));
    constexpr int n = 40;
    double        transmitted = 0.0;
    for (int b = 0; b < n; ++b)
    {
      for (int a = 0; a < n; ++a)
      {
        itk::Vector<double, 3> d =
          g->GetPixelCenter(i - 0.5 + (a + 0.5) / n, j - 0.5 + (b + 0.5) / n) - g->GetSourcePoint();
        d.Normalize();
        transmitted += std::exp(-mu * MarchedChord(g->GetSourcePoint(), d, seed[0], 2e-4));
      }
    }
    transmitted /= n * n;
    EXPECT_NEAR(std::exp(-fast), transmitted, 1e-3) << "pixel " << i << ", " << j;
    worst = std::max(worst, std::abs(std::exp(-fast) - transmitted));
    std::cout << "pixel " << i << ", " << j << ": transmission " << std::exp(-fast) << ", by brute force "
              << transmitted << std::endl;
  }
  std::cout << "worst difference in transmission " << worst << std::endl;
  EXPECT_GT(-distance[0], 1.0); // a pixel mostly behind the seed
  EXPECT_LT(distance[3], 0.05); // and one half
  for (long i = 0; i < 256; ++i)
  {
    for (long j : { 0L, box[1] - 1, box[3] + 1, 255L })
    {
      EXPECT_EQ(image->GetPixel({ { i, j } }), 2.0f);
    }
  }
}

// The detector's integral of the chord, sum over pixels of the pixel's area times its mean chord (32 x 32 sub-rays),
// against the seed's volume integral of SID_n^2 / (r^2 cos^3 theta) (a volume element at distance r from the source,
// theta off the detector's normal, SID_n the source's distance to the detector plane: dA = SID_n^2 dOmega /
// cos^3 theta, dV = r^2 dr dOmega), by the midpoint rule in the seed's cylindrical coordinates (200^3): within
// 2e-4 relative, for an oblique seed at the isocenter and at 40 mm off it, in the AP and a 30 degree view, posed.
TEST(SeedProjector, DetectorIntegralAgainstTheSeedsVolume)
{
  for (const double gantry : { 0.0, 30.0 })
  {
    const auto g = Geometry(gantry);
    for (const double off : { 0.0, 40.0 })
    {
      GoldSeed s = SomeSeeds()[0];
      s.centre[2] += off;
      s.centre[0] -= 0.5 * off;
      const ProjectionGeometry::PoseType pose{ { 2, -3, 1, 5, -4, 10 } };
      const auto                         posed = lfdrr::PosedSeeds({ s }, *g, pose);
      // The detector side.
      const auto    box = lfdrr::SeedFootprint(*g, posed[0]);
      const double  area = g->GetDetectorSpacing()[0] * g->GetDetectorSpacing()[1];
      double        detector = 0.0;
      constexpr int n = 32;
      for (long j = box[1]; j <= box[3]; ++j)
      {
        for (long i = box[0]; i <= box[2]; ++i)
        {
          double sum = 0.0;
          for (int b = 0; b < n; ++b)
          {
            for (int a = 0; a < n; ++a)
            {
              sum += lfdrr::SeedsChordOfRay(*g, posed, i - 0.5 + (a + 0.5) / n, j - 0.5 + (b + 0.5) / n);
            }
          }
          detector += area * sum / (n * n);
          if (i == box[0] || i == box[2] || j == box[1] || j == box[3])
          {
            EXPECT_EQ(sum, 0.0) << "the footprint's border pixel " << i << ", " << j;
          }
        }
      }
      // The volume side, in the posed seed's own axes (e1, e2 across, a along).
      itk::Vector<double, 3> a = posed[0].axis;
      a.Normalize();
      itk::Vector<double, 3> other(0.0);
      other[std::abs(a[0]) < 0.9 ? 0 : 1] = 1.0;
      itk::Vector<double, 3> e1 = itk::CrossProduct(a, other);
      e1.Normalize();
      const itk::Vector<double, 3> e2 = itk::CrossProduct(a, e1);
      const auto                   normal = g->GetDetectorNormal();
      const double                 sid = std::abs((g->GetDetectorOrigin() - g->GetSourcePoint()) * normal);
      constexpr int                m = 200;
      const double                 R = 0.5 * s.diameter, L = s.length;
      double                       volume = 0.0;
      for (int kr = 0; kr < m; ++kr)
      {
        const double rho = R * (kr + 0.5) / m;
        for (int kp = 0; kp < m; ++kp)
        {
          const double phi = 2.0 * itk::Math::pi * (kp + 0.5) / m;
          for (int kz = 0; kz < m; ++kz)
          {
            const double                z = L * ((kz + 0.5) / m - 0.5);
            const itk::Point<double, 3> x =
              posed[0].centre + a * z + e1 * (rho * std::cos(phi)) + e2 * (rho * std::sin(phi));
            const itk::Vector<double, 3> q = x - g->GetSourcePoint();
            const double                 r2 = q.GetSquaredNorm();
            const double                 cosTheta = std::abs(q * normal) / std::sqrt(r2);
            volume += sid * sid / (r2 * cosTheta * cosTheta * cosTheta) * rho;
          }
        }
      }
      volume *= (R / m) * (2.0 * itk::Math::pi / m) * (L / m);
      std::cout << "gantry " << gantry << ", " << off << " mm off: detector " << detector << " mm^3, volume " << volume
                << " mm^3 (" << (detector / volume - 1.0) << ")" << std::endl;
      EXPECT_NEAR(detector / volume, 1.0, 2e-4);
    }
  }
}
