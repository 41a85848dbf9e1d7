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
#ifndef itkCTMarkerDetector_h
#define itkCTMarkerDetector_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkPoint.h"

#include <array>
#include <string>
#include <vector>

namespace itk
{
struct CTRegion;

/** A marker in the CT (a gold seed, a fiducial), world mm (LPS, the CT's frame). */
struct LightFieldDRR_EXPORT CTMarker
{
  Point<double, 3> position;         //!< sub-voxel centroid where detected (CTMarkerDetector: how it is weighted)
  double           volumeMm3{ 0.0 }; //!< its voxels' volume (mm^3); 0 where given as a list
  double           sizeMm{ 0.0 };    //!< its longest extent (mm); 0 (unknown) where given as a list: the radiograph
                                     //!< detector then assumes a 1 mm x 3 mm gold seed
  double      peakHU{ 0.0 };         //!< its highest voxel (HU); 0 where given as a list
  std::size_t voxels{ 0 };           //!< its voxel count; 0 where given as a list
};

/** \class CTMarkerDetector
 * \brief The markers of a CT: detected as small, saturated, high-density components near the isocenter, or read
 * from a list (CSV) or from the points of interest of a DICOM RT Structure Set (docs/CONVENTIONS.md, "Markers:
 * detection").
 *
 * Find() (an instance, its rules set by the Set macros) thresholds the CT at ThresholdHU (voxels at or above it),
 * labels 26-connected components (a flood fill in index order; Components()) and keeps those that look like gold
 * seeds: a volume (voxel count x voxel volume) within [MinimumVolumeMm3, MaximumVolumeMm3] (bone cortex and metal
 * implants are larger, noise specks smaller), a size of at most MaximumLengthMm (ECG leads and wires are longer),
 * a peak of at least MinimumPeakHU (gold saturates the scanner; a speck of cortical bone or a calcification just
 * crosses the threshold), and a centroid inside the Box where one is set, else within MaximumDistanceMm of the
 * Isocenter where one is set (leads lie on the skin), else anywhere. Each component's centroid is weighted by
 * (HU - threshold + 1) through the CT's index-to-physical map (origin, spacing, direction); a kept marker's is then
 * taken again over its voxels and those touching them, weighted by HU less the median of the voxels two away (the
 * partial-volume rim below the threshold holds the sub-voxel position that a saturated core lacks). Its size is the
 * extent of its voxel centres along their principal axis (the covariance's first eigenvector) plus one voxel's width
 * along that axis. Markers come ordered by z, then y, then x of their centroid (world mm), the same on every
 * machine. Detect() is Find() with its threshold and volume range, the other rules' defaults and no region.
 *
 * Refused, in one line naming the CT (`ctName`) or the file and line: no marker found (the line says how many
 * components were seen and how many each rule refused), two markers closer than their sizes (centroids less than
 * the mean of their sizes apart: one object split, or two that cannot be told apart on a radiograph), a rule that
 * is not finite or an empty range; in a list, a line that is not three finite numbers, a list with no marker, two
 * markers at the same place (closer than 0.01 mm); in a Structure Set, a file that is not one, no POINT contour, a
 * point whose ROI has another Frame of Reference than the CT's.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT CTMarkerDetector : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CTMarkerDetector);

  using Self = CTMarkerDetector;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CTMarkerDetector, Object);

  using ImageType = Image<float, 3>;
  using PointType = Point<double, 3>;
  using BoxType = std::array<double, 6>; //!< x0, y0, z0, x1, y1, z1 (world mm)

  static constexpr double DefaultThresholdHU = 1800.0;
  static constexpr double DefaultMinimumVolumeMm3 = 1.0;
  static constexpr double DefaultMaximumVolumeMm3 = 150.0;
  /** The longest marker kept (mm): a gold seed is 3-5 mm, measured up to a voxel or two longer; a lead longer. */
  static const double DefaultMaximumLengthMm;
  /** The lowest peak kept (HU): gold saturates the scanner, cortical bone specks peak just above the threshold. */
  static const double DefaultMinimumPeakHU;
  /** The farthest a marker's centroid lies from the isocenter (mm) where no box is set: leads lie on the skin. */
  static const double DefaultMaximumDistanceMm;
  /** The size assumed for a marker whose size is unknown (a list): the longest extent of a 1 mm x 3 mm gold seed. */
  static constexpr double DefaultMarkerSizeMm = 3.0;
  /** Two listed markers closer than this (mm) are the same place. */
  static constexpr double SamePlaceMm = 0.01;

