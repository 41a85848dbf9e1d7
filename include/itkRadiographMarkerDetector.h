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
#ifndef itkRadiographMarkerDetector_h
#define itkRadiographMarkerDetector_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"
#include "itkProjectionGeometry.h"

#include <vector>

namespace itk
{
/** A marker found on a radiograph. */
struct LightFieldDRR_EXPORT RadiographMarker
{
  double i{ 0.0 };        //!< fractional column index (ProjectionGeometry's i: 0 at the centre of column 0)
  double j{ 0.0 };        //!< fractional row index
  double strength{ 0.0 }; //!< its difference-of-Gaussians response over the noise estimate
};

/** \class RadiographMarkerDetector
 * \brief Markers (gold seeds, fiducials) on one radiograph, by a difference of Gaussians at their projected size.
 * Static functions, no instances (docs/CONVENTIONS.md, "Markers: detection").
 *
 * Detect():
 * - The projected size: `markerSizeMm` (DefaultMarkerSizeMm where <= 0) times the view's magnification at the
 *   isocenter, SID/SAD along the detector normal (source to detector plane over source to isocenter, from
 *   `geometry`), over the mean pixel spacing: w pixels (ProjectedSizePixels()).
 * - The image made "markers bright": the line integrals as they are with `lineIntegral` true; with false, detector
 *   intensities, -ln I (the line integral up to ln I0, a constant the difference removes; so that a marker's
 *   contrast does not depend on the anatomy in front of it).
 * - The response: G(s1) - G(s2) of that image, s1 = max(MinimumSigmaPixels, InnerSigmaFraction w), s2 =
 *   OuterSigmaRatio s1, sampled Gaussians truncated at 4 sigma, as normalised convolutions with `mask` (each Gaussian
 *   of the masked image over the Gaussian of the mask; null: every pixel), so that the collimator's edge and the
 *   image's border make no step. Pixels are used where the mask is set and the inner Gaussian's support lies in it.
 * - The noise, tile by tile (tiles of NoiseTileSigmas s2, 16 pixels at least; the noise differs behind thick and thin
 *   anatomy): 1.4826 x the median absolute deviation of the response, bilinear between tile centres, at least
 *   MinimumNoise.
 * - Markers: strict local maxima over 3 x 3 above the tile's median plus `noiseFactor` noises, that are
 *   - blob-like: the weaker eigenvalue of the response's Hessian (a least-squares quadratic over the pixels within
 *     w/2 about it) at least MinimumBlobRatio of the stronger (a ridge, an edge, has 0 or less);
 *   - isolated: at 32 points of a circle of radius w/2 + 2 s1 about it, the inner-smoothed image lies below it,
 *     less IsolationNoise noises, and each two opposite points by at least IsolationFraction of the mean drop on
 *     average, less IsolationNoise noises (an edge, a corner or an object larger than a marker has ring points as
 *     bright as it; a background sloping across the ring, a seed on the edge of the spine or the heart, cancels
 *     out in the pairs, and where the ring is a plane's (PlanarRingFraction) each point is tested with the slope
 *     taken out; a circle that leaves the used pixels is too near the mask).
 * - Sub-pixel: the centroid of the response above a quarter of its height within that circle (point-symmetric for a
 *   seed at any orientation).
 * - One marker per blob (a weaker maximum within max(2, w) pixels of a stronger one is dropped); at most
 *   `maximumCount`, strongest first, ties broken by (j, i): the same on every machine and thread count (rows are
 *   convolved in parallel, each pixel's sum in a fixed order; the threads are ITK's global default).
 * - `strength` is the height over the tile's median in noises. At the default 4 noises a 256 x 256 radiograph with
 *   a kV detector's noise also gives a few noise maxima (below 6 noises in the tests); the pairing takes markers
 *   by their layout.
 *
 * Refused (one line, beginning "marker detection"): a null or empty image, a mask of another size, a noise factor
 * that is not positive and finite, a geometry whose detector size is not the image's, intensities with no positive
 * pixel, a mask with no usable pixel.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RadiographMarkerDetector
{
public:
  using ImageType = Image<float, 2>;
  using MaskType = Image<unsigned char, 2>;

  /** The marker size assumed where none is known (mm): a 1 mm x 3 mm gold seed's length. */
  static constexpr double       DefaultMarkerSizeMm = 3.0;
  static constexpr double       DefaultNoiseFactor = 4.0;
  static constexpr unsigned int DefaultMaximumCount = 32;
  /** The inner Gaussian's sigma: this fraction of the projected marker size, at least MinimumSigmaPixels. */
  static constexpr double InnerSigmaFraction = 0.2;
  static constexpr double MinimumSigmaPixels = 0.7;
  /** The outer Gaussian's sigma over the inner one's. */
  static constexpr double OuterSigmaRatio = 2.0;
  /** The smallest ratio of the response's Hessian eigenvalues (weaker over stronger curvature) of a marker, the
   * Hessian of the least-squares quadratic over the (2R + 1)^2 pixels about it, R half the projected size rounded
   * (1 at least): a ridge (a bone edge, the collimator) has 0 or less at any angle, a 1 mm x 3 mm seed seen side on
   * 0.18 or more at any sub-pixel position; about half that, so that the noise does not take a seed below it. */
  static constexpr double MinimumBlobRatio = 0.1;
  /** The noise is estimated tile by tile, tiles of this many outer sigmas (16 pixels at least). */
  static constexpr double NoiseTileSigmas = 12.0;
  /** The smallest noise assumed (the response's units: line integral), so that a noiseless DRR has a scale. */
  static constexpr double MinimumNoise = 1e-3;
  /** A marker's response falls below this fraction of its height all round a ring half its projected size plus two
   * inner sigmas away: edges and corners, whose response goes on along them, are not markers. */
  static constexpr double IsolationFraction = 0.5;
  /** ... plus this many noise sigmas, so that the noise on the ring does not reject a faint marker. An edge as
   * strong as the marker still fails: 0.5 r + 2 noise < r above the 4-noise threshold. */
  static constexpr double IsolationNoise = 1.0;
  /** A ring is a plane's (a sloping background) where its drops differ from their mean and first harmonic by at
   * most this fraction of the mean drop; then each point need only lie below the marker once the slope is taken
   * out (a corner's or an edge's ring is a step, far from a plane). */
  static constexpr double PlanarRingFraction = 0.25;

  /** The markers of `radiograph` (pixels (i, j) of `geometry`'s detector), strongest first. */
  static std::vector<RadiographMarker>
  Detect(const ImageType * radiograph, const ProjectionGeometry & geometry, double markerSizeMm, bool lineIntegral,
         const MaskType * mask = nullptr, double noiseFactor = DefaultNoiseFactor,
         unsigned int maximumCount = DefaultMaximumCount);

  /** The projected marker width in pixels for a marker of `markerSizeMm` at the isocenter of `geometry`:
   * markerSizeMm x SID/SAD over the mean pixel spacing. */
  static double
  ProjectedSizePixels(const ProjectionGeometry & geometry, double markerSizeMm);
};
} // namespace itk

#endif
