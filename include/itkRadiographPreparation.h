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
#ifndef itkRadiographPreparation_h
#define itkRadiographPreparation_h

#include "LightFieldDRRExport.h"
#include "itkCTRegion.h"
#include "itkImage.h"
#include "itkImageMaskSpatialObject.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographRegistrationEnums.h"

#include <array>
#include <string>
#include <vector>

namespace itk
{
/** \class RadiographPreparation
 * \brief Makes a radiograph the fixed image of a 2D-3D registration: intensities to line integrals, collimated
 * borders and the mask left out, binned for a pyramid level, laid on the detector plane.
 *
 * The chain, for one view (Update(), then GetOutput()):
 * -# with RadiographType Intensity, the pixels are converted to line integrals \f$p = -\ln(I / I_0)\f$
 *    (RadiographToLineIntegralImageFilter; I0 given, or 0: estimated), the quantity a DRR renders
 *    (Beer-Lambert); line integrals are taken as they are;
 * -# the pixels used are the mask's non-zero ones (none: every pixel) less, with Collimator on (the default),
 *    the collimated borders that CollimatorMaskImageFilter finds in the line integrals: neither enters the
 *    similarity;
 * -# the fixed image is the line integrals on a one-slice 3-D image on the detector plane (MakeFixedImage), with
 *    an ImageMaskSpatialObject of the used pixels where some pixel is left out.
 *
 * Bin() makes a coarse level of the image pyramid (RegistrationPyramid) from a prepared view: block means of
 * factor x factor pixels, summed in a fixed order, on the geometry ProjectionGeometry::MakeBinned gives; a block
 * is used only if all its pixels are, so that a collimated border or a mask's edge does not leak into the coarse
 * similarity.
 *
 * Refusals are one line that begins with the radiograph's Name ("the radiograph" when none is set).
 *
 * \sa RadiographRegistration, RadiographToLineIntegralImageFilter, CollimatorMaskImageFilter
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RadiographPreparation : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RadiographPreparation);

  using Self = RadiographPreparation;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RadiographPreparation, Object);

  using RadiographType = Image<float, 2>;
  using MaskImageType = Image<unsigned char, 2>;
  using FixedImageType = Image<float, 3>;
  using FixedMaskType = ImageMaskSpatialObject<3>;
  using RadiographEnum = RadiographRegistrationEnums::Radiograph;

  /** What a view gives the registration's metric: its radiograph as line integrals on a one-slice 3-D image on
   * the detector plane (the fixed image) and its mask on that grid (null: every pixel), with what the chain
   * found: the conversion's I0 (0 for line integrals), the pixels used and the collimated borders (left, right,
   * top, bottom, pixels). */
  struct PreparedView
  {
    ProjectionGeometry::ConstPointer geometry;
    FixedImageType::Pointer          fixed;
    FixedMaskType::Pointer           mask;
    RadiographType::ConstPointer     lineIntegrals; //!< the radiograph as line integrals, 2-D
    std::vector<unsigned char>       use;           //!< per pixel: non-zero where it enters the similarity
    double                           i0{ 0.0 };
    SizeValueType                    usedPixels{ 0 };
    std::array<unsigned int, 4>      collimatorBorders{ { 0, 0, 0, 0 } };
  };

  /** The radiograph, on its geometry's detector grid. */
  itkSetConstObjectMacro(Radiograph, RadiographType);
  itkGetConstObjectMacro(Radiograph, RadiographType);
  itkSetConstObjectMacro(Geometry, ProjectionGeometry);
  itkGetConstObjectMacro(Geometry, ProjectionGeometry);
  /** Non-zero = use; none (the default): every pixel. */
  itkSetConstObjectMacro(Mask, MaskImageType);
  itkGetConstObjectMacro(Mask, MaskImageType);
  /** What the refusals call the radiograph (its file name, say); empty: "the radiograph". */
  itkSetStringMacro(Name);
  itkGetStringMacro(Name);
  itkSetEnumMacro(RadiographType, RadiographEnum);
  itkGetEnumMacro(RadiographType, RadiographEnum);
  /** The unattenuated intensity of Intensity radiographs; 0 (the default): estimated from the radiograph. */
  itkSetMacro(I0, double);
  itkGetConstMacro(I0, double);
  /** Find collimated borders and leave them out (default on). */
  itkSetMacro(Collimator, bool);
  itkGetConstMacro(Collimator, bool);
  itkBooleanMacro(Collimator);

