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
#ifndef lfdrrTestUtilities_h
#define lfdrrTestUtilities_h

// Helpers shared by the tests: small volumes, the analytic chord of a box, image comparison.
#include "itkImage.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace lfdrr_test
{
// The description of what `f` throws; empty when it throws nothing (which the caller reports as a failure).
inline std::string
Refusal(const std::function<void()> & f)
{
  try
  {
    f();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return {};
}

using VolumeType = itk::Image<float, 3>;
using DRRType = itk::Image<float, 2>;
using PointType = itk::Point<double, 3>;

/** A volume of `size` voxels filled with `background`. */
inline VolumeType::Pointer
MakeVolume(const VolumeType::SizeType & size, const VolumeType::SpacingType & spacing,
           const VolumeType::PointType & origin, const VolumeType::DirectionType & direction, float background = 0.0f)
{
  auto image = VolumeType::New();
  image->SetRegions(VolumeType::RegionType(size));
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  image->FillBuffer(background);
  return image;
}

/** Sets the voxels with index in [lo, hi) (per axis) to `value`. */
inline void
FillBox(VolumeType * image, const int lo[3], const int hi[3], float value)
{
  itk::ImageRegionIteratorWithIndex<VolumeType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & idx = it.GetIndex();
    bool         inside = true;
    for (int d = 0; d < 3; ++d)
    {
      inside = inside && idx[d] >= lo[d] && idx[d] < hi[d];
    }
    if (inside)
    {
      it.Set(value);
    }
  }
}

/** Length (mm) of the half-line from s through p inside the oriented box made of the voxels with index in
 * [lo, hi): the slab method in the box's own frame, whose axes are the image's direction columns. */
inline double
BoxChord(const VolumeType * image, const int lo[3], const int hi[3], const PointType & s, const PointType & p)
{
  const auto & dir = image->GetDirection();
  const auto & sp = image->GetSpacing();
  const auto & org = image->GetOrigin();
  double       tMin = 0.0;
  double       tMax = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    // Coordinate along the a-th image axis (mm), measured from the origin.
    double sa = 0.0;
    double da = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      sa += dir[c][a] * (s[c] - org[c]);
      da += dir[c][a] * (p[c] - s[c]);
    }
    const double low = (lo[a] - 0.5) * sp[a];
    const double high = (hi[a] - 0.5) * sp[a];
    if (da == 0.0)
    {
      if (sa < low || sa >= high)
      {
        return 0.0;
      }
      continue;
    }
    double t0 = (low - sa) / da;
    double t1 = (high - sa) / da;
    if (t0 > t1)
    {
      std::swap(t0, t1);
    }
    tMin = std::max(tMin, t0);
    tMax = std::min(tMax, t1);
  }
  if (!(tMax > tMin))
  {
    return 0.0;
  }
  return (tMax - tMin) * (p - s).GetNorm();
}

