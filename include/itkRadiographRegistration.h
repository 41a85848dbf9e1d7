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
#ifndef itkRadiographRegistration_h
#define itkRadiographRegistration_h

#include "LightFieldDRRExport.h"
#include "itkCTMarkerDetector.h"
#include "itkDRRImageToImageMetric.h"
#include "itkImageRegistrationMethod.h"
#include "itkPenalisedImageToImageMetric.h"
#include "itkEuler3DTransform.h"
#include "itkMultiViewDRRImageToImageMetric.h"
#include "itkLightSlab.h"
#include "itkPowellOptimizer.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographPreparation.h"
#include "itkRadiographRegistrationEnums.h"
#include "itkRegistrationResult.h"
#include "itkRegistrationSettings.h"

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

namespace itk
{
/** \class RadiographRegistration
 * \brief 2D-3D registration of one to eight radiographs to a CT at one pose, wired as the paper designs it:
 * ImageRegistrationMethod + PowellOptimizer + Euler3DTransform (ZYX, centred on the isocenter) +
 * PenalisedImageToImageMetric around MultiViewDRRImageToImageMetric, the weighted mean of one
 * DRRImageToImageMetric (MI, CC or gradient correlation) per view, with the light field (a slab per view) or the
 * exact ray caster (SetCT only).
 *
 * Views (AddView) are radiographs, each with its own geometry, light slab, mask and weight; their geometries
 * must share the isocenter (the pose's centre) and differ. SetRadiograph, SetGeometry and SetSlab are the
 * shorthand for view 0 of a one-view registration. With Settings::radiograph Intensity, each radiograph is
 * converted to line integrals -ln(I / I0) (I0 given or estimated, RadiographToLineIntegralImageFilter); with
 * Settings::collimator (the default), collimated borders are found (CollimatorMaskImageFilter) and left out,
 * as are the pixels outside a view's mask: they do not enter the similarity.
 *
 * Each radiograph is a fixed image, as a one-slice 3-D image on the detector plane; the CT is the moving
 * image; the transform maps the detector into the CT, so it is the inverse \f$G^{-1}\f$ of the pose motion,
 * and GetPose() reports the pose \f$v\f$ of docs/CONVENTIONS.md §2 (mm, degrees). The penalty box is
 * \f$\pm\varepsilon\f$ (Settings::range) on the pose (mapped to and from the transform's parameters,
 * PenalisedImageToImageMetric:: SetBoxCoordinates), around the nominal pose, within the light slab's range, widened by
 * 5 % (SetBoxMargin): a true pose on the range's boundary then lies inside the box, not in the penalty's wall, where
 * Powell's combined directions stall. The light slab covers the widened box: LightSlabGeometry::Fit pads its planes by
 * 5 % of their extent, which is more. Scales make a unit step 1 mm or 1 degree; Powell's line (step) tolerance is 0.1
 * (the paper's, Settings::stepTolerance), its value tolerance 1e-6, at most 100 iterations
 * (Settings::maximumIterations).
 *
 * A second Powell run, from the first one's result with fresh (axis) directions, a step of 0.25 and a line
 * tolerance of 0.01 (SetRefinementStepTolerance; 0 turns it off), refines the pose. A single projection sees
 * the depth (along the beam) only through magnification, so the cost is flat along it and coupled to the
 * other axes: with 0.1 alone, depth errors of 1 mm (xi 4.6 %) remain where the path meets the box's wall.
 * GetNumberOfIterations() and GetNumberOfEvaluations() count every run.
 *
 * Local restarts (Settings::restartDegrees, 0 = off, the default): after the refinement, the final measure at full
 * resolution is searched again from six starts, the answer turned by +/- restartDegrees about each axis through the
 * (Settings::restartSteps N: 6 N starts, also by +/- 2, ..., N times restartDegrees) CT box's centre (the isocenter
 * without a box; a small turn w about a point at d from the isocenter is the pose's rotation plus the shift -w x d that
 * keeps the point in place), each clamped into the range (and the trust region); the best of them is refined and kept
 * where the registration's metric (the views' weighted mean) is better there than at the answer;
 * Settings::restartRounds rounds at most, each from the answer the last one kept, until one keeps none. The
 * corrections, the result's range, curvature and weak checks then start from the kept answer; its DRRs and time are
 * counted in the result. Where a measure has several optima close together (a bone box turned about its own long axis)
 * this finds the one nearest the truth that a single Powell walk misses (docs/BENCHMARKS.md).
 *
 * Two registrations (Settings::wholeCTFirst, a measure's name; with a CT region only): the whole CT is registered
 * first (no region; each view's View::wholeSlab with slabs; the pyramid from the range, no restarts), and its answer,
 * each axis kept within RegistrationResult::RangeLimitFraction of the range, starts the registration of the region
 * with the settings as given, searched within +/- the range about that start (the trust region, unless one is set:
 * the bone lies near where the whole CT put it; a search that runs further ends at that bound, at-range-limit). The
 * result is the second's, with the first's in RegistrationResult::wholeCTFirst and both runs' DRRs, iterations and time
 * counted; its initial pose is the one given.
 *
 * With both a slab and the CT (SetSlab and SetCT), the light field registers and the exact ray caster
 * corrects it (RayCastCorrection, at most Settings::numberOfCorrections rounds, default 4; 0 turns it off): at the
 * found pose, the difference between the ray-cast and the light-field DRR is added to every later light-field DRR
 * (DRRImageToImageMetric::SetCorrection), and a refinement run starts from there; the rounds stop when one
 * moves every axis by less than the step tolerance. This is defect correction:
 * the light field's interpolation error changes little over the refinement's small moves, so the corrected
 * cost is the exact cost near the pose, for two DRRs per round. Along the depth, where the cost is flattest,
 * the interpolation error still varies with the pose, so the rounds converge geometrically (by about 0.6 per
 * round on the head volume's worst case). They remove the depth bias that the interpolation leaves on coarse
 * CTs (measured in docs/BENCHMARKS.md).
 *
 * What a user chooses is one value, Settings (SetSettings; Settings::Verify refuses bad values); the ITK
 * setters are for the inputs (CT, views, names) and for what the front ends leave at its default (Powell's
 * step length and value tolerance, the refinement, the box margin, the HU conversion, parallel views).
 * Each view's radiograph is made a fixed image by RadiographPreparation (conversion, collimator, mask, the
 * pyramid's binning); the levels are RegistrationPyramid's; the DRR renderer of each view comes from an
 * InterpolatorFactory (SetInterpolatorFactory; by default the light field with a slab, the exact ray caster
 * without), so a new projector needs no change here. Update() ends in a RegistrationResult (GetResult), which
 * RegistrationResultJSON writes.
 *
 * \sa RegistrationSettings, RadiographPreparation, RegistrationPyramid, RayCastCorrection, RegistrationResult,
 * RegistrationResultJSON
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RadiographRegistration : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RadiographRegistration);

  using Self = RadiographRegistration;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RadiographRegistration, Object);

  using CTImageType = Image<float, 3>;
  using RadiographType = Image<float, 2>;
  using PoseType = ProjectionGeometry::PoseType;
  using RangeType = LightSlabGeometry::RangeType;
  using MetricType = DRRImageToImageMetric<CTImageType, CTImageType>;
  using SimilarityEnum = MetricType::SimilarityEnum;
  using MethodEnum = RadiographRegistrationEnums::Method;
  using TransformType = Euler3DTransform<double>;
  using RegistrationMethodType = ImageRegistrationMethod<CTImageType, CTImageType>;
  using InterpolatorType = RegistrationMethodType::InterpolatorType;
  using PenalisedMetricType = PenalisedImageToImageMetric<CTImageType, CTImageType>;
  using MultiViewMetricType = MultiViewDRRImageToImageMetric<CTImageType, CTImageType>;
  using RadiographEnum = RadiographRegistrationEnums::Radiograph;
  using MaskImageType = RadiographPreparation::MaskImageType;
  /** What Update() found for each view (RegistrationResult::ViewResult: similarity, i0, usedPixels,
   * collimatorBorders, finalDRR, name, weight). */
  using ViewResult = RegistrationResult::ViewResult;

