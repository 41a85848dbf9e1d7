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
 *   isocenter, SID/SAD along the beam (source to detector plane over source to isocenter, from `geometry`), over
 *   the pixel spacing: w pixels. A seed is a short bar: its width, about a third of its length, sets the inner
 *   scale σ₁ = max(0.7, w / 6) pixels; the outer σ₂ = 3 σ₁. The response is G(σ₁) − G(σ₂) of the image made
 *   "markers bright" (the line integrals as they are with `lineIntegral` true; the negated intensities with false,
 *   markers being dark on a detector image), Gaussians by ITK's recursive filters with pixels outside `mask` set to
 *   the mask's mean before smoothing so that the collimator's edge gives no step.
 * - The noise: 1.4826 x the median absolute deviation of the response over the pixels inside the mask (a robust
 *   standard deviation: seeds and edges are few).
 * - Markers: strict local maxima over 3 x 3 whose response exceeds `noiseFactor` times the noise, inside the mask
 *   by at least 2 σ₂ (the border of the image counts as a mask edge), and blob-like: the smaller eigenvalue of the
 *   response's Hessian at least a fifth of the larger (a bone edge or the collimator is a ridge, not a blob).
 *   Sub-pixel by a quadratic fit over 3 x 3 (separable parabola, each offset clamped to half a pixel).
 * - At most `maximumCount`, strongest first, ties broken by (j, i): the same on every machine and thread count.
 *
 * Refused (one line): a null or empty image, a mask of another size, a noise factor that is not positive and finite,
 * a geometry whose detector size is not the image's.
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
  /** The smallest ratio of the response's Hessian eigenvalues (weaker over stronger curvature) of a marker: a
   * ridge (a bone edge, the collimator) has about 0. */
  static constexpr double MinimumBlobRatio = 0.2;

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
