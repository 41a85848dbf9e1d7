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
#ifndef itkSpatialRegistrationFile_h
#define itkSpatialRegistrationFile_h

#include "LightFieldDRRExport.h"
#include "itkMatrix.h"
#include "itkProjectionGeometry.h"
#include "itkRTImageFile.h"

#include <string>
#include <vector>

namespace itk
{
/** \class SpatialRegistrationFile
 * \brief A registration's answer as a DICOM Spatial Registration (REG, PS3.3 A.39: SOP Class
 * 1.2.840.10008.5.1.4.1.1.66.1), written with GDCM, and read back.
 *
 * The REG's Frame of Reference is the CT's (the registered frame). Its Registration Sequence (0070,0308) holds two
 * items: the CT's frame with the identity matrix, and the radiographs' frame (their Frame of Reference UID, or a
 * new one, named in the Content Description, where they name none or share the CT's) with the RIGID Frame of
 * Reference Transformation Matrix (3006,00C6) G(v)^-1. With the pose v a CT point p is found at
 * G(v) p = R (p - c) + c + t (docs/CONVENTIONS.md §2, c the isocenter), so the matrix maps a point where the
 * anatomy was found (the radiographs' frame) to where it was planned (the CT's), as PS3.3 C.20.2 asks of an item:
 * from the item's frame into the REG's. Patient and study are the CT's (new study and frame UIDs where the CT is
 * not DICOM, as RTImageFile::Write makes); the Common Instance Reference module names the CT's series and the
 * radiographs' RT Images where they are DICOM.
 *
 * Written atomically (AtomicFileWriter::Write, so inside a Transaction with a command's other outputs) and read back
 * before the rename. Read() checks the file with DICOMFileCheck first, as every DICOM reader of the module does;
 * its errors are one line naming the file and the tag.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT SpatialRegistrationFile
{
public:
  using PoseType = ProjectionGeometry::PoseType;
  using PointType = ProjectionGeometry::PointType;
  using MatrixType = Matrix<double, 4, 4>;
  using Identity = RTImageFile::Identity;

  /** Spatial Registration Storage. */
  static const char *
  SOPClassUID()
  {
    return "1.2.840.10008.5.1.4.1.1.66.1";
  }

  /** A DICOM instance the REG names (Common Instance Reference module, PS3.3 C.12.2). */
  struct Instance
  {
    std::string studyInstanceUID, seriesInstanceUID, sopClassUID, sopInstanceUID;
  };

  /** One item of the Registration Sequence: its frame (empty where the item names images only), the SOP Instance
   * UIDs of its Referenced Image Sequence (0008,1140), the product of its Matrix Sequence's matrices (applied in
   * their order) and their type (RIGID, RIGID_SCALE or AFFINE: the most general where several differ). */
  struct Registration
  {
    std::string              frameOfReferenceUID;
    std::vector<std::string> images;
    MatrixType               matrix;
    std::string              matrixType;
  };

  /** What Read() finds in a REG. */
  struct Contents
  {
    std::string               path;
    std::string               sopInstanceUID;
    std::string               frameOfReferenceUID; //!< the REG's own: the registered frame (the CT's)
    std::string               studyInstanceUID;
    std::string               patientID;
    std::string               contentDescription;
    std::vector<Registration> registrations;
    std::vector<Instance>     instances; //!< the Common Instance Reference module's

    /** The one item of another frame than the REG's (the radiographs'); throws one line naming the file and the
     * Registration Sequence where there is none or more than one. */
    const Registration &
    Moving() const;
    /** The pose v with G(v)^-1 = Moving().matrix about `isocenter` (PoseOfMatrix()). */
    PoseType
    Pose(const PointType & isocenter) const;
    /** Throws one line naming the file unless the REG registers to `frame` (the CT's Frame of Reference UID; an
     * empty one, a CT that is not DICOM, says nothing and passes). */
    void
    VerifyRegisteredFrame(const std::string & frame, const std::string & frameName) const;
  };

  /** G(v)^-1 as a 4 x 4 homogeneous matrix (ProjectionGeometry::MakePoseTransform about `isocenter`, inverted). */
  static MatrixType
  MatrixOfPose(const PoseType & pose, const PointType & isocenter);

  /** The pose v whose G(v)^-1 is `matrix` about `isocenter` (angles in (-180, 180]); throws, beginning with
   * `what`, unless the matrix is rigid: its last row (0, 0, 0, 1) and its rotation orthonormal with determinant 1,
   * to RigidTolerance. */
  static PoseType
  PoseOfMatrix(const MatrixType & matrix, const PointType & isocenter, const std::string & what);
  static constexpr double RigidTolerance = 1e-4;

  /** The instances of the DICOM file or series folder at `path` (the first series, as CTVolumeReader reads it),
   * each file checked by DICOMFileCheck first; none for a file that is not DICOM. */
  static std::vector<Instance>
  ReadInstances(const std::string & path);

  /** The extensions a REG is written with (.dcm). */
  static const std::vector<std::string> &
  Extensions();

  /** Writes the REG of `pose` about `isocenter` to `path` (a .dcm in a folder that exists: checked before anything
   * is made), atomically. `ct` gives the patient, study and the registered frame; `views` each radiograph's
   * identity (their Frames of Reference, empty where not DICOM, must agree where they are not the CT's);
   * `ctInstances` and `viewInstances` the images of each frame (its item's Referenced Image Sequence, and the
   * Common Instance Reference); `description` the Series Description
   * (at most 64 characters; the Content Description too where no new frame is made). Returns the Frame of
   * Reference UID of the radiographs' item. */
  static std::string
  Write(const std::string & path, const PoseType & pose, const PointType & isocenter, const Identity & ct,
        const std::vector<Identity> & views, const std::vector<Instance> & ctInstances,
        const std::vector<Instance> & viewInstances, const std::string & description = "");

  /** Write() with what the files say: the CT at `ctPath` (a DICOM series or file; empty or another format: none)
   * and the radiographs at `viewPaths` (DICOM files give their identity and instance; others nothing). */
  static std::string
  WriteForFiles(const std::string & path, const PoseType & pose, const PointType & isocenter,
                const std::string & ctPath, const std::vector<std::string> & viewPaths,
                const std::string & description = "");

  /** Reads the REG at `path`. */
  static Contents
  Read(const std::string & path);
};
} // namespace itk

#endif
