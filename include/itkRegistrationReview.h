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
#ifndef itkRegistrationReview_h
#define itkRegistrationReview_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"
#include "itkMarkerRegistration.h"
#include "itkProjectionGeometry.h"

#include <optional>
#include <string>
#include <vector>

namespace itk
{
class RadiographRegistration;

/** \class RegistrationReview
 * \brief The images and numbers of a registration's review sheet (`lfdrr register --review`), one View per
 * radiograph: what a person checks before acting on a pose.
 *
 * - Normalise(): an image made zero mean and unit standard deviation over the pixels the similarity used (the
 *   view's mask less its collimated borders, RadiographPreparation), so that a radiograph's line integrals and a
 *   DRR, whose scales differ, compare; the same affine map is applied to every pixel.
 * - Difference(): the normalised radiograph minus the normalised DRR; 0 at the pixels the similarity left out.
 * - Edges(): itk::CannyEdgeDetectionImageFilter on the image in pixel units (variance EdgeVariance pixels^2), its
 *   hysteresis thresholds the EdgeUpperQuantile-th quantile of the smoothed image's gradient magnitude and half of
 *   it, so that the edges do not depend on the image's scale.
 * - Checkerboard(): squares of `square` pixels, the first image's where (i / square + j / square) is even (pixel
 *   (0, 0) is the first image's).
 * - Orientation(): the patient's direction (LPS: L, R, P, A, H, F) at the four borders of an image shown as the
 *   tool shows DRRs (column i to the right along the detector's u, row j downwards along v).
 * - ScaleBarPixels(): how many detector pixels a length at the isocenter spans: the detector spacing divided by
 *   the magnification SID / SAD (the source's distances to the detector plane and to the isocenter's plane
 *   parallel to it).
 *
 * - Marks(): a markers registration's points on one view (the detection paired with each CT marker and its
 *   projection at the pose, fractional detector pixel indices) and MarkPixels() the pixels of a panel that draw them:
 *   a ring of MarkRadius panel pixels about each detection (found), a cross of arms MarkRadius about each projection
 *   (predicted), each flagged for a marker the registration found moved; the panel's pixel (x, y) shows detector
 *   pixel ((x + 0.5) nu / w - 0.5, (y + 0.5) nv / h - 0.5), so a panel scaled or binned from the detector maps the
 *   points the same way.
 *
 * Make() gathers them for one view of a registration after its Update(): the radiograph as the similarity
 * compared it (line integrals, RadiographRegistration::PrepareView), the DRRs at the initial pose
 * (RadiographRegistration::RenderDRR, the registration's own projector) and at the answer (the result's).
 *
 * \sa RadiographRegistration, RadiographPreparation
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RegistrationReview
{
public:
  using ImageType = Image<float, 2>;
  using MaskImageType = Image<unsigned char, 2>;
  using VectorType = ProjectionGeometry::VectorType;
  using UseType = std::vector<unsigned char>; //!< per pixel, row after row: non-zero where the similarity looked

  /** The Gaussian's variance (pixels^2) of Edges() and the quantile of the gradient magnitude above which an
   * edge starts (the hysteresis' upper threshold; the lower one is half of it). */
  static constexpr double EdgeVariance = 2.0;
  static constexpr double EdgeUpperQuantile = 0.9;
  /** A second letter is given to an oblique direction whose second-largest LPS component is at least this. */
  static constexpr double ObliqueComponent = 0.25;
  /** The scale bar's length at the isocenter (mm). */
  static constexpr double ScaleBarLength = 10.0;
  /** The radius (panel pixels) of a detection's ring and the arm of a projection's cross. */
  static constexpr int MarkRadius = 5;

  /** One CT marker on one view: the detection paired with it and its projection at the pose (fractional detector
   * pixel indices: i column, j row; none where it was not found or projects behind the source). */
  struct Mark
  {
    std::optional<MarkerRegistration::PixelType> found, predicted;
    bool                                         moved{ false };
  };
  /** The marks of view `view` of a markers registration's result, one per CT marker found or predicted there. */
  static std::vector<Mark>
  Marks(const MarkerRegistration::Result & result, unsigned int view);

