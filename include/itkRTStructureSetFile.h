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
#ifndef itkRTStructureSetFile_h
#define itkRTStructureSetFile_h

#include "LightFieldDRRExport.h"
#include "itkPoint.h"

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace itk
{
/** \class RTStructureSetFile
 * \brief The structures of a DICOM RT Structure Set (PS3.3 A.19: SOP Class 1.2.840.10008.5.1.4.1.1.481.3), read
 * with GDCM, and the box about one of them: the part of the CT a registration is to match.
 *
 * Read() gives the ROIs of the Structure Set ROI Sequence (3006,0020): each one's ROI Number (3006,0022), ROI Name
 * (3006,0026) and Referenced Frame of Reference UID (3006,0024). ReadContours() gives a named ROI's contours: the
 * item of the ROI Contour Sequence (3006,0039) whose Referenced ROI Number (3006,0084) is the ROI's, its Contour
 * Sequence (3006,0040), each Contour Data (3006,0050) a list of x\y\z triplets in patient coordinates (mm, the
 * CT's world coordinates where the Frames of Reference agree). ReadBox() is the axis-aligned box of all the points
 * of its contours, widened by a margin (mm) on every side.
 *
 * Each file is checked by DICOMFileCheck first, as every DICOM reader of the module does. Refused, in one line
 * naming the file and the tag or the name: a file that is not an RT Structure Set, a structure name the file does
 * not have (the line lists those it has), a ROI without contour points, contour data that are not triplets of
 * finite numbers, a negative or non-finite margin, and a structure of another Frame of Reference than the CT's
 * (where both files name one).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RTStructureSetFile
{
public:
  using PointType = Point<double, 3>;

  /** RT Structure Set Storage. */
  static const char *
  SOPClassUID()
  {
    return "1.2.840.10008.5.1.4.1.1.481.3";
  }

  /** The margin about a structure's contours where none is given (mm). */
  static constexpr double DefaultMargin = 10.0;

  /** One item of the Structure Set ROI Sequence. */
  struct ROI
  {
    int         number{ 0 };
    std::string name;
    std::string frameOfReferenceUID; //!< its Referenced Frame of Reference UID, else the file's one frame
  };

  /** One item of a Contour Sequence: its Contour Geometric Type (3006,0042) and its points (mm). */
  struct Contour
  {
    std::string            geometricType;
    std::vector<PointType> points;
  };

  /** An axis-aligned box in patient coordinates (mm): lower[i] <= upper[i]. */
  struct Box
  {
    PointType lower, upper;

    /** x0, y0, z0, x1, y1, z1: the order of the command line's --ct-box (CTRegion::Box). */
    std::array<double, 6>
    ToArray() const
    {
      return { { lower[0], lower[1], lower[2], upper[0], upper[1], upper[2] } };
    }
  };

  /** What Read() finds: the file's SOP instance, its Structure Set Label (3006,0002) and its ROIs in the order of
   * the file. */
  struct Contents
  {
    std::string      path;
    std::string      sopInstanceUID;
    std::string      label;
    std::vector<ROI> rois;

    /** The ROI named `name` (exactly, trailing spaces aside); throws one line naming the file and listing the
     * names it has where there is none. */
    const ROI &
    Find(const std::string & name) const;
  };

  /** Reads the ROIs of the RT Structure Set at `path`. */
  static Contents
  Read(const std::string & path);

  /** The contours of the structure `name` of the file at `path` (at least one point: throws otherwise). */
  static std::vector<Contour>
  ReadContours(const std::string & path, const std::string & name);

  /** One ROI with its contours (an empty list where it has none). */
  struct Structure
  {
    ROI                  roi;
    std::vector<Contour> contours;
  };

  /** Every ROI of the file at `path` with its contours, in the order of the Structure Set ROI Sequence, from one
   * read: what CTMarkerDetector::ReadStructureSetPoints takes its points of interest (POINT contours) from. */
  static std::vector<Structure>
  ReadStructures(const std::string & path);

  /** The bounds of the contours' points, `margin` mm wider on every side (margin >= 0 and finite; `what` names the
   * margin in the refusal). */
  static Box
  BoundsOf(const std::vector<Contour> & contours, double margin, const std::string & what = "margin");

  /** The box of the structure `name` of the file at `path` with `margin` mm about it. `ctFrameOfReference`, the
   * CT's Frame of Reference UID (empty where the CT names none), must be the structure's where both are known. */
  static Box
  ReadBox(const std::string & path, const std::string & name, double margin,
          const std::string & ctFrameOfReference = "");

  /** ReadBox() with the Frame of Reference of the CT at `ctPath` (RTImageFile::ReadIdentity: a DICOM series or
   * file; none for other formats). */
  static Box
  ReadBoxForCT(const std::string & path, const std::string & name, double margin, const std::string & ctPath);

  /** Splits "FILE:NAME" (the command line's --structure) at its last ':'; throws one line naming `option` unless
   * both parts are non-empty. */
  static std::pair<std::string, std::string>
  SplitFileAndName(const std::string & text, const std::string & option);
};
} // namespace itk

#endif
