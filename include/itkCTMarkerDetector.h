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
#include "itkPoint.h"

#include <string>
#include <vector>

namespace itk
{
/** A marker in the CT (a gold seed, a fiducial), world mm (LPS, the CT's frame). */
struct LightFieldDRR_EXPORT CTMarker
{
  Point<double, 3> position;         //!< sub-voxel centroid, weighted by (HU - threshold + 1) where detected
  double           volumeMm3{ 0.0 }; //!< its voxels' volume (mm^3); 0 where given as a list
  double           sizeMm{ 0.0 };    //!< its longest extent (mm); 0 (unknown) where given as a list: the radiograph
                                     //!< detector then assumes a 1 mm x 3 mm gold seed
};

/** \class CTMarkerDetector
 * \brief The markers of a CT: detected as high-density components, or read from a list (CSV) or from the points
 * of interest of a DICOM RT Structure Set. Static functions, no instances (docs/CONVENTIONS.md, "Markers:
 * detection").
 *
 * Detect() thresholds the CT at `thresholdHU` (voxels at or above it), labels 26-connected components (a flood
 * fill in index order), keeps those whose volume (voxel count x voxel volume)
 * lies within [minVolumeMm3, maxVolumeMm3] (bone cortex and metal implants are larger, noise specks smaller) and
 * gives each one's centroid weighted by (HU - threshold + 1) through the CT's index-to-physical map (origin,
 * spacing, direction), its volume and its size: the extent of its voxel centres along their principal axis (the
 * covariance's first eigenvector) plus one voxel's width along that axis. Markers come ordered by z, then y, then x of
 * their centroid (world mm), the same on every machine.
 *
 * Refused, in one line naming the CT (`ctName`) or the file and line: no marker found (the line says how many
 * components were seen and their volume range), two markers closer than their sizes (centroids less than the mean
 * of their sizes apart: one object split, or two that cannot be told apart on a radiograph), a threshold or
 * volume range that is not finite or empty; in a list, a line that is not three finite numbers, a list with no
 * marker, two markers at the same place (closer than 0.01 mm); in a Structure Set, a file that is not one, no POINT
 * contour, a point whose ROI has another Frame of Reference than the CT's.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT CTMarkerDetector
{
public:
  using ImageType = Image<float, 3>;
  using PointType = Point<double, 3>;

  static constexpr double DefaultThresholdHU = 1800.0;
  static constexpr double DefaultMinimumVolumeMm3 = 1.0;
  static constexpr double DefaultMaximumVolumeMm3 = 150.0;
  /** The size assumed for a marker whose size is unknown (a list): the longest extent of a 1 mm x 3 mm gold seed. */
  static constexpr double DefaultMarkerSizeMm = 3.0;
  /** Two listed markers closer than this (mm) are the same place. */
  static constexpr double SamePlaceMm = 0.01;

  /** The high-density markers of `ct` (HU), ordered by z, then y, then x. Throws (one line naming `ctName`) when
   * none is found, or two are closer than their sizes. */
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
};
} // namespace itk

#endif