  /** One radiograph: its pixels, geometry, light slab (none: ray casts through the CT), mask (non-zero = use;
   * none: every pixel), weight in the mean of the similarities, and the names its refusals use. */
  struct View
  {
    RadiographType::ConstPointer     radiograph;
    ProjectionGeometry::ConstPointer geometry;
    LightSlab::ConstPointer          slab;
    //! the light slab of the whole CT (no CTRegion) that Settings::wholeCTFirst's first registration renders with
    LightSlab::ConstPointer        wholeSlab;
    MaskImageType::ConstPointer    mask;
    double                         weight{ 1.0 };
    std::string                    name;
    std::string                    slabName;
    std::string                    wholeSlabName;
    std::string                    maskName;
    RadiographPreparation::ROIType roi;      //!< a region drawn on the radiograph (--roi; empty: every pixel)
    PatientIdentity                identity; //!< what its file says of patient, study and frame (DICOM)
  };

  /** A radiograph's polarity from its correlation with the DRR at the initial pose (over the pixels used): at
   * InvertedCorrelation or below it is stored bone-dark and is registered inverted (its line integrals negated;
   * ViewResult::inverted); between that and UnclearCorrelation the decision is not clear and Update() refuses the
   * view; above, it is as a DRR (docs/RELIABILITY.md has the measurements). */
  static constexpr double InvertedCorrelation = -0.3;
  static constexpr double UnclearCorrelation = -0.1;