  /** A region drawn on the radiograph, in pixel coordinates (pixel (i, j) is centred at (i, j)): two points are the
   * rectangle x0,y0 to x1,y1 (pixels whose centres lie inside, edges included), three or more a polygon (pixels
   * whose centres lie inside, by the even-odd rule). Empty: every pixel. */
  using ROIType = std::vector<std::array<double, 2>>;
  /** "x0,y0,x1,y1" (a rectangle) or "x,y;x,y;x,y[;...]" (a polygon); throws "<what> '<text>': ..." otherwise. */
  static ROIType
  ParseROI(const std::string & text, const std::string & what = "--roi");
  /** Throws "<what>: ..." unless every point of the ROI lies on the detector (-1/2 to n - 1/2 per axis). */
  static void
  VerifyROI(const ROIType & roi, const ProjectionGeometry & geometry, const std::string & what = "--roi");
  /** The ROI's pixels on the detector (1 inside; row-major); every pixel for an empty ROI. */
  static std::vector<unsigned char>
  ROIPixels(const ROIType & roi, const ProjectionGeometry & geometry);

  /** The view's region drawn on the radiograph (empty: every pixel); refused at Update() if off the detector. */
  void
  SetROI(const ROIType & roi)
  {
    m_ROI = roi;
    this->Modified();
  }
  const ROIType &
  GetROI() const
  {
    return m_ROI;
  }
  /** The CT region registered: with a box, only its shadow on this view (CTRegion::ShadowOnDetector) is compared. */
  void
  SetCTRegion(const CTRegion & region)
  {
    m_CTRegion = region;
    this->Modified();
  }
  const CTRegion &
  GetCTRegion() const
  {
    return m_CTRegion;
  }

  /** The fewest pixels a view may register with, after its mask and collimated borders: below, six degrees of
   * freedom rest on a handful of numbers and any pose fits them (a 1-pixel mask returned a pose). */
  static constexpr SizeValueType MinimumUsedPixels = 64;

  /** Runs the chain; throws with a one-line reason: no radiograph or geometry, a radiograph or mask off the
   * detector grid, a conversion or collimator search that fails, fewer than MinimumUsedPixels left, or line
   * integrals that are the same over every pixel used (an all-zero or constant radiograph holds no pose). */
  void
  Update();
  /** The last Update()'s view. */
  const PreparedView &
  GetOutput() const
  {
    return m_Output;
  }

  /** A level of the pyramid: the view binned factor x factor; a block is used if all its pixels are. Throws
   * when no block is. */
  static PreparedView
  Bin(const PreparedView & view, unsigned int factor);

  /** A radiograph as the registration's fixed image: a one-slice 3-D image on the detector plane (pixel (i, j)
   * at index (i, j, 0), spacing the detector's, direction (u, v, u x v)). */
  static FixedImageType::Pointer
  MakeFixedImage(const RadiographType * radiograph, const ProjectionGeometry & geometry);

  /** The fixed image and (where some pixel is left out) the mask of a view, from its line integrals and use. */
  static void
  MakeFixedImageAndMask(PreparedView & view);

protected:
  RadiographPreparation() = default;
  ~RadiographPreparation() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** The name that begins the refusals. */
  std::string
  Label() const;

  RadiographType::ConstPointer     m_Radiograph;
  ProjectionGeometry::ConstPointer m_Geometry;
  MaskImageType::ConstPointer      m_Mask;
  std::string                      m_Name;
  RadiographEnum                   m_RadiographType{ RadiographEnum::LineIntegral };
  double                           m_I0{ 0.0 };
  bool                             m_Collimator{ true };
  ROIType                          m_ROI;
  CTRegion                         m_CTRegion;
  PreparedView                     m_Output;
};
} // namespace itk

#endif
