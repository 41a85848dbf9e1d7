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
#ifndef itkRegistrationSettings_h
#define itkRegistrationSettings_h

#include "LightFieldDRRExport.h"
#include "itkCTRegion.h"
#include "itkDRRImageToImageMetric.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographRegistrationEnums.h"

#include <optional>
#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationSettings
 * \brief What a user chooses of a RadiographRegistration, in one value (RadiographRegistration::Settings): the
 * tool's options and Python's arguments fill it, RadiographRegistration::SetSettings() applies it.
 *
 * The one route by which a registration is configured: each field has one bound, checked in one place
 * (Verify), which the front ends print in their help. What the front ends leave at its default (Powell's step
 * length and value tolerance, the refinement, the box margin, the HU conversion) stays an ITK setter of the
 * registration.
 *
 * \sa RadiographRegistration
 * \ingroup LightFieldDRR
 */
struct LightFieldDRR_EXPORT RegistrationSettings
{
  using PoseType = ProjectionGeometry::PoseType;
  using RangeType = ProjectionGeometry::PoseType; //!< +/- per axis (mm, degrees)
  using RadiographEnum = RadiographRegistrationEnums::Radiograph;

  /** The bounds of the settings a user gives (the front ends check them and print them in their help). */
  static constexpr double       MinimumStepTolerance = 1e-6;
  static constexpr double       MaximumStepTolerance = 10.0;
  static constexpr unsigned int MaximumIterationsLimit = 10000;
  static constexpr unsigned int MaximumNumberOfCorrections = 20;
  static constexpr double       MaximumRestartDegrees = 10.0;
  static constexpr unsigned int MaximumRestartRounds = 10;
  static constexpr unsigned int MaximumRestartSteps = 4;

  /** The measure the front ends (`lfdrr register`, Python's register()) use when the user names none:
   * RadiographRegistration::ParseMetricName's "mi+gc", MI's wide basin then GC's precision, the best measured on
   * radiographs the project did not render (docs/BENCHMARKS.md: every two-view detector image within xi 2 %, where
   * MI alone is biased by scatter; on clean line integrals as good as MI). */
  static constexpr const char * DefaultMetricName = "mi+gc";
  /** The measure with a CT region (a window or a box): "gc". The region's DRR lacks what the radiograph shows
   * around it, so MI's joint histogram has little to match (12.7 mm off on a breathing chest's bone box, where GC
   * ends 1.0 mm off; docs/BENCHMARKS.md "The default measure with a CT region"); on a rigid patient GC is as good. */
  static constexpr const char * RegionDefaultMetricName = "gc";
  /** What a front end registers with when the user names no measure: RegionDefaultMetricName with a region set,
   * else DefaultMetricName. */
  static const char *
  DefaultMetricNameFor(const CTRegion & region)
  {
    return region.IsSet() ? RegionDefaultMetricName : DefaultMetricName;
  }