  /** How far apart (mm) the views' isocenters, sources and detector origins may be and still be "the same". */
  static constexpr double IsocenterTolerance = ProjectionGeometry::ViewTolerance;

  void
  AddView(const View & view);
  void
  RemoveAllViews();
  unsigned int
  GetNumberOfViews() const
  {
    return static_cast<unsigned int>(m_Views.size());
  }
  const View &
  GetView(unsigned int view) const;
  const ViewResult &
  GetViewResult(unsigned int view) const;

  /** What a user chooses of a registration, in one value (RegistrationSettings: similarity, initialPose, range,
   * numberOfThreads, stepTolerance, maximumIterations, numberOfCorrections, radiograph, i0, collimator,
   * refinementSimilarity, shrinkFactors; Verify()): the tool's options and Python's arguments fill it,
   * SetSettings() applies it. */
  using Settings = RegistrationSettings;
  /** The bounds of the settings a user gives (the front ends check them and print them in their help). */
  static constexpr double       MinimumStepTolerance = Settings::MinimumStepTolerance;
  static constexpr double       MaximumStepTolerance = Settings::MaximumStepTolerance;
  static constexpr unsigned int MaximumIterationsLimit = Settings::MaximumIterationsLimit;
  static constexpr unsigned int MaximumNumberOfCorrections = Settings::MaximumNumberOfCorrections;

  /** Verifies and applies the settings (throws, keeping the ones before, for a bad value). */
  void
  SetSettings(const Settings & settings);
  Settings
  GetSettings() const;

  /** What the CT is called in Update()'s refusals (its file name, say); default "the CT". Each view has its
   * own names (View::name, View::slabName). */
  itkSetStringMacro(CTName);
  itkGetStringMacro(CTName);

  /** The CT's patient, study and Frame of Reference (RTImageFile::ReadIdentity; empty: not known). Update()
   * refuses a view whose identity names another patient (PatientIdentity::SamePatientOrWhy) unless the settings
   * allow it; the result records both. */
  void
  SetCTIdentity(const PatientIdentity & identity)
  {
    m_CTIdentity = identity;
    this->Modified();
  }
  const PatientIdentity &
  GetCTIdentity() const
  {
    return m_CTIdentity;
  }

  itkSetConstObjectMacro(CT, CTImageType);
  itkGetConstObjectMacro(CT, CTImageType);

