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
#ifndef itkRegistrationTracker_h
#define itkRegistrationTracker_h

#include "LightFieldDRRExport.h"
#include "itkRadiographRegistration.h"

#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationTracker
 * \brief Tracks a cine: frame set after frame set (one radiograph per view), each registered by one
 * RadiographRegistration from the last good answer, with settings made for small steps.
 *
 * The views (geometry, light slab or the CT, mask, weight) are given once (AddView, their radiographs ignored),
 * with the registration's settings (SetSettings: similarity, range, threads, radiograph type, ...). Track() takes
 * one radiograph per view, starts the registration from the last good pose (or, with SetPrediction, the
 * default, from the constant-velocity prediction of the last two good poses, where both are the last two frames), and
 * records a Frame: pose, seconds of the registration (Update() alone: preparing the fixed images, the search, the
 * answer's checks), status. The settings for small steps (MakeTrackingSettings): one pyramid level (no binning: from
 * the last pose it renders the fewest DRRs, docs/BENCHMARKS.md), Powell's first step TrackingStepLength mm or degrees
 * instead of 1, the refinement's line tolerance TrackingRefinementStepTolerance instead of 0.01, at most
 * TrackingIterations iterations per run. The registration itself is set for tracking: TrackingPasses of Powell's passes
 * per run where the frame starts from the last frame's answer (RadiographRegistration::SetMaximumPasses; a frame's move
 * needs one; the first frame and one after a flagged frame start further off and run the settings' iterations), each
 * view's polarity decided on the first frame and kept (RadiographRegistration::ReuseAcrossUpdates: no DRR per frame for
 * it), and a trust region about each frame's start of TrustRegionFactor times the jump thresholds (SetTrustRegion): the
 * search does not wander beyond what the jump test would refuse anyway.
 *
 * A frame is flagged (FrameStatus other than Ok) when its answer lies at the range's limit or is weak
 * (RegistrationResult::Status), or jumps from the start pose by more than the jump thresholds (SetJumpThreshold:
 * any translation beyond JumpMm or rotation beyond JumpDegrees, default DefaultJumpMm, DefaultJumpDegrees): a
 * flagged frame's pose is recorded but not trusted, and the next frame starts from the last good pose.
 *
 * The search stays inside the range about the nominal pose (0) and inside the trust region about the start; an
 * answer at either's bound is AtRangeLimit. The same frames give the same poses (the registration is deterministic,
 * whatever the threads).
 *
 * ListFrames() and ReadFrame() are the rules of a cine on disk (one folder per view, frames in file-name order).
 *
 * \sa RadiographRegistration, RegistrationResult
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RegistrationTracker : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RegistrationTracker);

  using Self = RegistrationTracker;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RegistrationTracker, Object);

  using RegistrationType = RadiographRegistration;
  using View = RegistrationType::View;
  using Settings = RegistrationType::Settings;
  using PoseType = RegistrationType::PoseType;
  using RadiographType = RegistrationType::RadiographType;

  /** A frame's verdict: Ok, or why it is not trusted (the next frame then starts from the last good pose). */
  enum class FrameStatus : uint8_t
  {
    Ok,
    Jump,         //!< moved beyond the jump thresholds from its start
    AtRangeLimit, //!< RegistrationResult::Status::AtRangeLimit
    Weak          //!< RegistrationResult::Status::Weak
  };
  /** "ok", "jump", "at-range-limit", "weak": the CSV's words. */
  static const char *
  ToName(FrameStatus status);

  /** What Track() found for one frame set. */
  struct Frame
  {
    unsigned int                     index{ 0 };                    //!< 0, 1, ...
    PoseType                         start{ { 0, 0, 0, 0, 0, 0 } }; //!< where the registration started
    PoseType                         pose{ { 0, 0, 0, 0, 0, 0 } };  //!< its answer (docs/CONVENTIONS.md §2)
    double                           seconds{ 0.0 };                //!< RadiographRegistration::Update() alone
    FrameStatus                      status{ FrameStatus::Ok };
    std::vector<std::string>         reasons;          //!< the registration's and the jump's
    SizeValueType                    evaluations{ 0 }; //!< DRRs rendered
    PatientPosition::CouchCorrection couch;            //!< the couch move that undoes the pose
  };

  /** The similarity a cine is tracked by where none is given: gradient correlation alone. On detector frames of the
   * chest it tracks as closely as registration's default mi+gc (mTRE max 0.24 mm against 0.25) with 11 % fewer
   * DRRs a frame (docs/BENCHMARKS.md, "Tracking a cine"): from the last pose no coarse search is needed. */
  static constexpr const char *                 DefaultMetricName = "gc";
  static constexpr double                       DefaultJumpMm = 4.0;
  static constexpr double                       DefaultJumpDegrees = 3.0;
  static constexpr double                       TrackingStepLength = 0.5;
  static constexpr unsigned int                 TrackingIterations = 3;
  static constexpr double                       TrackingRefinementStepTolerance = 0.1;
  static constexpr unsigned int                 TrackingPasses = 1;
  static constexpr double                       TrustRegionFactor = 2.0;
  static inline const std::vector<unsigned int> TrackingShrinkFactors{ 1 };

  /** `settings` made for small steps from the last pose: the pyramid TrackingShrinkFactors where the settings
   * name none, and at most TrackingIterations Powell iterations per run; the rest as given. */
  static Settings
  MakeTrackingSettings(const Settings & settings);

  /** The views, once (their radiographs are replaced frame by frame; one given is ignored). */
  void
  AddView(const View & view);
  unsigned int
  GetNumberOfViews() const
  {
    return static_cast<unsigned int>(m_Views.size());
  }
  /** The registration's settings (Settings::Verify; initialPose is the start pose of the first frame). Apply
   * MakeTrackingSettings first for small steps. */
  void
  SetSettings(const Settings & settings);
  const Settings &
  GetSettings() const
  {
    return m_Settings;
  }
  void
  SetCT(const RegistrationType::CTImageType * ct)
  {
    m_CT = ct;
  }
  /** The jump thresholds (mm per translation, degrees per rotation): positive. The trust region about each frame's
   * start follows them (TrustRegionFactor times). */
  void
  SetJumpThreshold(double mm, double degrees);
  itkGetConstMacro(JumpMm, double);
  itkGetConstMacro(JumpDegrees, double);
  /** Start each frame from the constant-velocity prediction of the last two frames when both were good (default
   * on: 10 % fewer DRRs for the same answers, docs/BENCHMARKS.md). */
  itkSetMacro(Prediction, bool);
  itkGetConstMacro(Prediction, bool);
  itkBooleanMacro(Prediction);

  /** Registers one frame set (one radiograph per view, in the views' order, each named by `names` in errors and
   * results; empty: "frame N") and returns its Frame, also kept (GetFrames). Throws one line for a radiograph that
   * does not fit its view, as RadiographRegistration::Update() does. */
  const Frame &
  Track(const std::vector<RadiographType::ConstPointer> & radiographs, const std::vector<std::string> & names = {});
  const std::vector<Frame> &
  GetFrames() const
  {
    return m_Frames;
  }
  /** The pose the next frame starts from. */
  PoseType
  GetNextStart() const;
  /** The registration the frames run through (its last Update() is the last frame's). */
  RegistrationType *
  GetRegistration()
  {
    return m_Registration;
  }

  /** The frames of a cine: each folder's regular files (names starting with '.' left out) in file-name order, one
   * list per folder. Throws one line naming the folder: not a folder, no frames, or not as many frames as the
   * first folder. */
  static std::vector<std::vector<std::string>>
  ListFrames(const std::vector<std::string> & folders);
  /** One frame of view `view` (0-based) number `frame` (0-based): RadiographReader::ReadView on the view's
   * geometry. Throws one line naming the frame ("frame 4 of view 2 (path): ..."): not an image, or not on the
   * geometry's detector grid. */
  static RadiographType::Pointer
  ReadFrame(const std::string & path, const ProjectionGeometry & geometry, unsigned int view, unsigned int frame);

  /** The CSV's header and one row per frame: frame,tx,ty,tz,rx,ry,rz,seconds,status, then the couch readout
   * (couch_lateral_mm, couch_longitudinal_mm, couch_vertical_mm, couch_pitch_deg, couch_roll_deg, couch_yaw_deg,
   * couch_within_tolerance). */
  static std::string
  FormatCSV(const std::vector<Frame> & frames);

  /** The p-th percentile (0-100, nearest rank) of the frames' seconds; 0 for none. */
  static double
  SecondsPercentile(const std::vector<Frame> & frames, double p);

protected:
  RegistrationTracker();
  ~RegistrationTracker() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  RegistrationType::Pointer                   m_Registration;
  RegistrationType::CTImageType::ConstPointer m_CT;
  std::vector<View>                           m_Views;
  Settings                                    m_Settings;
  double                                      m_JumpMm{ DefaultJumpMm };
  double                                      m_JumpDegrees{ DefaultJumpDegrees };
  bool                                        m_Prediction{ true };
  std::vector<Frame>                          m_Frames;
  std::vector<PoseType>                       m_Good; //!< the good frames' poses, last two
  std::vector<unsigned int>                   m_GoodIndex;
};
} // namespace itk

#endif
