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
#ifndef itkProjectionGeometry_h
#define itkProjectionGeometry_h

#include "LightFieldDRRExport.h"
#include "itkImageBase.h"
#include "itkPatientPosition.h"

#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkPoint.h"
#include "itkVector.h"
#include "itkSize.h"
#include "itkEuler3DTransform.h"

#include <array>
#include <string>
#include <vector>

namespace itk
{
/** \class ProjectionGeometry
 * \brief A point source and a flat detector in CT world coordinates (mm), plus the isocenter.
 *
 * The detector pixel \f$(i, j)\f$ (\f$i\f$ the column, the fast index of the DRR) has its centre at
 * \f$D_0 + i\,s_u\,\mathbf{u} + j\,s_v\,\mathbf{v}\f$, with \f$D_0\f$ the centre of pixel (0, 0) and
 * \f$\mathbf{u}, \mathbf{v}\f$ orthonormal. The ray of a pixel runs from the source to that centre.
 *
 * FromConventional() builds the geometry from SAD, SID and a gantry angle \f$\theta\f$ about the isocenter
 * \f$c\f$, for a patient lying in a given position with the couch at a given angle (IEC 61217, docs/CONVENTIONS.md
 * §3.1): in the fixed frame f the source is at \f$c + \mathrm{SAD}\,(\sin\theta, 0, \cos\theta)_f\f$, the
 * detector centre at \f$c - (\mathrm{SID}-\mathrm{SAD})\,(\sin\theta, 0, \cos\theta)_f\f$, \f$\mathbf{u} =
 * X_R = (\cos\theta, 0, -\sin\theta)_f\f$ and \f$\mathbf{v} = -Y_R = (0, -1, 0)_f\f$, each turned into LPS by
 * PatientPosition::FixedToPatient(). Head first supine at couch 0 (the defaults) this is
 * \f$S = c + \mathrm{SAD}\,(\sin\theta, -\cos\theta, 0)\f$ (gantry 0: anterior; 90: patient's left),
 * \f$\mathbf{u} = (\cos\theta, \sin\theta, 0)\f$ and \f$\mathbf{v} = (0, 0, -1)\f$ (head at the top row), so that
 * an AP view is seen as a radiograph is read, patient's right on the viewer's left.
 *
 * The geometry records the patient position and the couch angle it was made for (GetPatientPosition(),
 * GetCouchAngle(); HFS and 0 unless set): an RT Image writes them, and the couch correction is expressed in the
 * table top's axes of that position (PatientPosition::CorrectionOf()).
 *
 * A pose \f$v = (\delta x, \delta y, \delta z, \theta_x, \theta_y, \theta_z)\f$ (mm, degrees) moves a CT point
 * \f$p\f$ to \f$R(p - c) + c + t\f$ with \f$R = R_z R_y R_x\f$; MakePoseTransform() returns that motion.
 *
 * The JSON form (ReadJSON(), WriteJSON()) is
 * `{"source": [x,y,z], "detector": {"origin": [..], "u": [..], "v": [..], "spacing": [su,sv], "size": [nu,nv]},
 *   "isocenter": [x,y,z], "patient_position": "HFS", "couch_deg": 0}`, the last two optional on reading (HFS, 0).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT ProjectionGeometry : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ProjectionGeometry);

  using Self = ProjectionGeometry;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ProjectionGeometry, Object);

  using PointType = Point<double, 3>;
  using VectorType = Vector<double, 3>;
  using SpacingType = Vector<double, 2>;
  using SizeType = Size<2>;
  using PoseType = std::array<double, 6>;
  using TransformType = Euler3DTransform<double>;

  /** The 8 corners of a volume's bounding box (voxel faces) in world coordinates, numbered by the bits of k (x
   * fastest). */
  static std::array<PointType, 8>
  ImageCorners(const ImageBase<3> * image);

  /** Largest detector side accepted by Validate(): refuses absurd sizes before anything is allocated. */
  static constexpr SizeValueType MaximumDetectorSide = 16384;

  itkSetMacro(SourcePoint, PointType);
  itkGetConstReferenceMacro(SourcePoint, PointType);
  /** Centre of pixel (0, 0). */
  itkSetMacro(DetectorOrigin, PointType);
  itkGetConstReferenceMacro(DetectorOrigin, PointType);
  /** Unit direction of increasing column index i. */
  itkSetMacro(DetectorU, VectorType);
  itkGetConstReferenceMacro(DetectorU, VectorType);
  /** Unit direction of increasing row index j. */
  itkSetMacro(DetectorV, VectorType);
  itkGetConstReferenceMacro(DetectorV, VectorType);
  itkSetMacro(DetectorSpacing, SpacingType);
  itkGetConstReferenceMacro(DetectorSpacing, SpacingType);
  itkSetMacro(DetectorSize, SizeType);
  itkGetConstReferenceMacro(DetectorSize, SizeType);
  itkSetMacro(Isocenter, PointType);
  itkGetConstReferenceMacro(Isocenter, PointType);
  using PatientPositionEnum = PatientPosition::Position;
  /** How the patient lies on the table (DICOM Patient Position); HFS by default. Informative: the source and
   * detector above are what DRRs use. */
  itkSetEnumMacro(PatientPosition, PatientPositionEnum);
  itkGetEnumMacro(PatientPosition, PatientPositionEnum);
  /** The patient support (couch) angle, degrees (IEC 61217, counter-clockwise seen from above); 0 by default.
   * Validate() refuses one outside PatientPosition's bounds. */
  itkSetMacro(CouchAngle, double);
  itkGetConstMacro(CouchAngle, double);

  /** World position of the centre of pixel (i, j); fractional indices give points between centres. */
  PointType
  GetPixelCenter(double i, double j) const;