  /** The CT's markers (CTMarkerDetector: detected in the CT, or read from a list or a Structure Set; world mm). With
   * them, Update() registers by markers (Settings::registrationMethod, GetRegistrationMethod()): each view's
   * radiograph is searched for markers at their size (RadiographMarkerDetector, inside the view's mask), the
   * pose solved from them (MarkerRegistration, from Settings::initialPose); "markers" ends there (no DRR, no slab
   * or CT image needed), "markers+intensity" starts the intensity registration from the markers' pose (refused to
   * start outside the range: the result is then the markers' pose, at-range-limit). A moved marker is a reason
   * of the status, not a change of it; a markers' fit whose root mean square residual exceeds
   * MarkerRegistration::WeakResidual, or from one view, is Weak. */
  void
  SetCTMarkers(const std::vector<CTMarker> & markers)
  {
    m_CTMarkers = markers;
    this->Modified();
  }
  const std::vector<CTMarker> &
  GetCTMarkers() const
  {
    return m_CTMarkers;
  }
  /** Settings::registrationMethod, or where it is empty markers+intensity with CT markers and intensity without. */
  std::string
  GetRegistrationMethod() const;
  /** The one-view shorthand: view 0's slab, radiograph, geometry and slab name (view 0 is made if need be). */
  void
  SetSlab(const LightSlab * slab);
  const LightSlab *
  GetSlab() const;
  void
  SetRadiograph(const RadiographType * radiograph);
  const RadiographType *
  GetRadiograph() const;
  void
  SetGeometry(const ProjectionGeometry * geometry);
  const ProjectionGeometry *
  GetGeometry() const;
  void
  SetSlabName(const std::string & name);
  /** A registered measure's name ("mi", "cc", "gc", or one a program added, SimilarityMeasure), or two joined by
   * '+' (the first run's, then the refinement's: "mi+gc"); and back (throws for a name nobody registered). */
  std::string
  GetMetricName() const;
  static void
  ParseMetricName(const std::string & name, std::string & similarity,
                  std::optional<std::string> & refinementSimilarity);
  /** The levels Update() runs (RegistrationPyramid::Levels): Settings::shrinkFactors, or, when none are set,
   * chosen from the range and the views' detectors. Throws for factors that leave a radiograph less than 16
   * pixels on a side. */
  std::vector<unsigned int>
  GetLevels() const;
  /** RegistrationPyramid::ParseShrinkFactors: "auto" (none) or "4,2,1". */
  static std::vector<unsigned int>
  ParseShrinkFactors(const std::string & text);
  itkSetMacro(ValueTolerance, double);
  itkGetConstMacro(ValueTolerance, double);
  itkSetMacro(StepLength, double);
  itkGetConstMacro(StepLength, double);
  itkSetMacro(RefinementStepTolerance, double);
  itkGetConstMacro(RefinementStepTolerance, double);
  itkSetMacro(RefinementStepLength, double);
  itkGetConstMacro(RefinementStepLength, double);
  itkSetClampMacro(BoxMargin, double, 0.0, 0.05);
  itkGetConstMacro(BoxMargin, double);
  /** Render light-field views at once, one per thread (MultiViewDRRImageToImageMetric::ParallelViews);
   * default on (faster with two or more views, docs/BENCHMARKS.md). Ray-cast views always render one after the
   * other: they share the CT's pipeline. */
  itkSetMacro(ParallelViews, bool);
  itkGetConstMacro(ParallelViews, bool);
  itkBooleanMacro(ParallelViews);
  /** At most this many of Powell's passes over its directions in each run (the search, the refinement, each
   * correction round; the coarse levels too); 0 (the default): Settings::maximumIterations alone decides
   * (PowellOptimizer's iterations 0 to maximumIterations, one pass each). From a start within a frame's move of
   * the answer, one pass finds it (RegistrationTracker, docs/BENCHMARKS.md "Tracking a cine"). */
  itkSetMacro(MaximumPasses, unsigned int);
  itkGetConstMacro(MaximumPasses, unsigned int);
  /** Settings::restartDegrees's runs: each turned start is searched by at most RestartPasses Powell passes (default 2)
   * with a step of RestartStepLength (default 1) and a line tolerance of RestartStepTolerance (default 0: the
   * settings' stepTolerance); the one of them that ends best is refined (RestartRefinement, default on: the
   * refinement's step and tolerance, SetRefinementStepTolerance) and kept where its similarity beats the answer's.
   * RestartAxes: which turns are started, bit 0 about x, 1 about y, 2 about z (default 7: all six starts). */
  itkSetMacro(RestartPasses, unsigned int);
  itkGetConstMacro(RestartPasses, unsigned int);
  itkSetMacro(RestartStepLength, double);
  itkGetConstMacro(RestartStepLength, double);
  itkSetMacro(RestartStepTolerance, double);
  itkGetConstMacro(RestartStepTolerance, double);
  itkSetMacro(RestartRefinement, bool);
  itkGetConstMacro(RestartRefinement, bool);
  itkBooleanMacro(RestartRefinement);
  itkSetClampMacro(RestartAxes, unsigned int, 1u, 7u);
  itkGetConstMacro(RestartAxes, unsigned int);
  /** A trust region about the start: the search stays within +/- `halfWidths` (tx, ty, tz mm, rx, ry, rz degrees)
   * of Settings::initialPose as well as inside the range's box (the penalty box is their intersection), and an
   * answer at its bound (RegistrationResult::RangeLimitFraction of a half-width from the start) is
   * Status::AtRangeLimit with a reason naming the trust region. Each half-width positive and finite. None (the
   * default, ClearTrustRegion()): the range's box alone. */
  void
  SetTrustRegion(const RangeType & halfWidths);
  void
  ClearTrustRegion();
  const std::optional<RangeType> &
  GetTrustRegion() const
  {
    return m_TrustRegion;
  }
  /** Tracking: an Update() on the views of the last one (the same geometries, slabs, masks, weights, CT and settings
   * but the initial pose: only the radiographs' pixels differ) reuses what that one decided that the new pixels
   * are not to change: each view's polarity (no DRR rendered at the start; ViewResult::startCorrelation and
   * inverted are those of the Update() that decided it). Anything else that differs decides afresh. The answers
   * are those of a fresh Update() with that polarity. Default off. */
  itkSetMacro(ReuseAcrossUpdates, bool);
  itkGetConstMacro(ReuseAcrossUpdates, bool);
  itkBooleanMacro(ReuseAcrossUpdates);
  /** The HU conversion of the exact ray caster (the default interpolators and the corrections). */
  itkSetMacro(ConvertHUToAttenuation, bool);
  itkGetConstMacro(ConvertHUToAttenuation, bool);
  itkSetMacro(WaterAttenuation, double);
  itkGetConstMacro(WaterAttenuation, double);

