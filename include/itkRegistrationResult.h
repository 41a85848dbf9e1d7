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
#ifndef itkRegistrationResult_h
#define itkRegistrationResult_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"
#include "itkMarkerRegistration.h"
#include "itkPatientPosition.h"
#include "itkPatientIdentity.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographRegistrationEnums.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationResult
 * \brief What one RadiographRegistration::Update() found, as plain data: the pose (docs/CONVENTIONS.md §2, mm and
 * degrees), Powell's cost and counts, the time, and what the run was (method, similarity, initial pose, range,
 * pyramid levels, radiograph type), with one ViewResult per view.
 *
 * A value the registration fills at the end of its Update(), so the front ends read, store and write it
 * (RegistrationResultJSON) without the registration's settings, which may have changed since.
 *
 * \sa RadiographRegistration, RegistrationResultJSON
 * \ingroup LightFieldDRR
 */
struct LightFieldDRR_EXPORT RegistrationResult
{
  using PoseType = ProjectionGeometry::PoseType;
  using RangeType = ProjectionGeometry::PoseType; //!< +/- per axis (mm, degrees)
  using RadiographType = Image<float, 2>;
  using MethodEnum = RadiographRegistrationEnums::Method;
  using RadiographEnum = RadiographRegistrationEnums::Radiograph;

  /** One view's: its similarity at the pose (MI in nats, CC or GC; larger is better), the I0 of its conversion (0
   * for line integrals), the pixels that entered the similarity, the collimated borders left out (left, right,
   * top, bottom, pixels), the DRR at the pose, and the view's name and weight (RadiographRegistration::View). */
  struct ViewResult
  {
    double                      similarity{ 0.0 };
    double                      i0{ 0.0 };
    SizeValueType               usedPixels{ 0 };
    std::array<unsigned int, 4> collimatorBorders{ { 0, 0, 0, 0 } };
    RadiographType::Pointer     finalDRR;
    std::string                 name;
    double                      weight{ 1.0 };
    PatientIdentity             identity; //!< its file's patient, study, Frame of Reference (DICOM)
    //! the correlation of its line integrals with the DRR at the initial pose, over the pixels used: its polarity
    double startCorrelation{ 0.0 };
    bool   inverted{ false }; //!< stored bone-dark: registered inverted (RadiographRegistration::InvertedCorrelation)
  };

  /** Whether the answer may be acted on as it is (docs/RELIABILITY.md): Ok; AtRangeLimit when a component of the
   * pose lies within 1 - RangeLimitFraction of its range's bound or beyond it (the penalty holds the search there:
   * the patient may be further off than the range lets the registration find); Weak when the images leave an axis
   * weakly constrained (its cost curvature at the answer below WeakCurvatureFraction of the largest of its kind,
   * translations or rotations) or a view's similarity at the answer lies below its measure's weak level
   * (SimilarityMeasure::GetWeakSimilarity). AtRangeLimit wins over Weak; statusReasons gives every reason. */
  enum class Status : uint8_t
  {
    Ok,
    AtRangeLimit,
    Weak
  };
  static constexpr double RangeLimitFraction = 0.99;
  static constexpr double WeakCurvatureFraction = 0.05;
  /** The steps (mm for translations, degrees for rotations) of the curvature's central differences. */
  static constexpr double CurvatureStep = 1.0;
  /** "ok", "at-range-limit", "weak": RESULT.json's words. */
  static const char *
  ToName(Status status)
  {
    return status == Status::AtRangeLimit ? "at-range-limit" : status == Status::Weak ? "weak" : "ok";
  }
  /** Sets status and statusReasons from pose and range (RadiographRegistration does, at its answer). */
  void
  AssessRange();
  /** Adds the Weak reasons of curvature (an axis weakly constrained) and of the views' similarities against
   * `weakSimilarity` (per view, NaN: no level), and sets Weak unless the status is AtRangeLimit. Call after
   * AssessRange(). */
  void
  AssessConstraint(const std::vector<double> & weakSimilarity);

  PoseType                 pose{ { 0, 0, 0, 0, 0, 0 } };
  Status                   status{ Status::Ok };
  std::vector<std::string> statusReasons; //!< one line per reason, naming the axis
  //! the cost's second derivative at the pose along each axis (per mm^2, per degree^2; central differences of
  //! CurvatureStep at the finest level): small where the images hardly say where the patient is
  std::array<double, 6> curvature{ { 0, 0, 0, 0, 0, 0 } };
  double                cost{ 0.0 };
  SizeValueType         evaluations{ 0 }; //!< DRRs rendered, all views and runs
  SizeValueType         iterations{ 0 };  //!< Powell iterations, all runs
  double                seconds{ 0.0 };
  MethodEnum            method{ MethodEnum::RayCast };
  std::string           metric; //!< RadiographRegistration::GetMetricName(): "mi", "mi+gc", ...
  //! the ray-cast correction rounds made; none without both slabs and the CT (nothing to correct by)
  std::optional<unsigned int> correctionRounds;
  std::vector<ViewResult>     views;
  PoseType                    initialPose{ { 0, 0, 0, 0, 0, 0 } };
  RangeType                   range{ { 5, 5, 5, 5, 5, 5 } };
  std::vector<unsigned int>   levels; //!< the pyramid's shrink factors, coarse to fine
  RadiographEnum              radiograph{ RadiographEnum::LineIntegral };
  //! the couch move that undoes the pose, in the table top's axes of view 0's patient position, and whether it is
  //! within the settings' tolerance (PatientPosition::CorrectionOf)
  PatientPosition::CouchCorrection couch;
  PatientIdentity                  ct; //!< the CT's patient, study and Frame of Reference (DICOM; else empty)
  //! whether a view's file names another patient than the CT's, registered because the settings allowed it
  bool otherPatientAllowed{ false };
  //! what the pose was found from (RegistrationSettings::registrationMethod, resolved): "intensity", "markers" or
  //! "markers+intensity"
  std::string registrationMethod{ "intensity" };
  //! the markers' registration (MarkerRegistration::Result: its pose, degrees of freedom, one entry per CT marker
  //! with the points found and predicted per view, residual, offset, moved); none for an intensity registration
  std::optional<MarkerRegistration::Result> markers;
  //! the size (mm) the radiographs were searched for markers at
  double markerSizeMm{ 0.0 };
  /** The first registration of the whole CT (RegistrationSettings::wholeCTFirst) whose answer started this one: its
   * measure, the pose it found, its status and reasons, the start it gave the region's registration (the pose kept
   * within RangeLimitFraction of the range), its pyramid, DRRs, iterations and seconds (counted in the totals too). */
  struct WholeCTStage
  {
    std::string               metric;
    PoseType                  pose{ { 0, 0, 0, 0, 0, 0 } };
    Status                    status{ Status::Ok };
    std::vector<std::string>  statusReasons;
    PoseType                  regionStart{ { 0, 0, 0, 0, 0, 0 } };
    std::vector<unsigned int> levels;
    SizeValueType             evaluations{ 0 };
    SizeValueType             iterations{ 0 };
    double                    seconds{ 0.0 };
  };
  std::optional<WholeCTStage> wholeCTFirst;
};
} // namespace itk

#endif
