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
  bool                any = false;
  for (std::size_t k = 0; k < count; ++k)
  {
    // Valid: in the mask, with the inner Gaussian's support nearly all in it.
    if (m[k] > 0.0 && m1[k] > 0.99 && m2[k] > 0.5)
    {
      response[k] = b1[k] / m1[k] - b2[k] / m2[k];
      valid[k] = 1;
      any = true;
    }
  }
  if (!any)
  {
    lfdrrExceptionMacro("marker detection: no pixel inside the mask");
  }
  // The noise, tile by tile (the detector's noise differs behind thick and thin anatomy): 1.4826 x the median
  // absolute deviation of the response over a tile's valid pixels, a standard deviation that markers and edges
  // hardly move; bilinear between tile centres, at least MinimumNoise.
  const long          tile = std::max<long>(16, static_cast<long>(std::ceil(NoiseTileSigmas * sigma2)));
  const long          tu = (nu + tile - 1) / tile, tv = (nv + tile - 1) / tile;
  std::vector<double> tileMedian(tu * tv, 0.0), tileNoise(tu * tv, -1.0);
  std::vector<double> values;
  for (long b = 0; b < tv; ++b)
  {
    for (long a = 0; a < tu; ++a)
    {
      values.clear();
      for (long j = b * tile; j < std::min(nv, (b + 1) * tile); ++j)
      {
        for (long i = a * tile; i < std::min(nu, (a + 1) * tile); ++i)
        {
          if (valid[j * nu + i])
          {
            values.push_back(response[j * nu + i]);
          }
        }
      }
      if (values.size() * 4 < static_cast<std::size_t>(tile * tile)) // a tile mostly outside the mask: its
      {                                                              // neighbours' noise
        continue;
      }
      const double median = Median(values);
      for (auto & v : values)
      {
        v = std::abs(v - median);
      }
      tileMedian[b * tu + a] = median;
      tileNoise[b * tu + a] = std::max(MinimumNoise, 1.4826 * Median(values));
    }
  }
  // Tiles without enough pixels take the largest noise of the others (conservative).
  double largest = MinimumNoise;
  for (const double v : tileNoise)
  {
    largest = std::max(largest, v);
  }
  for (auto & v : tileNoise)
  {
    v = v < 0.0 ? largest : v;
  }
  auto local = [&](const std::vector<double> & field, double i, double j) {
    const double x = std::max(0.0, std::min(tu - 1.0, (i + 0.5) / tile - 0.5));
    const double y = std::max(0.0, std::min(tv - 1.0, (j + 0.5) / tile - 0.5));
    const long   x0 = std::min(tu - 1, static_cast<long>(x)), y0 = std::min(tv - 1, static_cast<long>(y));
    const long   x1 = std::min(tu - 1, x0 + 1), y1 = std::min(tv - 1, y0 + 1);
    const double fx = x - x0, fy = y - y0;
    return (1 - fy) * ((1 - fx) * field[y0 * tu + x0] + fx * field[y0 * tu + x1]) +
           fy * ((1 - fx) * field[y1 * tu + x0] + fx * field[y1 * tu + x1]);
  };
  // The image smoothed at the inner scale (normalised), and its value at a fractional pixel (bilinear); NaN off the
  // valid pixels.
  std::vector<double> smooth(count, 0.0);
  for (std::size_t k = 0; k < count; ++k)
  {
    smooth[k] = valid[k] ? b1[k] / m1[k] : 0.0;
  }
  auto at = [&](double i, double j) {
    const long i0 = static_cast<long>(std::floor(i)), j0 = static_cast<long>(std::floor(j));
    if (i0 < 0 || j0 < 0 || i0 + 1 >= nu || j0 + 1 >= nv)
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const long k = j0 * nu + i0;
    if (!valid[k] || !valid[k + 1] || !valid[k + nu] || !valid[k + nu + 1])
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double fx = i - i0, fy = j - j0;
    return (1 - fy) * ((1 - fx) * smooth[k] + fx * smooth[k + 1]) +
           fy * ((1 - fx) * smooth[k + nu] + fx * smooth[k + nu + 1]);
  };
  // The blob test's window, R pixels about a maximum, and its least-squares sums: with N = 2R + 1 and m2, m4 the
  // means of x^2, x^4 over -R..R, the quadratic's d2/dx2 is 2 sum((x^2 - m2) f) / (N^2 (m4 - m2^2)), its d2/dxdy
  // sum(x y f) / (N^2 m2^2).
  const long   fit = std::max(1L, std::lround(0.5 * width));
  const double fitN = 2.0 * fit + 1.0;
  double       fitSecond = 0.0, fitFourthMoment = 0.0;
  for (long x = -fit; x <= fit; ++x)
  {
    fitSecond += static_cast<double>(x * x) / fitN;
    fitFourthMoment += static_cast<double>(x * x * x * x) / fitN;
  }
  const double fitFourth = fitN * fitN * (fitFourthMoment - fitSecond * fitSecond);
  const double fitCross = fitN * fitN * fitSecond * fitSecond;
  // The ring of the isolation test: beyond half the projected length and the inner Gaussian's reach.
  const double ring = 0.5 * width + 2.0 * sigma1;

  std::vector<RadiographMarker> found;
  for (long j = 1; j + 1 < nv; ++j)
  {
    for (long i = 1; i + 1 < nu; ++i)
    {
      const long k = j * nu + i;
      if (!valid[k])
      {
        continue;
      }
      const double r = response[k];
      const double median = local(tileMedian, i, j), noise = local(tileNoise, i, j);
      if (r <= median + noiseFactor * noise)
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
      // Blob, not ridge: the Hessian's eigenvalues (both negative at a maximum) of comparable size, the Hessian of
      // the least-squares quadratic over the (2R + 1)^2 pixels about it, R half the projected size: isotropic, where
      // 3 x 3 differences give an oblique ridge 0.16 and a seed seen side on, its top flat between two pixels, 0.1.
      if (i < fit || j < fit || i + fit >= nu || j + fit >= nv)
      {
        continue;
      }
      double sxx = 0.0, syy = 0.0, sxy = 0.0;
      bool   inside = true;
      for (long dj = -fit; dj <= fit && inside; ++dj)
      {
        for (long di = -fit; di <= fit; ++di)
        {
          const long q = k + dj * nu + di;
          if (!valid[q])
          {
            inside = false;
            break;
          }
          sxx += (di * di - fitSecond) * response[q];
          syy += (dj * dj - fitSecond) * response[q];
          sxy += di * dj * response[q];
        }
      }
      if (!inside)
      {
        continue;
      }
      const double rxx = 2.0 * sxx / fitFourth, ryy = 2.0 * syy / fitFourth, rxy = sxy / fitCross;
      const double mean = 0.5 * (rxx + ryy);
      const double spread = std::sqrt(0.25 * (rxx - ryy) * (rxx - ryy) + rxy * rxy);
      const double strong = mean - spread, weak = mean + spread; // strong <= weak; both < 0 for a blob
      if (!(weak < 0.0) || weak / strong < MinimumBlobRatio)
      {
        continue;
      }
      // Isolated: brighter than the ring about it in every direction. At 32 points p of a circle of radius rho
      // about it, the smoothed image's drop c(p) = s(x) - s(p) must be at least IsolationFraction of their mean,
      // less IsolationNoise noises: an edge, a corner or a larger object has ring points as bright as it (inside
      // the object), a seed has background all round. A ring that leaves the valid pixels is a marker too near the
      // mask's edge.
      bool         isolated = true;
      const double centre = smooth[k];
      double       drop[32];
      double       sum = 0.0;
      for (int a = 0; a < 32 && isolated; ++a)
      {
        const double angle = 3.14159265358979323846 * a / 16.0;
        drop[a] = centre - at(i + ring * std::cos(angle), j + ring * std::sin(angle));
        isolated = std::isfinite(drop[a]);
        sum += drop[a];
      }
      // Opposite points taken together: a background that slopes across the ring (a marker on the spine's or the
      // heart's edge) lowers the drop on one side as much as it raises it on the other, so that their mean is the
      // marker's alone; each point on its own must still lie below the centre (a corner's inside does not), or,
      // where the ring is a plane's (the drops their mean and first harmonic to within PlanarRingFraction of the
      // mean drop: a background that slopes more steeply than a faint seed is high, an end-on seed behind the
      // mediastinum), once that slope is taken out. A corner's or an edge's ring is a step, no plane.
      double cosine = 0.0, sine = 0.0;
      for (int a = 0; a < 32 && isolated; ++a)
      {
        const double angle = 3.14159265358979323846 * a / 16.0;
        cosine += drop[a] * std::cos(angle) / 16.0;
        sine += drop[a] * std::sin(angle) / 16.0;
      }
      const auto level = [&](int a) {
        const double angle = 3.14159265358979323846 * a / 16.0;
        return drop[a] - cosine * std::cos(angle) - sine * std::sin(angle);
      };
      bool planar = isolated;
      for (int a = 0; a < 32 && planar; ++a)
      {
        planar = std::abs(level(a) - sum / 32.0) <= PlanarRingFraction * sum / 32.0;
      }
      for (int a = 0; a < 16 && isolated; ++a)
      {
        const bool below = drop[a] >= -IsolationNoise * noise && drop[a + 16] >= -IsolationNoise * noise;
        isolated =
          0.5 * (drop[a] + drop[a + 16]) >= IsolationFraction * sum / 32.0 - IsolationNoise * noise &&
          (below || (planar && level(a) >= -IsolationNoise * noise && level(a + 16) >= -IsolationNoise * noise));
      }
      if (!isolated)
      {
        continue;
      }
      // Sub-pixel: the centroid of the response above a quarter of its height within the ring (point-symmetric for a
      // seed at any orientation, where a 3 x 3 fit is not).
      RadiographMarker marker;
      const double     half = median + 0.25 * (r - median);
      const long       reach = static_cast<long>(std::ceil(ring)) + 1;
      double           ci = i, cj = j; // the window's centre, moved to the centroid twice
      for (int pass = 0; pass < 3; ++pass)
      {
        double w = 0.0, wi = 0.0, wj = 0.0;
        for (long qj = j - reach; qj <= j + reach; ++qj)
        {
          for (long qi = i - reach; qi <= i + reach; ++qi)
          {
            const double dx = qi - ci, dy = qj - cj;
            if (qi < 0 || qj < 0 || qi >= nu || qj >= nv || dx * dx + dy * dy > ring * ring)
            {
              continue;
            }
            const long q = qj * nu + qi;
            if (valid[q] && response[q] > half)
            {
              const double weight = response[q] - half;
              w += weight;
              wi += weight * qi;
              wj += weight * qj;
            }
          }
        }
        if (w > 0.0)
        {
          ci = wi / w;
          cj = wj / w;
        }
      }
      marker.i = ci;
      marker.j = cj;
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
