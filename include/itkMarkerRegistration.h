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
#ifndef itkMarkerRegistration_h
#define itkMarkerRegistration_h

#include "LightFieldDRRExport.h"
#include "itkCTMarkerDetector.h"
#include "itkImageBase.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkProjectionGeometry.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace itk
{
/** \class MarkerRegistration
 * \brief The pose from implanted markers: CT positions (world mm) against the points found on each view's
 * radiograph (fractional pixel indices), paired by their layout and then by proximity, the pose by
 * Levenberg-Marquardt on Huber-weighted reprojection residuals, a migrated marker flagged and left out.
 *
 * A CT marker p at pose v (docs/CONVENTIONS.md §2) projects to ProjectToPixel(R(p - c) + c + t). The residual of a
 * pair (marker, view) is its projection less the detection, in mm at the isocenter: pixels times spacing divided
 * by the view's magnification at the isocenter (SID/SAD for FromConventional()).
 *
 * Pairing (docs/CONVENTIONS.md, "Markers: pairing and pose"): detections are taken strongest first, at most
 * MaximumDetectionsPerMarker per CT marker plus 4. With two or more views, every (CT marker, detection in view 1,
 * detection in view 2) proposes the translation that moves the marker (at the start pose) to the point nearest
 * the two detections' rays; it is scored by how many projected markers, in all views, then lie within
 * LayoutTolerance mm of a detection (ties: the smaller sum of those distances, then the earlier hypothesis). With
 * one view, every (marker, detection) pair proposes the in-plane shift that puts one on the other, scored alike. After
 * the best shift each marker takes its nearest detection within ProximityTolerance mm, nearest pairs first, one
 * detection per marker. The pose is then solved, the markers paired again by proximity at the pose, and the two
 * repeated until the pairs stay the same.
 *
 * The pose: Levenberg-Marquardt with the analytic Jacobian of the projection (ComputeJacobian()), each pair
 * weighted by Huber's weight of its residual's length (HuberK mm). Three or more non-collinear markers (paired,
 * not moved) solve six degrees of freedom; fewer solve the translations, the rotations held at the start.
 *
 * With two or more views each marker paired in two or more of them is triangulated (the point nearest its rays,
 * least squares). Each such marker in turn is left out, the pose solved from the others, and the distance between
 * its triangulated position and where that pose puts its CT position compared with the median of the same distance
 * of the others or, where larger, with how far the others' pose puts it by the detections' noise alone (the root of
 * the trace of its predicted position's covariance, the noise per coordinate the larger of the others' residuals'
 * and a robust estimate, 1.4826 x their median absolute value, over all the markers in use: three markers nearly in
 * line hold a rotation weakly); the marker that stands out most (the largest ratio) is flagged moved when it is more
 * than MovedDistance mm off and more than MovedRatio times that, and left out; the test is repeated on the rest
 * while four or more triangulated markers remain (leaving one out must leave three, a six-degree pose: from two, the
 * rotations held, a good marker left out lands millimetres off). A marker found in one view only cannot be tested.
 *
 * Refused, in one line (ExceptionObject): no CT markers, two CT markers closer than the marker size, no view,
 * fewer than two (marker, view) pairs in all views together, non-finite input.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT MarkerRegistration : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MarkerRegistration);

  using Self = MarkerRegistration;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MarkerRegistration, Object);

  using PointType = ProjectionGeometry::PointType;
  using PoseType = ProjectionGeometry::PoseType;
  using PixelType = std::array<double, 2>; //!< fractional pixel indices (i column, j row)

  /** Layout pairing: a projected marker within this distance (mm at the isocenter) of a detection counts. */
  static constexpr double LayoutTolerance = 4.0;
  /** Proximity pairing: a marker takes a detection within this distance (mm at the isocenter). */
  static constexpr double ProximityTolerance = 15.0;
  /** Detections used per CT marker (plus 4), the first given: the strongest, as RadiographMarkerDetector orders
   * them. */
  static constexpr size_t MaximumDetectionsPerMarker = 2;
  /** Huber's k (mm at the isocenter): residuals up to it weigh 1, longer ones k/|r| (seeds are found to a fraction
   * of a millimetre; a migrated one is millimetres off). */
  static constexpr double HuberK = 1.0;
  /** A triangulated marker farther than this (mm) from where the pose puts it, and farther than MovedRatio times
   * the others' median (or its predicted spread, where larger), has moved. */
  static constexpr double MovedDistance = 2.0;
  static constexpr double MovedRatio = 3.0;
  /** A fit whose root mean square residual (mm at the isocenter) exceeds this is weak (RegistrationResult::Weak):
   * seeds are found to a fraction of a millimetre. */
  static constexpr double WeakResidual = 1.0;
  /** Markers within this distance (mm) of the line through the two farthest apart count as collinear. */
  static constexpr double CollinearTolerance = 1.0;

  /** One CT marker's outcome. */
  struct Marker
  {
    PointType                             ct;        //!< its CT position (world mm)
    std::vector<std::optional<PixelType>> found;     //!< per view: the detection paired with it, or none
    std::vector<std::optional<PixelType>> predicted; //!< per view: its projection at the pose (none: behind)
    //! root mean square over its paired views of the reprojection residual at the pose (mm at the isocenter);
    //! NaN when it is paired in none
    double residual{ 0.0 };
    //! the distance (mm) between its triangulated position and where the pose (solved without it) puts it; NaN
    //! when it is not paired in two views
    double                   offset{ 0.0 };
    std::optional<PointType> triangulated; //!< the point nearest its rays (two or more views)
    bool                     moved{ false };
  };

  /** What Update() found. */
  struct Result
  {
    PoseType                  pose{ { 0, 0, 0, 0, 0, 0 } };
    PoseType                  initialPose{ { 0, 0, 0, 0, 0, 0 } };
    unsigned int              degreesOfFreedom{ 6 };
    std::vector<Marker>       markers;
    unsigned int              pairs{ 0 };         //!< (marker, view) pairs used for the pose (moved ones left out)
    double                    rmsResidual{ 0.0 }; //!< over those pairs, mm at the isocenter
    unsigned int              iterations{ 0 };    //!< Levenberg-Marquardt iterations of the final solve
    std::vector<unsigned int> detections;         //!< per view: the points given
    double                    seconds{ 0.0 };
    std::vector<std::string>  notes; //!< what a user should know (translations only, moved markers)
  };

  /** The CT markers, world mm. */
  void
  SetCTMarkers(const std::vector<PointType> & markers);
  const std::vector<PointType> &
  GetCTMarkers() const
  {
    return m_CTMarkers;
  }
  /** The markers' size (mm, their largest extent): two CT markers closer than it are refused (one marker counted
   * twice, or two a detector cannot tell apart). 1 mm unless set. */
  itkSetMacro(MarkerSize, double);
  itkGetConstMacro(MarkerSize, double);

  /** The pose the search starts from (the pose's rotations are kept when only translations are solved). */
  void
  SetInitialPose(const PoseType & pose)
  {
    m_InitialPose = pose;
    this->Modified();
  }
  const PoseType &
  GetInitialPose() const
  {
    return m_InitialPose;
  }

  /** Adds a view: its geometry (kept by reference) and the points found on its radiograph. */
  void
  AddView(const ProjectionGeometry * geometry, const std::vector<PixelType> & detections);
  void
  ClearViews();
  unsigned int
  GetNumberOfViews() const
  {
    return static_cast<unsigned int>(m_Views.size());
  }

  /** Pairs, solves and flags; throws (one line) for input it cannot use. */
  void
  Update();
  const Result &
  GetResult() const
  {
    return m_Result;
  }

  /** Throws unless every marker lies inside the CT's voxels (their faces) widened by `margin` mm: a list of another
   * frame of reference, or in another unit, lies elsewhere. `source` names the list. */
  static void
  VerifyMarkersInside(const std::vector<PointType> & markers, const ImageBase<3> * ct, const std::string & source,
                      double margin = 0.0);

  /** The CT's markers as a front end names them: "auto" detects them in `ct` (`detector`'s Find: its rules and
   * region, the registration's box or isocenter, CTMarkerDetector::SetRegistrationRegion; null: Detect, the default
   * rules and no region), a name ending in .csv reads the list (CTMarkerDetector::ReadList), any other file the
   * points of an RT Structure Set of the CT's frame `ctFrameOfReferenceUID` (ReadStructureSetPoints). Listed markers
   * must lie inside the CT (VerifyMarkersInside, 5 mm of slack): a list of another frame is refused in one line. */
  static std::vector<CTMarker>
  ReadCTMarkers(const std::string & what, const Image<float, 3> * ct, const std::string & ctName,
                const std::string & ctFrameOfReferenceUID, const CTMarkerDetector * detector = nullptr);

  /** The projection of CT point `p` at pose `pose` on `geometry` (fractional pixels) and, when `jacobian` is not
   * null, its derivatives d(i, j)/d(pose) (per mm, per degree; row 0: i, row 1: j), analytic. False where the point
   * lies level with or behind the source. */
  static bool
  ComputeJacobian(const ProjectionGeometry & geometry, const PoseType & pose, const PointType & p, PixelType & ij,
                  std::array<std::array<double, 6>, 2> * jacobian);

  /** mm at the isocenter per mm on the detector: (n.(c - S)) / (n.(D0 - S)), 1/magnification. */
  static double
  IsocenterScale(const ProjectionGeometry & geometry);

  /** The least-squares point nearest the rays from each view's source through its pixel. Needs two views that
   * are not parallel. */
  static PointType
  Triangulate(const std::vector<const ProjectionGeometry *> & views, const std::vector<PixelType> & pixels);

protected:
  MarkerRegistration() = default;
  ~MarkerRegistration() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  struct View
  {
    ProjectionGeometry::ConstPointer geometry;
    std::vector<PixelType>           detections;
  };

  std::vector<PointType> m_CTMarkers;
  double                 m_MarkerSize{ 1.0 };
  PoseType               m_InitialPose{ { 0, 0, 0, 0, 0, 0 } };
  std::vector<View>      m_Views;
  Result                 m_Result;
};
} // namespace itk

#endif
