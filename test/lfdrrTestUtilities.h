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
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace lfdrr_test
{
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

/** Output folder for test files. */
inline std::string
OutputDir()
{
  const char * dir = std::getenv("ITK_TEST_OUTPUT_DIR");
  return dir ? dir : ".";
}
} // namespace lfdrr_test

#endif