  /** A panel pixel that draws a mark: a detection's ring (found) or a projection's cross, of a moved marker or not. */
  struct MarkPixel
  {
    int  x, y;
    bool found, moved;
  };
  /** The pixels, within the w x h panel, that draw `marks` of an nu x nv detector image (as the class description
   * says); the crosses after the rings, so that a cross on a ring shows. Throws when a size is 0. */
  static std::vector<MarkPixel>
  MarkPixels(const std::vector<Mark> & marks, unsigned int nu, unsigned int nv, int w, int h);

  /** (x - mean) / sd, mean and sd over the pixels where `use` is non-zero (empty: every pixel), applied to every
   * pixel; x - mean where the image is the same at every pixel used (sd 0). Throws when `use` does not fit the image
   * or uses no pixel. */
  static ImageType::Pointer
  Normalise(const ImageType * image, const UseType & use);

  /** Normalise(a) - Normalise(b) where `use` is non-zero, 0 elsewhere. Throws when the grids differ. */
  static ImageType::Pointer
  Difference(const ImageType * a, const ImageType * b, const UseType & use);

  /** The edges of `image` (1 on an edge, 0 elsewhere), as the class description says. */
  static MaskImageType::Pointer
  Edges(const ImageType * image);

  /** `a` and `b` in squares of `square` pixels, as the class description says. Throws when the grids differ or
   * `square` is 0. */
  static ImageType::Pointer
  Checkerboard(const ImageType * a, const ImageType * b, unsigned int square);

  /** The image's values mapped linearly to [0, 1] (its minimum to 0, its maximum to 1; a constant image to 0). */
  static ImageType::Pointer
  RescaleToUnitRange(const ImageType * image);

  /** The default square of the checkerboard: the detector's longer side / 8, at least 4 pixels (32 on 256^2). */
  static unsigned int
  DefaultCheckerboardSquare(const ProjectionGeometry & geometry);

  /** The letters of a direction in the CT's LPS frame: x+ L, x- R, y+ P, y- A, z+ H, z- F; the dominant axis' letter,
   * then the next largest axis' where its component is at least ObliqueComponent ("LP" at 45 degrees). */
  static std::string
  DirectionLetters(const VectorType & direction);

  /** The patient's side at each border of a detector image shown with column i to the right and row j downwards:
   * right +u, left -u, bottom +v, top -v. */
  struct Orientation
  {
    std::string left, right, top, bottom;
  };
  static Orientation
  OrientationOf(const ProjectionGeometry & geometry);

  /** Detector pixels (along u) that `millimetres` at the isocenter span: millimetres * (SID / SAD) / su, SID and SAD
   * measured along the detector's normal from the source to the detector plane and to the isocenter. */
  static double
  ScaleBarPixels(const ProjectionGeometry & geometry, double millimetres = ScaleBarLength);

  /** The gantry angle (degrees, [0, 360)) of the source about the patient's long axis through the isocenter, as
   * ProjectionGeometry::FromConventional places it (IEC 61217: 0 anterior, 90 the patient's left); a source out of
   * the axial plane is projected onto it. */
  static double
  GantryAngle(const ProjectionGeometry & geometry);

  /** One row of the sheet. The images are on the detector's grid; radiograph, DRRs and checkerboard normalised as
   * Normalise() says over `use`. */
  struct View
  {
    std::string            name;
    double                 gantry{ 0.0 };
    ImageType::Pointer     radiograph, startDRR, answerDRR, difference, checkerboard;
    MaskImageType::Pointer edges; //!< of the DRR at the answer
    UseType                use;
    Orientation            orientation;
    double                 scaleBarPixels{ 0.0 }; //!< ScaleBarLength at the isocenter
    unsigned int           square{ 0 };
    double                 similarity{ 0.0 }; //!< the result's, at the answer
    std::vector<Mark>      marks;             //!< a markers registration's, on the radiograph's grid (else none)
  };

  /** View `view` of a registration after its Update(); `square` 0: DefaultCheckerboardSquare. The marks are the
   * result's markers (RegistrationResult::markers) where it has them. */
  static View
  Make(const RadiographRegistration & registration, unsigned int view, unsigned int square = 0);
};
} // namespace itk

#endif