  //! the similarity measure by its registered name (SimilarityMeasure: "cc", "mi", "gc", or one a program adds)
  std::string    similarity{ "mi" };
  PoseType       initialPose{ { 0, 0, 0, 0, 0, 0 } }; //!< the first run's start, inside the range
  RangeType      range{ { 5, 5, 5, 5, 5, 5 } };       //!< the penalty box, +/- per axis (mm, degrees)
  int            numberOfThreads{ 0 };                //!< of the DRR kernels; 0: all processors
  double         stepTolerance{ 0.1 };                //!< Powell's line tolerance (mm, degrees)
  unsigned int   maximumIterations{ 100 };            //!< Powell's iterations, per run
  unsigned int   numberOfCorrections{ 4 };            //!< ray-cast correction rounds at most (slabs and the CT)
  RadiographEnum radiograph{ RadiographEnum::LineIntegral };
  double         i0{ 0.0 };          //!< the unattenuated intensity of Intensity radiographs; 0: estimated
  bool           collimator{ true }; //!< find collimated borders and leave them out
  //! the couch correction's tolerance (RegistrationResult::couch): mm per translation, degrees per rotation
  double couchToleranceMm{ 2.0 };
  double couchToleranceDegrees{ 1.0 };
  //! register radiographs whose files name another patient than the CT's (PatientIdentity::SamePatientOrWhy);
  //! refused otherwise
  bool allowOtherPatient{ false };
  //! the similarity of the refinement run and the corrections; none: `similarity` throughout. A measure with a
  //! wide basin (MI) finds the pose, a precise one that ignores what the CT lacks (GC) refines it.
  std::optional<std::string> refinementSimilarity;
  //! the image pyramid's binning factors, coarse to fine, ending in 1 (RegistrationPyramid); empty: chosen from
  //! the range (RadiographRegistration::GetLevels)
  std::vector<unsigned int> shrinkFactors;
  //! the part of the CT registered (CTRegion: --hu-min, --hu-max, --ct-box, --box-mode): the ray casts integrate
  //! it, slabs must have been computed with it, and with a box each view compares only the box's shadow
  CTRegion ctRegion;
  //! what the pose is found from: "intensity" (the DRRs), "markers" (RadiographRegistration::SetCTMarkers and the
  //! markers found on the radiographs, MarkerRegistration: no DRR), "markers+intensity" (the markers' pose starts
  //! the intensity registration); empty (the default): markers+intensity where the registration has CT markers,
  //! intensity where it has none
  std::string registrationMethod;
  //! the markers' size (mm, their longest extent) the radiographs are searched at; 0: a gold seed's
  //! (RadiographMarkerDetector::DefaultMarkerSizeMm, 3 mm), or the CT markers' largest where larger
  double markerSizeMm{ 0.0 };
  //! local restarts (degrees; 0, the default: none): after the search and its refinement, the final measure at full
  //! resolution is run again from the answer turned by +/- restartDegrees about each axis through the CT box's centre
  //! (the isocenter without a box), and the answer with the best similarity is kept
  //! (RadiographRegistration::Update). A wider search for the optimum nearest the truth where the measure has
  //! several close ones (a bone box's long axis, docs/BENCHMARKS.md); its DRRs and time count in the result.
  double restartDegrees{ 0.0 };
  //! rounds of local restarts at most (1, the default: one), each from the answer the last one kept; they stop at the
  //! first round that keeps none
  unsigned int restartRounds{ 1 };
  //! the turns of each round of restarts (1, the default: +/- restartDegrees about each axis; N: also 2, ..., N times
  //! restartDegrees, 6 N starts): a bone box's close optima lie up to 3 degrees apart about its long axis
  //! (docs/BENCHMARKS.md)
  unsigned int restartSteps{ 1 };
  //! a first registration of the whole CT (empty, the default: none): its measure (ParseMetricName: "mi+gc"), with no
  //! ctRegion, the pyramid from the range and no restarts; its answer, kept within RangeLimitFraction of the range,
  //! starts the registration of ctRegion, within +/- range of it. Where the soft tissue moved, the whole CT's wide
  //! basin brings the bone's narrow one within reach (docs/BENCHMARKS.md). Needs a ctRegion, and with slabs each view's
  //! View::wholeSlab.
  std::string wholeCTFirst;

  /** A registered measure's name, or two joined by '+' (the first run's, then the refinement's: "mi+gc"), into
   * `similarity` and `refinementSimilarity` (none without '+'); throws for a name nobody registered, listing the
   * registered ones (RadiographRegistration::ParseMetricName). */
  static void
  ParseMetricName(const std::string & name, std::string & similarity,
                  std::optional<std::string> & refinementSimilarity);

  /** Throws a one-line exception that names the field of a value out of its bounds: range (in (0, 90],
   * LightSlabGeometry::VerifyPoseRange), initialPose (inside the range), numberOfThreads (0 to
   * LightFieldDRRMaximumNumberOfThreads), stepTolerance (MinimumStepTolerance to MaximumStepTolerance),
   * maximumIterations (1 to MaximumIterationsLimit), numberOfCorrections (at most MaximumNumberOfCorrections),
   * i0 (finite, 0 or more), shrinkFactors (none, or falling to 1: RegistrationPyramid::VerifyShrinkFactors),
   * similarity and refinementSimilarity (registered measures), couchToleranceMm and couchToleranceDegrees
   * (PatientPosition::VerifyTolerance), registrationMethod (empty, intensity, markers or markers+intensity),
   * markerSizeMm (0 or a positive size up to 50 mm), restartDegrees (0 to MaximumRestartDegrees), restartRounds (1 to
   * MaximumRestartRounds), restartSteps (1 to MaximumRestartSteps), wholeCTFirst (empty, or registered measures with a
   * ctRegion). */
  void
  Verify() const;
};
} // namespace itk

#endif
