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
#include "itkRegistrationResultJSON.h"
#include "itkPoseErrorMeasures.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace itk
{
namespace
{
// What a file says of its patient, study and frame: the keys a record-and-verify system matches on; none for a
// file that is not DICOM.
nlohmann::json
IdentityJSON(const PatientIdentity & id)
{
  nlohmann::json out = nlohmann::json::object();
  auto           put = [&out](const char * key, const std::string & value) {
    if (!value.empty())
    {
      out[key] = value;
    }
  };
  put("patient_id", id.patientID);
  put("patient_name", id.patientName);
  put("study_instance_uid", id.studyInstanceUID);
  put("series_instance_uid", id.seriesInstanceUID);
  put("sop_instance_uid", id.sopInstanceUID);
  put("frame_of_reference_uid", id.frameOfReferenceUID);
  return out;
}

// RESULT.json's "couch" object.
nlohmann::json
CouchJSON(const PatientPosition::CouchCorrection & c)
{
  return { { "patient_position", PatientPosition::ToName(c.position) },
           { "couch_deg", c.couchDegrees },
           { "lateral_mm", c.lateral },
           { "longitudinal_mm", c.longitudinal },
           { "vertical_mm", c.vertical },
           { "pitch_deg", c.pitch },
           { "roll_deg", c.roll },
           { "yaw_deg", c.yaw },
           { "within_tolerance", c.withinTolerance },
           { "tolerance_mm", c.toleranceMm },
           { "tolerance_deg", c.toleranceDegrees } };
}
} // namespace

std::string
RegistrationResultJSON::FormatCouch(const PatientPosition::CouchCorrection & couch)
{
  return CouchJSON(couch).dump();
}

std::string
RegistrationResultJSON::Format(const RegistrationResult & r, const PoseType * truePose,
                               const ProjectionGeometry * poseGeometry, const std::vector<PointType> & targets)
{
  nlohmann::json result;
  result["pose"] = r.pose;
  result["status"] = RegistrationResult::ToName(r.status);
  result["status_reasons"] = r.statusReasons;
  result["curvature"] = r.curvature;
  result["metric"] = r.metric;
  result["method"] = RadiographRegistrationEnums::ToName(r.method);
  if (r.correctionRounds)
  {
    result["correction_rounds"] = *r.correctionRounds;
  }
  result["cost"] = r.cost;
  result["evaluations"] = r.evaluations;
  result["iterations"] = r.iterations;
  result["seconds"] = r.seconds;
  result["initial_pose"] = r.initialPose;
  result["range"] = r.range;
  result["pyramid"] = r.levels;
  result["radiograph_type"] = RadiographRegistrationEnums::ToShortName(r.radiograph);
  nlohmann::json views = nlohmann::json::array();
  for (const auto & v : r.views)
  {
    nlohmann::json view;
    view["radiograph"] = v.name;
    view["weight"] = v.weight;
    view["similarity"] = v.similarity;
    view["pixels_used"] = v.usedPixels;
    view["collimator_borders"] = v.collimatorBorders;
    view["dicom"] = IdentityJSON(v.identity);
    view["start_correlation"] = v.startCorrelation;
    view["inverted"] = v.inverted;
    if (r.radiograph == RadiographRegistrationEnums::Radiograph::Intensity)
    {
      view["i0"] = v.i0;
    }
    views.push_back(view);
  }
  result["views"] = views;
  result["couch"] = CouchJSON(r.couch);
  result["registration_method"] = r.registrationMethod;
  if (r.registrationMethod == "markers")
  {
    result["method"] = "markers";
  }
  if (r.markers)
  {
    const auto & mr = *r.markers;
    const auto   pixels = [](const std::vector<std::optional<MarkerRegistration::PixelType>> & list) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto & p : list)
      {
        out.push_back(p ? nlohmann::json{ (*p)[0], (*p)[1] } : nlohmann::json());
      }
      return out;
    };
    const auto     number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
    nlohmann::json markers = nlohmann::json::array();
    for (const auto & m : mr.markers)
    {
      markers.push_back({ { "ct", { m.ct[0], m.ct[1], m.ct[2] } },
                          { "views", pixels(m.found) },
                          { "predicted", pixels(m.predicted) },
                          { "residual_mm", number(m.residual) },
                          { "offset_mm", number(m.offset) },
                          { "moved", m.moved } });
    }
    result["markers"] = markers;
    result["degrees_of_freedom"] = mr.degreesOfFreedom;
    result["marker_registration"] = {
      { "pose", mr.pose },       { "initial_pose", mr.initialPose },    { "degrees_of_freedom", mr.degreesOfFreedom },
      { "pairs", mr.pairs },     { "rms_residual_mm", mr.rmsResidual }, { "iterations", mr.iterations },
      { "seconds", mr.seconds }, { "detections", mr.detections },       { "marker_size_mm", r.markerSizeMm },
      { "notes", mr.notes }
    };
  }
  if (r.wholeCTFirst)
  {
    const auto & w = *r.wholeCTFirst;
    result["whole_ct_first"] = { { "metric", w.metric },
                                 { "pose", w.pose },
                                 { "status", RegistrationResult::ToName(w.status) },
                                 { "status_reasons", w.statusReasons },
                                 { "region_start", w.regionStart },
                                 { "pyramid", w.levels },
                                 { "evaluations", w.evaluations },
                                 { "iterations", w.iterations },
                                 { "seconds", w.seconds } };
  }
  result["ct_dicom"] = IdentityJSON(r.ct);
  result["other_patient_allowed"] = r.otherPatientAllowed;
  if (truePose)
  {
    result["true_pose"] = *truePose;
    result["xi_percent"] = PoseErrorMeasures::TotalError(*truePose, r.pose, r.range);
    PoseType error;
    for (int a = 0; a < 6; ++a)
    {
      error[a] = r.pose[a] - (*truePose)[a];
    }
    result["error_per_axis"] = error;
    if (poseGeometry)
    {
      result["isocenter_error_mm"] = PoseErrorMeasures::MeanTargetRegistrationError(
        *poseGeometry, *truePose, r.pose, { poseGeometry->GetIsocenter() });
      if (!targets.empty())
      {
        result["mtre_mm"] = PoseErrorMeasures::MeanTargetRegistrationError(*poseGeometry, *truePose, r.pose, targets);
      }
    }
  }
  return result.dump(2) + "\n";
}
} // namespace itk