  itkSetMacro(ThresholdHU, double);
  itkGetConstMacro(ThresholdHU, double);
  itkSetMacro(MinimumVolumeMm3, double);
  itkGetConstMacro(MinimumVolumeMm3, double);
  itkSetMacro(MaximumVolumeMm3, double);
  itkGetConstMacro(MaximumVolumeMm3, double);
  itkSetMacro(MaximumLengthMm, double);
  itkGetConstMacro(MaximumLengthMm, double);
  itkSetMacro(MinimumPeakHU, double);
  itkGetConstMacro(MinimumPeakHU, double);
  itkSetMacro(MaximumDistanceMm, double);
  itkGetConstMacro(MaximumDistanceMm, double);
  /** The box the markers' centroids must lie in (faces included); while set, the isocenter's distance is not used. */
  void
  SetBox(const BoxType & box);
  void
  RemoveBox();
  itkGetConstMacro(HasBox, bool);
  itkGetConstReferenceMacro(Box, BoxType);
  /** The isocenter (CT world mm) the markers must lie within MaximumDistanceMm of, where no box is set. */
  void
  SetIsocenter(const PointType & isocenter);
  void
  RemoveIsocenter();
  itkGetConstMacro(HasIsocenter, bool);
  itkGetConstReferenceMacro(Isocenter, PointType);
  /** The region of a registration: its box (`region.HasBox`) where it has one, else `isocenter`. */
  void
  SetRegistrationRegion(const CTRegion & region, const PointType & isocenter);

  /** The markers of `ct` (HU) by the rules set, ordered by z, then y, then x. Throws (one line naming `ctName`) when
   * none is found, or two are closer than their sizes. */
  std::vector<CTMarker>
  Find(const ImageType * ct, const std::string & ctName = "the CT") const;

  /** Every 26-connected component of the voxels of `ct` at or above `thresholdHU`, measured as a marker is, in the
   * index order of its first voxel (no rule applied): what the rules choose from. */
  static std::vector<CTMarker>
  Components(const ImageType * ct, double thresholdHU = DefaultThresholdHU);

  /** Find() with these threshold and volume range, the other rules' defaults and no region. */
  static std::vector<CTMarker>
  Detect(const ImageType * ct, const std::string & ctName = "the CT", double thresholdHU = DefaultThresholdHU,
         double minVolumeMm3 = DefaultMinimumVolumeMm3, double maxVolumeMm3 = DefaultMaximumVolumeMm3);

  /** A CSV of x,y,z (CT world mm), one marker a line, in the file's order; blank lines, '#' comments (a whole line or
   * after the numbers) and one header line (the first non-comment line, when it holds no number) allowed. One-line
   * errors naming the file and line: not 3 numbers, NaN or infinite, empty, fewer than 1 marker, two markers at the
   * same place. */
  static std::vector<CTMarker>
  ReadList(const std::string & csvPath);

  /** The points of interest of the DICOM RT Structure Set at `path`: every Contour of Contour Geometric Type POINT
   * (one point each; RTStructureSetFile::ReadStructures), in the file's order. Refused when its ROI's Frame of
   * Reference is not `ctFrameOfReferenceUID` (where both are non-empty), when the file has no POINT contour, or two
   * points are at the same place. */
  static std::vector<CTMarker>
  ReadStructureSetPoints(const std::string & path, const std::string & ctFrameOfReferenceUID);

  /** Refuses (one line naming `what`) two markers closer than the mean of their sizes (DefaultMarkerSizeMm where a
   * size is 0) or, for listed markers (both sizes 0), closer than SamePlaceMm. */
  static void
  CheckSeparation(const std::vector<CTMarker> & markers, const std::string & what);

protected:
  CTMarkerDetector();
  ~CTMarkerDetector() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  double    m_ThresholdHU{ DefaultThresholdHU };
  double    m_MinimumVolumeMm3{ DefaultMinimumVolumeMm3 };
  double    m_MaximumVolumeMm3{ DefaultMaximumVolumeMm3 };
  double    m_MaximumLengthMm{ DefaultMaximumLengthMm };
  double    m_MinimumPeakHU{ DefaultMinimumPeakHU };
  double    m_MaximumDistanceMm{ DefaultMaximumDistanceMm };
  bool      m_HasBox{ false };
  BoxType   m_Box{ { 0, 0, 0, 0, 0, 0 } };
  bool      m_HasIsocenter{ false };
  PointType m_Isocenter;
};
} // namespace itk

#endif
