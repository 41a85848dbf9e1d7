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
#include "itkRadiographMarkerDetector.h"
#include "itkLightFieldDRRCommon.h"
#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
namespace
{
// A normalised, sampled Gaussian of `sigma` pixels, truncated at 4 sigma.
std::vector<double>
Kernel(double sigma)
{
  const int           r = static_cast<int>(std::ceil(4.0 * sigma));
  std::vector<double> k(2 * r + 1);
  double              sum = 0.0;
  for (int x = -r; x <= r; ++x)
  {
    k[x + r] = std::exp(-0.5 * x * x / (sigma * sigma));
    sum += k[x + r];
  }
  for (auto & v : k)
  {
    v /= sum;
  }
  return k;
}

// Separable convolution of an nu x nv image (i fastest) with `k`, zero outside the image; rows in parallel, each
// pixel's sum in a fixed order (the same bits for any thread count).
std::vector<double>
Convolve(const std::vector<double> & in, long nu, long nv, const std::vector<double> & k, int threads)
{
  const long          r = static_cast<long>(k.size() / 2);
  std::vector<double> across(in.size()), out(in.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long j = 0; j < nv; ++j)
  {
    for (long i = 0; i < nu; ++i)
    {
      double s = 0.0;
      for (long t = std::max(-r, -i); t <= std::min(r, nu - 1 - i); ++t)
      {
        s += k[t + r] * in[j * nu + i + t];
      }
      across[j * nu + i] = s;
    }
  }
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long j = 0; j < nv; ++j)
  {
    for (long i = 0; i < nu; ++i)
    {
      double s = 0.0;
      for (long t = std::max(-r, -j); t <= std::min(r, nv - 1 - j); ++t)
      {
        s += k[t + r] * across[(j + t) * nu + i];
      }
      out[j * nu + i] = s;
    }
  }
  return out;
}

double
Median(std::vector<double> v)
{
  if (v.empty())
  {
    return 0.0;
  }
  const std::size_t half = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + half, v.end());
  return v[half];
}
} // namespace

double
RadiographMarkerDetector::ProjectedSizePixels(const ProjectionGeometry & geometry, double markerSizeMm)
{
  const auto   n = geometry.GetDetectorNormal();
  const auto & s = geometry.GetSourcePoint();
  const double sid = std::abs((geometry.GetDetectorCenter() - s) * n);
  const double sad = std::abs((geometry.GetIsocenter() - s) * n);
  const auto & spacing = geometry.GetDetectorSpacing();
  const double size = markerSizeMm > 0.0 ? markerSizeMm : DefaultMarkerSizeMm;
  return size * (sid / sad) / (0.5 * (spacing[0] + spacing[1]));
}