  /** The DRR renderer (projector) of a view: an interpolator that ImageRegistrationMethod and the view's
   * DRRImageToImageMetric evaluate. Update() asks it once per view and pyramid level. None set (the default, or
   * a null factory): MakeDefaultInterpolatorFactory with this registration's HU conversion. */
  using InterpolatorFactory = std::function<InterpolatorType::Pointer(const View &)>;
  void
  SetInterpolatorFactory(const InterpolatorFactory & factory);
  const InterpolatorFactory &
  GetInterpolatorFactory() const
  {
    return m_InterpolatorFactory;
  }
  /** The light-field interpolator with a slab, the exact ray caster (with this HU conversion) without. */
  static InterpolatorFactory
  MakeDefaultInterpolatorFactory(bool convertHUToAttenuation, double waterAttenuation,
                                 const CTRegion & region = CTRegion());

  /** A restart's start (Settings::restartDegrees): `pose` turned by `degrees` about axis `axis` (0 x, 1 y, 2 z)
   * through the point `offset` (mm) from the isocenter, to first order in the turn: the angle added to the pose's,
   * the translation less w x offset, so that the point stays where the pose puts it (within |w| |offset| times the
   * pose's rotation). */
  static PoseType
  TurnedPose(const PoseType & pose, unsigned int axis, double degrees, const std::array<double, 3> & offset);

  /** The method the inputs make: a slab alone the light field, the CT alone the ray cast, both the light field
   * corrected by ray casts (unless Settings::numberOfCorrections is 0). */
  MethodEnum
  GetMethod() const;

  /** Runs the registration; throws with a one-line reason on bad input: no view or more than eight, a
   * radiograph or mask off its geometry's detector grid, an empty mask, views with and without slabs, two views
   * with one geometry or with different isocenters, bad settings (Settings::Verify), a range beyond a slab's, a
   * slab computed for another geometry or from another CT, a source inside the CT. */
  void
  Update();

  /** Asks a running Update() to stop, from any thread (an observer of the optimiser's IterationEvent, say): the
   * optimiser stops at its next iteration and Update() throws ProcessAborted. The next Update() starts afresh. */
  void
  RequestAbort();

  /** What the last Update() found, and the parts of it the front ends read most. */
  const RegistrationResult &
  GetResult() const
  {
    return m_Result;
  }
  const PoseType &
  GetPose() const
  {
    return m_Result.pose;
  }
  double
  GetCost() const
  {
    return m_Result.cost;
  }
  SizeValueType
  GetNumberOfEvaluations() const
  {
    return m_Result.evaluations;
  }
  SizeValueType
  GetNumberOfIterations() const
  {
    return m_Result.iterations;
  }
  double
  GetSeconds() const
  {
    return m_Result.seconds;
  }
  /** The correction rounds the last Update() made. */
  unsigned int
  GetNumberOfCorrectionRounds() const
  {
    return m_Result.correctionRounds.value_or(0);
  }
  /** The DRR of view 0 at the found pose (GetViewResult for the others). */
  const RadiographType *
  GetFinalDRR() const
  {
    return m_Result.views.empty() ? nullptr : m_Result.views[0].finalDRR.GetPointer();
  }
  /** View `view`'s radiograph as the similarity compares it, at full resolution: what Update() prepares from it
   * with the settings (RadiographPreparation: line integrals, the pixels used). Throws as Update() would. */
  RadiographPreparation::PreparedView
  PrepareView(unsigned int view) const;
  /** The DRR of view `view` at `pose` (docs/CONVENTIONS.md §2) on its detector's grid, rendered by the projector the
   * registration renders that view with (the interpolator factory's: the light field of its slab, uncorrected, or
   * the exact ray caster through the CT): the review sheet's DRR at the initial pose. */
  RadiographType::Pointer
  RenderDRR(unsigned int view, const PoseType & pose) const;
  /** The optimiser, to observe its IterationEvent. */
  itkGetModifiableObjectMacro(Optimizer, PowellOptimizer);