/** Normalised cross-correlation (the CC of docs/CONVENTIONS.md §6) of two images of the same size. */
template <typename TImage>
double
NCC(const TImage * a, const TImage * b)
{
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  const auto * pa = a->GetBufferPointer();
  const auto * pb = b->GetBufferPointer();
  double       ma = 0, mb = 0;
  for (size_t k = 0; k < n; ++k)
  {
    ma += pa[k];
    mb += pb[k];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t k = 0; k < n; ++k)
  {
    sab += (pa[k] - ma) * (pb[k] - mb);
    saa += (pa[k] - ma) * (pa[k] - ma);
    sbb += (pb[k] - mb) * (pb[k] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/** The folder of the real CT volumes: LFDRR_DATA_DIR, else the configured default. */
inline std::string
DataDir()
{
  if (const char * env = std::getenv("LFDRR_DATA_DIR"))
  {
    return env;
  }
#ifdef LFDRR_DEFAULT_DATA_DIR
  return LFDRR_DEFAULT_DATA_DIR;
#else
  return "../shared/data";
#endif
}

/** True under CI, where missing data must fail rather than skip. */
inline bool
UnderCI()
{
  const char * ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

/** The path of a data file in `var`, or a failure (under CI) or a skip (elsewhere) when it is missing. */
#define LFDRR_REQUIRE_DATA(var, name)                                                                                  \
  const std::string var = lfdrr_test::DataDir() + "/" + (name);                                                        \
  {                                                                                                                    \
    struct stat st_;                                                                                                   \
    if (::stat(var.c_str(), &st_) != 0)                                                                                \
    {                                                                                                                  \
      if (lfdrr_test::UnderCI())                                                                                       \
      {                                                                                                                \
        FAIL() << "missing test data " << var << " (set LFDRR_DATA_DIR)";                                              \
      }                                                                                                                \
      GTEST_SKIP() << "missing test data " << var;                                                                     \
    }                                                                                                                  \
  }

/** What a collimated detector counts of line integrals p: `photons` exp(-p) times `transmission` in bands of the
 * given widths (left, right, top, bottom), Poisson noise (seeded), then a Gaussian blur of `sigma` pixels
 * (separable, truncated at 4 sigma, clamped at the image edges). The collimator tests' simple detector; the
 * registration test bench's fuller one is lfdrrDetectorSimulator.h. */
inline DRRType::Pointer
CollimatedCounts(const DRRType * p, const std::array<unsigned int, 4> & bands, double transmission, double photons,
                 double sigma, unsigned int seed)
{
  const unsigned int  nu = p->GetBufferedRegion().GetSize(0), nv = p->GetBufferedRegion().GetSize(1);
  std::mt19937        rng(seed);
  std::vector<double> counts(nu * nv);
  for (unsigned int j = 0; j < nv; ++j)
  {
    for (unsigned int i = 0; i < nu; ++i)
    {
      const bool   band = i < bands[0] || i >= nu - bands[1] || j < bands[2] || j >= nv - bands[3];
      const double mean = photons * std::exp(-p->GetBufferPointer()[i + j * nu]) * (band ? transmission : 1.0);
      counts[i + j * nu] = std::poisson_distribution<int>(mean)(rng);
    }
  }
  const int           radius = static_cast<int>(std::ceil(4 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  double              sum = 0;
  for (int k = -radius; k <= radius; ++k)
  {
    sum += kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  }
  for (auto & w : kernel)
  {
    w /= sum;
  }
  auto blur = [&](std::vector<double> & image, bool alongRows) {
    std::vector<double> out(image.size(), 0.0);
    for (int j = 0; j < static_cast<int>(nv); ++j)
    {
      for (int i = 0; i < static_cast<int>(nu); ++i)
      {
        for (int k = -radius; k <= radius; ++k)
        {
          const int ii = alongRows ? std::min(std::max(i + k, 0), static_cast<int>(nu) - 1) : i;
          const int jj = alongRows ? j : std::min(std::max(j + k, 0), static_cast<int>(nv) - 1);
          out[i + j * nu] += kernel[k + radius] * image[ii + jj * nu];
        }
      }
    }
    image = out;
  };
  blur(counts, true);
  blur(counts, false);
  auto image = DRRType::New();
  image->CopyInformation(p);
  image->SetRegions(p->GetBufferedRegion());
  image->Allocate();
  std::copy(counts.begin(), counts.end(), image->GetBufferPointer());
  return image;
}

/** `count` poses (tx, ty, tz mm, rx, ry, rz degrees) with components drawn uniformly from +/-`range`, seeded. */
inline std::vector<std::array<double, 6>>
RandomPoses(unsigned int seed, int count, double range)
{
  std::mt19937                           rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::array<double, 6>>     poses(count);
  for (auto & pose : poses)
  {
    for (auto & p : pose)
    {
      p = range * unit(rng);
    }
  }
  return poses;
}

/** Output folder for test files. */
inline std::string
OutputDir()
{
  const char * dir = std::getenv("ITK_TEST_OUTPUT_DIR");
  return dir ? dir : ".";
}
} // namespace lfdrr_test

#endif
