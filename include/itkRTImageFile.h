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
#ifndef itkRTImageFile_h
#define itkRTImageFile_h

#include "LightFieldDRRExport.h"
#include "itkDICOMFileCheck.h"
#include "itkImage.h"
#include "itkPatientIdentity.h"
#include "itkProjectionGeometry.h"

#include <string>
#include <vector>

namespace itk
{
/** \class RTImageFile
 * \brief DRRs as DICOM RT Images (the RT Image IOD, PS3.3 A.17), written with GDCM.
 *
 * The geometry goes into the RT Image module (PS3.3 C.8.8.2) in the IEC 61217 conventions (docs/CONVENTIONS.md
 * §3.1): at gantry angle g the source is at iso + SAD (sin g, 0, cos g)_f in the fixed frame; the receptor's axes
 * are X_R = (cos g, 0, -sin g)_f and Y_R = (0, 1, 0)_f, columns run along +X_R and rows along -Y_R (a
 * ProjectionGeometry with u = X_R and v = -Y_R, as `lfdrr geometry --gantry` makes), each turned into the patient's
 * LPS coordinates for the Patient Position (0018,5100) and the Patient Support Angle (300A,0122), both written from
 * the geometry's own (head first supine at couch 0: source iso + SAD (sin g, -cos g, 0), X_R = (cos g, sin g, 0),
 * Y_R = (0, 0, 1)). Written: Radiation Machine SAD (3002,0022), RT Image
 * SID (3002,0026), Gantry Angle (300A,011E), Image Plane Pixel Spacing (3002,0011, row then column spacing on the
 * receptor), RT Image Position (3002,0012, the first pixel's centre in X_R, Y_R), X-Ray Image Receptor Angle
 * (3002,000E) 0, RT Image Plane (3002,000C) NORMAL, Isocenter Position (300A,012C). A geometry the module cannot
 * express (a source off the gantry's circle, a tilted or rotated detector) is refused with one line.
 *
 * The path integrals are stored as 16-bit unsigned values with Rescale Slope and Intercept (value = stored x slope
 * + intercept, within half a slope), Pixel Intensity Relationship LOG with sign -1 (larger values, less
 * intensity). When the CT is a DICOM series, its patient, study and Frame of Reference are carried over.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RTImageFile
{
public:
  /** What a DRR inherits from its CT, and who and what a radiograph is of (PatientIdentity). */
  using Identity = PatientIdentity;

  /** The RT Image module's placement of a detector: the gantry angle (degrees, [0, 360)), SAD, SID, the first
   * pixel's centre on the receptor (mm) and the row and column spacing. */
  struct Placement
  {
    double gantry{ 0.0 };
    double sad{ 0.0 };
    double sid{ 0.0 };
    double position[2]{ 0.0, 0.0 };
    double rowSpacing{ 0.0 };
    double columnSpacing{ 0.0 };
  };

  /** A radiograph read from DICOM: its values (rescaled; LOG images with a positive sign are negated, so
   * that larger values always mean more attenuation), the geometry its tags imply, and how its values relate to
   * the X-ray intensity: "intensity" (Pixel Intensity Relationship LIN) or "line-integral" (LOG). */
  struct Radiograph
  {
    Image<float, 2>::Pointer         image;
    ProjectionGeometry::ConstPointer geometry;
    std::string                      type;
    Identity                         identity; //!< its patient, study, Frame of Reference, series and instance
  };

  /** Whether the file is DICOM (the "DICM" preamble, PS3.10). */
  static bool
  IsDICOM(const std::string & path);

  /** The projection geometry of the DICOM RT Image at `path` (the inverse of Express()), its isocenter from
   * Isocenter Position (300A,012C) or else `isocenter`; throws one line naming the file and the tag for what the
   * file lacks or what this reading does not handle: not an RT Image with SAD and SID, a multi-frame file, an RT
   * Image Plane other than NORMAL, a Patient Position that is none of the eight (none given: HFS), a Patient
   * Support Angle out of bounds, a receptor angle or table-top pitch or roll (300A,0140), (300A,0144) other than 0;
   * the geometry records the position and the couch angle. X-Ray Image Receptor Translation (3002,000D) moves the
   * receptor in its plane (x, y); its z is ignored, the RT Image SID giving the plane's distance. */
  static ProjectionGeometry::Pointer
  ReadGeometry(const std::string & path, const ProjectionGeometry::PointType * isocenter = nullptr);

  /** The radiograph of the DICOM image at `path` (one frame; its type from the Pixel Intensity Relationship) on
   * `geometry`, or, without one, on the geometry its RT Image tags imply (ReadGeometry(); other images, DX or CR,
   * need a geometry); `isocenter` is used where the RT Image has no Isocenter Position, as in ReadGeometry(). */
  static Radiograph
  ReadRadiograph(const std::string & path, const ProjectionGeometry * geometry = nullptr,
                 const ProjectionGeometry::PointType * isocenter = nullptr);

  /** The values of the one-frame grey-level DICOM image at `path`, the Modality LUT applied (stored value x Rescale
   * Slope + Rescale Intercept, PS3.3 C.11.1), after DICOMFileCheck::Check(), read with plain C++ and not with GDCM.
   * MONOCHROME1 and MONOCHROME2 give the same values: the Photometric Interpretation says how a display shows the
   * values (MONOCHROME1: larger values darker), not what they are, so the values are not inverted (ITK's
   * GDCMImageIO inverts MONOCHROME1's stored values before the rescale). Spacing 1, origin 0: the geometry is
   * elsewhere. Throws one line naming the file and the element. */
  static Image<float, 2>::Pointer
  ReadPixels(const std::string & path);

  /** As ReadPixels(path), for a file DICOMFileCheck::Check() has just described as `info`. */
  static Image<float, 2>::Pointer
  ReadPixels(const std::string & path, const DICOMFileCheck::Info & info);

  /** The one radiograph type of several DICOM views: `given` where it is not empty (the user's choice wins), else
   * the views' own, which must agree (throws, naming the view, where they do not). */
  static std::string
  CommonType(const std::vector<Radiograph> & views, const std::string & given);

  /** The identity of the CT at `ctPath` (a DICOM series folder or file: its first file's series and instance);
   * empty for other formats. */
  static Identity
  ReadIdentity(const std::string & ctPath);

  /** The placement of `geometry` in the RT Image module; throws (one line) for a geometry it cannot express. */
  static Placement
  Express(const ProjectionGeometry & geometry);

  /** Writes the DRR (path integrals on the geometry's detector) as an RT Image at `path` (AtomicFileWriter::WriteDRR
   * writes it atomically). */
  static void
  Write(const Image<float, 2> * drr, const ProjectionGeometry & geometry, const std::string & path,
        const Identity & identity);
};
} // namespace itk

#endif