  /** The result of the last Update() as one JSON object (RegistrationResultJSON::Format), with a true pose
   * also true_pose, xi_percent, error_per_axis, isocenter_error_mm (the first view's isocenter) and, with the CT,
   * mtre_mm over its target points. What the front ends write and return. */
  std::string
  GetResultAsJSON(const PoseType * truePose = nullptr) const;

protected:
  RadiographRegistration();
  ~RadiographRegistration() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  using PreparedView = RadiographPreparation::PreparedView;

  // The steps of Update(), in order.
  void
  VerifyInputs() const;
  /** The markers' pose (SetCTMarkers), their size in `size`; throws as MarkerRegistration does. */
  MarkerRegistration::Result
  RegisterByMarkers(double & size) const;
  /** The intensity registration from Settings::initialPose: with Settings::wholeCTFirst the whole CT's first, then
   * the region's from its answer; else RegisterByIntensity() alone. */
  void
  UpdateByIntensity();
  /** One intensity registration with the settings as they are: the pyramid, refinement, restarts, corrections. */
  void
  RegisterByIntensity();
  /** A result afresh, as a run records it before it starts: which run (method, `metric`, start, range), of which
   * views and CT; what it finds comes at its end. */
  RegistrationResult
  FreshResult(const std::string & metric) const;
  /** Why a view's file is of another patient than the CT's or view 1's (PatientIdentity::SamePatientOrWhy);
   * empty if none is. */
  std::string
  OtherPatient() const;
  /** Each view's polarity against the DRR at the initial pose: records it, inverts a bone-dark radiograph, refuses
   * one whose polarity is not clear (InvertedCorrelation, UnclearCorrelation). */
  void
  AssessPolarity(std::vector<PreparedView> & prepared);
  /** Each view made a fixed image (RadiographPreparation); its I0, used pixels and borders go to the result. */
  std::vector<PreparedView>
  PrepareViews();
  /** The CT, or (light field only) a one-voxel stand-in at the isocenter (the moving image). */
  CTImageType::ConstPointer
  MakeMovingImage() const;
  /** The weighted mean of the views' similarities, each view's interpolator from the factory. */
  MultiViewMetricType::Pointer
  MakeMultiViewMetric(const std::vector<PreparedView> &        prepared,
                      std::vector<InterpolatorType::Pointer> & interpolators) const;
  /** The similarity inside the box +/- range (widened by BoxMargin) on the pose. */
  PenalisedMetricType::Pointer
  MakePenalisedMetric(MultiViewMetricType * similarity) const;
  void
  ConfigureOptimizer();

  CTImageType::ConstPointer m_CT;
  std::vector<CTMarker>     m_CTMarkers;
  std::string               m_CTName{ "the CT" };
  PatientIdentity           m_CTIdentity;
  std::vector<View>         m_Views;
  Settings                  m_Settings;
  bool                      m_ParallelViews{ true };
  double                    m_ValueTolerance{ 1e-6 };
  double                    m_StepLength{ 1.0 };
  double                    m_RefinementStepTolerance{ 0.01 };
  double                    m_RefinementStepLength{ 0.25 };
  double                    m_BoxMargin{ 0.05 };
  bool                      m_ConvertHUToAttenuation{ true };
  double                    m_WaterAttenuation{ 0.02 };
  InterpolatorFactory       m_InterpolatorFactory;
  PowellOptimizer::Pointer  m_Optimizer;
  RegistrationResult        m_Result;
  std::atomic<bool>         m_AbortRequested{ false };
  unsigned int              m_MaximumPasses{ 0 };
  unsigned int              m_RestartPasses{ 2 };
  double                    m_RestartStepLength{ 1.0 };
  double                    m_RestartStepTolerance{ 0.0 };
  bool                      m_RestartRefinement{ true };
  unsigned int              m_RestartAxes{ 7 };
  std::optional<RangeType>  m_TrustRegion;
  bool                      m_ReuseAcrossUpdates{ false };
  // What ReuseAcrossUpdates keeps from one Update() to the next (defined in the .cxx).
  struct Reused;
  std::shared_ptr<Reused> m_Reused;
};
} // namespace itk

#endif