std::vector<RadiographMarker>
RadiographMarkerDetector::Detect(const ImageType * radiograph, const ProjectionGeometry & geometry, double markerSizeMm,
                                 bool lineIntegral, const MaskType * mask, double noiseFactor,
                                 unsigned int maximumCount)
{
  if (radiograph == nullptr || radiograph->GetBufferedRegion().GetNumberOfPixels() == 0)
  {
    lfdrrExceptionMacro("marker detection: no radiograph");
  }
  const auto size = radiograph->GetBufferedRegion().GetSize();
  const long nu = static_cast<long>(size[0]), nv = static_cast<long>(size[1]);
  if (static_cast<long>(geometry.GetDetectorSize()[0]) != nu || static_cast<long>(geometry.GetDetectorSize()[1]) != nv)
  {
    lfdrrExceptionMacro("marker detection: the radiograph has "
                        << nu << " x " << nv << " pixels, its geometry's detector " << geometry.GetDetectorSize()[0]
                        << " x " << geometry.GetDetectorSize()[1]);
  }
  if (mask != nullptr && mask->GetBufferedRegion().GetSize() != size)
  {
    lfdrrExceptionMacro("marker detection: the mask has " << mask->GetBufferedRegion().GetSize()[0] << " x "
                                                          << mask->GetBufferedRegion().GetSize()[1]
                                                          << " pixels, the radiograph " << nu << " x " << nv);
  }
  if (!std::isfinite(noiseFactor) || noiseFactor <= 0.0)
  {
    lfdrrExceptionMacro("marker detection: noise factor " << noiseFactor << " is not a positive number");
  }
  if (!std::isfinite(markerSizeMm))
  {
    lfdrrExceptionMacro("marker detection: marker size " << markerSizeMm << " mm is not a number");
  }
  const double width = ProjectedSizePixels(geometry, markerSizeMm);
  const double sigma1 = std::max(MinimumSigmaPixels, InnerSigmaFraction * width);
  const double sigma2 = OuterSigmaRatio * sigma1;
  const int    threads = std::max(1, static_cast<int>(MultiThreaderBase::GetGlobalDefaultNumberOfThreads()));

  // The image with markers bright, and the mask (1 inside).
  const std::size_t   count = static_cast<std::size_t>(nu * nv);
  const float *       pixel = radiograph->GetBufferPointer();
  std::vector<double> m(count, 1.0), b(count, 0.0);
  if (mask != nullptr)
  {
    for (std::size_t k = 0; k < count; ++k)
    {
      m[k] = mask->GetBufferPointer()[k] != 0 ? 1.0 : 0.0;
    }
  }
  double floor = std::numeric_limits<double>::infinity(); // the smallest positive intensity: log's floor
  if (!lineIntegral)
  {
    for (std::size_t k = 0; k < count; ++k)
    {
      if (pixel[k] > 0.0f && std::isfinite(pixel[k]))
      {
        floor = std::min(floor, static_cast<double>(pixel[k]));
      }
    }
    if (!std::isfinite(floor))
    {
      lfdrrExceptionMacro("marker detection: the radiograph has no positive intensity");
    }
  }
  for (std::size_t k = 0; k < count; ++k)
  {
    const double v = pixel[k];
    if (!std::isfinite(v))
    {
      m[k] = 0.0;
      continue;
    }
    // Detector intensities: -ln I, the line integral up to ln I0 (a constant the difference of Gaussians removes),
    // so that a marker's contrast does not depend on the anatomy in front of it.
    b[k] = (lineIntegral ? v : -std::log(std::max(v, floor))) * m[k];
  }
  // Normalised convolution: each Gaussian of the masked image over the Gaussian of the mask, so that the
  // collimator's edge and the image's border make no step.
  const auto          k1 = Kernel(sigma1), k2 = Kernel(sigma2);
  const auto          b1 = Convolve(b, nu, nv, k1, threads), m1 = Convolve(m, nu, nv, k1, threads);
  const auto          b2 = Convolve(b, nu, nv, k2, threads), m2 = Convolve(m, nu, nv, k2, threads);
  std::vector<double> response(count, 0.0);
  std::vector<char>   valid(count, 0);
  std::vector<double> inside;
  inside.reserve(count);
  for (std::size_t k = 0; k < count; ++k)
  {
    // Valid: in the mask, with the inner Gaussian's support nearly all in it.
    if (m[k] > 0.0 && m1[k] > 0.99 && m2[k] > 0.5)
    {
      response[k] = b1[k] / m1[k] - b2[k] / m2[k];
      valid[k] = 1;
      inside.push_back(response[k]);
    }
  }
  if (inside.empty())
  {
    lfdrrExceptionMacro("marker detection: no pixel inside the mask");
  }
  // The noise: 1.4826 x the median absolute deviation, a standard deviation that markers and edges hardly move.
  const double median = Median(inside);
  for (auto & v : inside)
  {
    v = std::abs(v - median);
  }
  double noise = 1.4826 * Median(inside);
  if (!(noise > 0.0))
  {
    noise = std::numeric_limits<double>::min();
  }
  const double threshold = median + noiseFactor * noise;

  std::vector<RadiographMarker> found;
  for (long j = 1; j + 1 < nv; ++j)
  {
    for (long i = 1; i + 1 < nu; ++i)
    {
      const long   k = j * nu + i;
      const double r = response[k];
      if (!valid[k] || r <= threshold)
      {
        continue;
      }
      bool maximum = true;
      for (long dj = -1; dj <= 1 && maximum; ++dj)
      {
        for (long di = -1; di <= 1; ++di)
        {
          const long q = k + dj * nu + di;
          if ((di != 0 || dj != 0) && (!valid[q] || response[q] >= r))
          {
            maximum = false;
            break;
          }
        }
      }
      if (!maximum)
      {
        continue;
      }
      // Blob, not ridge: the Hessian's eigenvalues (both negative at a maximum) of comparable size.
      const double rxx = response[k - 1] - 2.0 * r + response[k + 1];
      const double ryy = response[k - nu] - 2.0 * r + response[k + nu];
      const double rxy =
        0.25 * (response[k + nu + 1] - response[k + nu - 1] - response[k - nu + 1] + response[k - nu - 1]);
      const double mean = 0.5 * (rxx + ryy);
      const double spread = std::sqrt(0.25 * (rxx - ryy) * (rxx - ryy) + rxy * rxy);
      const double strong = mean - spread, weak = mean + spread; // strong <= weak; both < 0 for a blob
      if (!(weak < 0.0) || weak / strong < MinimumBlobRatio)
      {
        continue;
      }
      RadiographMarker marker;
      const double     di = 0.5 * (response[k - 1] - response[k + 1]) / rxx;
      const double     dj = 0.5 * (response[k - nu] - response[k + nu]) / ryy;
      marker.i = i + std::max(-0.5, std::min(0.5, std::isfinite(di) ? di : 0.0));
      marker.j = j + std::max(-0.5, std::min(0.5, std::isfinite(dj) ? dj : 0.0));
      marker.strength = (r - median) / noise;
      found.push_back(marker);
    }
  }
  std::sort(found.begin(), found.end(), [](const RadiographMarker & a, const RadiographMarker & b) {
    if (a.strength != b.strength)
    {
      return a.strength > b.strength;
    }
    return a.j != b.j ? a.j < b.j : a.i < b.i;
  });
  // One marker per blob: a maximum within the projected size of a stronger one is the same marker (a seed seen
  // along its length can give two).
  std::vector<RadiographMarker> markers;
  const double                  apart = std::max(2.0, width);
  for (const auto & candidate : found)
  {
    bool separate = true;
    for (const auto & kept : markers)
    {
      if (std::hypot(candidate.i - kept.i, candidate.j - kept.j) < apart)
      {
        separate = false;
        break;
      }
    }
    if (separate)
    {
      markers.push_back(candidate);
      if (markers.size() >= maximumCount)
      {
        break;
      }
    }
  }
  return markers;
}
} // namespace itk
