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
#ifndef itkPatientPosition_h
#define itkPatientPosition_h

#include "LightFieldDRRExport.h"
#include "itkMatrix.h"
#include "itkVector.h"

#include <array>
#include <cstdint>
#include <ostream>
#include <string>

namespace itk
{
/** \class PatientPosition
 * \brief How the patient lies on the table top (DICOM Patient Position (0018,5100)), the couch's angle, and the
 * couch correction that a registered pose asks for (docs/CONVENTIONS.md §3.1).
 *
 * Frames of IEC 61217: the fixed frame f (X_F to the right seen from the couch foot facing the gantry, Y_F towards
 * the gantry, Z_F up) and the table top t, which is f turned by the patient support angle phi about Z_F
 * (counter-clockwise seen from above): a vector's t coordinates are R_z(phi)^T times its f coordinates. The
 * patient's DICOM coordinates (LPS) of a table-top vector are M t, M one of eight signed permutations
 * (TableTopToPatient()); an f vector's are M R_z(phi)^T f (FixedToPatient()).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT PatientPosition
{
public:
  /** The eight positions, by their DICOM names: head or feet first (towards the gantry), supine, prone, or
   * decubitus lying on the right or left side. */
  enum class Position : uint8_t
  {
    HFS,
    FFS,
    HFP,
    FFP,
    HFDR,
    HFDL,
    FFDR,
    FFDL
  };
  static constexpr std::array<Position, 8> AllPositions{ { Position::HFS,
                                                           Position::FFS,
                                                           Position::HFP,
                                                           Position::FFP,
                                                           Position::HFDR,
                                                           Position::HFDL,
                                                           Position::FFDR,
                                                           Position::FFDL } };

  using MatrixType = Matrix<double, 3, 3>;
  using VectorType = Vector<double, 3>;
  using PoseType = std::array<double, 6>;

  /** The DICOM name ("HFS") and the words ("head first supine"). */
  static const char *
  ToName(Position position);
  static const char *
  ToWords(Position position);
  /** The position of a DICOM name, exactly as DICOM spells it; throws one line, naming `where` and the eight
   * names, for any other text. */
  static Position
  FromName(const std::string & name, const std::string & where);

  /** The couch angles accepted (degrees), as for the gantry: one turn either way and a second forward. */
  static constexpr double MinimumCouchAngle = -360.0;
  static constexpr double MaximumCouchAngle = 720.0;
  /** Throws one line for a couch angle that is not finite or not within the bounds above: "`where` must be a
   * number within [..] degrees, not ..", `where` naming it ("the couch angle", an option, a file's tag). */
  static void
  VerifyCouchAngle(double couchDegrees, const std::string & where);

  /** M: the LPS coordinates of a table-top vector are M t. A proper rotation (det +1) with entries 0 and +/-1. */
  static MatrixType
  TableTopToPatient(Position position);
  /** M R_z(phi)^T: the LPS coordinates of a vector given in the fixed frame f, the couch at `couchDegrees`. At
   * phi = 0 it is M itself, exactly. */
  static MatrixType
  FixedToPatient(Position position, double couchDegrees);
  /** The LPS direction of the fixed-frame vector `fixed`, the couch at `couchDegrees`; the sum's zeros are +0, so
   * that a signed permutation gives the very bits of its components. */
  static VectorType
  PatientDirection(Position position, double couchDegrees, const VectorType & fixed);

  /** Where the table-top axis `axis` (0: X_t lateral, 1: Y_t longitudinal, 2: Z_t vertical) points on the patient,
   * positive (`towardsPositive`) or negative: "the patient's left", "the patient's right", "the head", "the feet",
   * "the patient's back" (posterior), "the patient's front" (anterior). */
  static const char *
  TableTopDirection(Position position, unsigned int axis, bool towardsPositive);

  /** The couch move that undoes a registered pose: G(v)^-1 about the isocenter, in table-top axes. With the pose
   * v = (t, angles) (the CT point p found at R (p - c) + c + t, R = R_z R_y R_x, LPS), the translation is
   * M^T (-R^T t) (lateral X_t, longitudinal Y_t, vertical Z_t, mm) and the rotation M^T R^T M =
   * R_z(yaw) R_y(roll) R_x(pitch) (pitch about X_t, roll about Y_t, yaw about Z_t, degrees). */
  struct CouchCorrection
  {
    Position position{ Position::HFS };
    double   couchDegrees{ 0.0 }; //!< the couch angle of the geometry (informative: the correction is in t)
    double   lateral{ 0.0 };
    double   longitudinal{ 0.0 };
    double   vertical{ 0.0 };
    double   pitch{ 0.0 };
    double   roll{ 0.0 };
    double   yaw{ 0.0 };
    double   toleranceMm{ 2.0 };
    double   toleranceDegrees{ 1.0 };
    bool     withinTolerance{ true }; //!< every |translation| <= toleranceMm and every |angle| <= toleranceDegrees

    /** One line as a therapist reads it: "lateral -3.0 mm (towards the patient's right), longitudinal ...; pitch
     * 0.50 deg, roll ..., yaw ...; within tolerance (2 mm, 1 deg)". */
    std::string
    Describe() const;
  };
  /** The tolerance accepted (mm, degrees): positive and finite, at most these. */
  static constexpr double MaximumToleranceMm = 100.0;
  static constexpr double MaximumToleranceDegrees = 90.0;
  /** Throws one line, "`where` must be positive, at most ..", for a tolerance that is not positive, finite and
   * within the bounds above. */
  static void
  VerifyTolerance(double toleranceMm, double toleranceDegrees, const std::string & where);

  /** The correction of `pose` (docs/CONVENTIONS.md §2) for a patient lying in `position`, the couch at
   * `couchDegrees`, judged against the tolerances. */
  static CouchCorrection
  CorrectionOf(const PoseType & pose, Position position, double couchDegrees, double toleranceMm = 2.0,
               double toleranceDegrees = 1.0);
};
extern LightFieldDRR_EXPORT std::ostream &
                            operator<<(std::ostream & out, const PatientPosition::Position value);
} // namespace itk

#endif