  /** The inverse of GetPixelCenter() along a ray: the fractional pixel indices (i, j) where the ray from the source
   * through world point `p` meets the detector plane; false (and `ij` untouched) where it does not, for a point
   * level with or behind the source. The projection of a point, as the markers' pose is solved on. */
  bool
  ProjectToPixel(const PointType & p, std::array<double, 2> & ij) const;

  /** Centre of the detector (the middle of its pixel grid). */
  PointType
  GetDetectorCenter() const;

  /** Gives a 2-D image the detector's pixel grid: size (nu, nv), spacing (su, sv), identity direction and the
   * origin that puts the detector centre at (0, 0). The DRR filters' output grid. */
  template <typename TImage>
  void
  SetDetectorGridOf(TImage * image) const
  {
    typename TImage::SizeType    size;
    typename TImage::SpacingType spacing;
    typename TImage::PointType   origin;
    for (unsigned int d = 0; d < 2; ++d)
    {
      size[d] = m_DetectorSize[d];
      spacing[d] = m_DetectorSpacing[d];
      origin[d] = -0.5 * (static_cast<double>(m_DetectorSize[d]) - 1.0) * m_DetectorSpacing[d];
    }
    image->SetLargestPossibleRegion(typename TImage::RegionType(size));
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    typename TImage::DirectionType direction;
    direction.SetIdentity();
    image->SetDirection(direction);
  }

  /** Unit vector u x v. */
  VectorType
  GetDetectorNormal() const;

  /** Throws an ExceptionObject whose description says what is wrong (non-finite values, u and v not
   * orthonormal, zero spacing or size, a detector through or behind the source, an isocenter outside the
   * beam). */
  void
  Validate() const;

  /** The same source and detector plane with pixels binned `factor` x `factor` (as a detector bins them):
   * floor(n / factor) pixels per side, spacing times factor, pixel (0, 0) at the centre of the first block.
   * The coarse levels of a registration's image pyramid. Throws for a factor of 0 or one that leaves no pixel. */
  Pointer
  MakeBinned(unsigned int factor) const;

  /** The distance (mm) within which two views' isocenters, sources or detector origins count as the same. */
  static constexpr double ViewTolerance = 1e-3;

  /** Throws unless the views can share one pose: the same isocenter (the centre of the pose's rotation), the same
   * patient position (one patient, lying one way), and no two of them the same source and detector (a second view
   * must look from elsewhere). Views are named by their position, from 1. */
  static void
  VerifyViews(const std::vector<const ProjectionGeometry *> & views);

  /** Throws unless the source lies outside the volume's voxels (a ray must start outside the CT). */
  void
  VerifySourceOutside(const ImageBase<3> * ct) const;

  /** Throws unless the isocenter lies inside the volume's voxels (their faces): the pose turns about it, and an
   * isocenter outside the CT is a geometry of another volume or a typing error. `ctName` names the CT. */
  void
  VerifyIsocenterInside(const ImageBase<3> * ct, const std::string & ctName = "the CT") const;

  /** The gantry angles FromConventional() takes (degrees): one turn either way and a second forward, as treatment
   * machines report them; beyond, a number is a typing error (1e20 degrees is no angle anyone meant). */
  static constexpr double MinimumGantryAngle = -360.0;
  static constexpr double MaximumGantryAngle = 720.0;

  /** Builds the geometry of a gantry-mounted source and detector for a patient lying in `position`, the couch at
   * `couchDegrees`; see the class description. Throws for a SAD that is not positive, an SID not beyond it, a
   * gantry angle outside [MinimumGantryAngle, MaximumGantryAngle], or a couch angle that is not finite or outside
   * PatientPosition's bounds. HFS at couch 0 gives the very bits it gave before positions existed. */
  static Pointer
  FromConventional(double sad, double sid, double gantryDegrees, const PointType & isocenter, const SizeType & size,
                   const SpacingType & spacing, PatientPositionEnum position = PatientPositionEnum::HFS,
                   double couchDegrees = 0.0);

  /** The motion of the CT for pose v: Euler3DTransform, ZYX order, centred on the isocenter, degrees in. */
  TransformType::Pointer
  MakePoseTransform(const PoseType & pose) const;
  /** The registration's transform parameters of a pose: those of the inverse of MakePoseTransform(pose), which
   * maps the detector into the CT (the moving image). */
  TransformType::ParametersType
  MakeRegistrationParameters(const PoseType & pose) const;
  /** The pose whose motion's inverse is `transform` (a registration's transform): MakeRegistrationParameters() undone.
   */
  static PoseType
  PoseFromRegistrationTransform(const TransformType * transform);

  /** Reads and validates a JSON geometry file; errors name the file and the key. */
  void
  ReadJSON(const std::string & fileName);
  /** A new geometry read from a JSON file (ReadJSON()). RadiographReader::ReadGeometry() takes a DICOM RT Image
   * too. */
  static Pointer
  Read(const std::string & fileName);

  /** Parses JSON text; `sourceName` names the origin of the text in error messages. */
  void
  FromJSONString(const std::string & text, const std::string & sourceName);

  std::string
  ToJSONString() const;

  /** Writes the JSON form atomically (a temporary file in the same folder, then a rename). */
  void
  WriteJSON(const std::string & fileName) const;

protected:
  ProjectionGeometry();
  ~ProjectionGeometry() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  PointType   m_SourcePoint;
  PointType   m_DetectorOrigin;
  VectorType  m_DetectorU;
  VectorType  m_DetectorV;
  SpacingType m_DetectorSpacing;
  SizeType    m_DetectorSize;
  PointType   m_Isocenter;

  PatientPositionEnum m_PatientPosition{ PatientPositionEnum::HFS };
  double              m_CouchAngle{ 0.0 };
};
} // namespace itk

#endif
