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
#ifndef itkRegistrationResultJSON_h
#define itkRegistrationResultJSON_h

#include "LightFieldDRRExport.h"
#include "itkRegistrationResult.h"

#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationResultJSON
 * \brief A RegistrationResult as the one JSON object the front ends write (`lfdrr register`'s RESULT.json) and
 * return (Python's register()).
 *
 * Keys: pose, metric, method, correction_rounds (with slabs and the CT), cost, evaluations (DRRs, all views),
 * iterations, seconds, initial_pose, range, pyramid (the levels' factors), radiograph_type and views (per view:
 * radiograph, weight, similarity at the pose, pixels_used, collimator_borders, i0 for intensities, dicom: what
 * its file says of patient_id, patient_name, study_instance_uid, series_instance_uid, sop_instance_uid and
 * frame_of_reference_uid, empty for other files), ct_dicom (the CT's, the same keys), other_patient_allowed (a
 * view of another patient registered because the settings allowed it); with a true
 * pose also true_pose, xi_percent (PoseErrorMeasures::TotalError over the result's range), error_per_axis (found
 * less true: mm, mm, mm, degrees, degrees, degrees), and with the mTRE's geometry isocenter_error_mm (how far the
 * found pose puts the isocenter from where the true pose does) and, with target points, mtre_mm. status ("ok",
 * "at-range-limit", "weak") and status_reasons say whether the answer may be acted on, curvature how firmly the
 * images hold each axis (RegistrationResult). registration_method says what the pose was found from
 * ("intensity", "markers", "markers+intensity"); a markers registration's method is "markers" (no DRR rendered).
 * With markers: degrees_of_freedom (6, or 3: translations only), markers (one entry per CT marker: ct [x, y, z]
 * world mm, views [[i, j] or null per view: the pixel where it was found], predicted (its projection at the pose,
 * per view), residual_mm (mm at the isocenter; null where found in no view), offset_mm (triangulated against the
 * pose; null where found in fewer than two views), moved) and marker_registration (pose, initial_pose,
 * degrees_of_freedom, pairs, rms_residual_mm, iterations, seconds, detections per view, marker_size_mm, notes).
 * Two-space indentation and a final newline.
 *
 * \sa RegistrationResult, RadiographRegistration::GetResultAsJSON
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RegistrationResultJSON
{
public:
  using PoseType = RegistrationResult::PoseType;

  using PointType = ProjectionGeometry::PointType;

  /** The couch correction as RESULT.json's "couch" object (patient_position, couch_deg, lateral_mm,
   * longitudinal_mm, vertical_mm, pitch_deg, roll_deg, yaw_deg, within_tolerance, tolerance_mm, tolerance_deg),
   * on one line: what a tracked frame's couch is in Python's track(). */
  static std::string
  FormatCouch(const PatientPosition::CouchCorrection & couch);

  static std::string
  Format(const RegistrationResult & result, const PoseType * truePose = nullptr,
         const ProjectionGeometry * poseGeometry = nullptr, const std::vector<PointType> & targets = {});
};
} // namespace itk

#endif
