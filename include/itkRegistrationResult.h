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
#include "itkPatientPosition.h"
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
  };

  /** Whether the answer may be acted on as it is: Ok, or AtRangeLimit when a component of the pose lies within
   * 1 - RangeLimitFraction of its range's bound or beyond it (the penalty holds the search there: the patient may
   * be further off than the range lets the registration find). */
  enum class Status : uint8_t
  {
    Ok,
    AtRangeLimit
  };
  static constexpr double RangeLimitFraction = 0.99;
  /** "ok", "at-range-limit": RESULT.json's words. */
  static const char *
  ToName(Status status)
  {
    return status == Status::AtRangeLimit ? "at-range-limit" : "ok";
  }
  /** Sets status and statusReasons from pose and range (RadiographRegistration does, at its answer). */
  void
  AssessRange();

  PoseType                 pose{ { 0, 0, 0, 0, 0, 0 } };
  Status                   status{ Status::Ok };
  std::vector<std::string> statusReasons; //!< one line per reason, naming the axis
  double                   cost{ 0.0 };
  SizeValueType            evaluations{ 0 }; //!< DRRs rendered, all views and runs
  SizeValueType            iterations{ 0 };  //!< Powell iterations, all runs
  double                   seconds{ 0.0 };
  MethodEnum               method{ MethodEnum::RayCast };
  std::string              metric; //!< RadiographRegistration::GetMetricName(): "mi", "mi+gc", ...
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
};
} // namespace itk

#endif
