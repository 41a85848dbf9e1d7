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
#include "itkRegistrationTracker.h"

#include "itkLightFieldDRRCommon.h"
#include "itkRadiographReader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace itk
{
const char *
RegistrationTracker::ToName(FrameStatus status)
{
  switch (status)
  {
    case FrameStatus::Jump:
      return "jump";
    case FrameStatus::AtRangeLimit:
      return "at-range-limit";
    case FrameStatus::Weak:
      return "weak";
    default:
      return "ok";
  }
}

RegistrationTracker::RegistrationTracker()
  : m_Registration(RegistrationType::New())
{
  // Powell's first bracket: half a mm or degree, the size of a frame-to-frame move.
  m_Registration->SetStepLength(TrackingStepLength);
  // The refinement run at the search's own line tolerance, not 0.01: a third fewer DRRs, the same answers
  // (docs/BENCHMARKS.md, "Tracking a cine").
  m_Registration->SetRefinementStepTolerance(TrackingRefinementStepTolerance);
  // The polarity is the cine's, not the frame's: decided on the first frame.
  m_Registration->ReuseAcrossUpdatesOn();
  this->SetJumpThreshold(m_JumpMm, m_JumpDegrees);
}

RegistrationTracker::Settings
RegistrationTracker::MakeTrackingSettings(const Settings & settings)
{
  Settings s = settings;
  // From the last pose the answer is a few mm away: no coarse level, unless the settings name their levels (2,1
  // rendered 44 % more DRRs for the same answers, docs/BENCHMARKS.md).
  if (s.shrinkFactors.empty())
  {
    s.shrinkFactors = TrackingShrinkFactors;
  }
  s.maximumIterations = std::min(s.maximumIterations, TrackingIterations);
  return s;
}

void
RegistrationTracker::AddView(const View & view)
{
  m_Views.push_back(view);
  m_Views.back().radiograph = nullptr;
}

void
RegistrationTracker::SetSettings(const Settings & settings)
{
  settings.Verify();
  m_Settings = settings;
}

void
RegistrationTracker::SetJumpThreshold(double mm, double degrees)
{
  if (!(mm > 0.0 && std::isfinite(mm) && degrees > 0.0 && std::isfinite(degrees)))
  {
    lfdrrExceptionMacro("the jump thresholds must be positive and finite, not " << mm << " mm, " << degrees
                                                                                << " degrees");
  }
  m_JumpMm = mm;
  m_JumpDegrees = degrees;
  // The search stays near the start: an answer beyond the jump thresholds is refused anyway.
  const double t = TrustRegionFactor * mm, r = TrustRegionFactor * degrees;
  m_Registration->SetTrustRegion({ { t, t, t, r, r, r } });
}

RegistrationTracker::PoseType
RegistrationTracker::GetNextStart() const
{
  if (m_Good.empty())
  {
    return m_Settings.initialPose;
  }
  PoseType   start = m_Good.back();
  const auto n = static_cast<unsigned int>(m_Frames.size());
  if (m_Prediction && m_Good.size() >= 2 && m_GoodIndex.back() + 1 == n && m_GoodIndex[m_GoodIndex.size() - 2] + 2 == n)
  {
    const PoseType & before = m_Good[m_Good.size() - 2];
    for (int a = 0; a < 6; ++a)
    {
      // Constant velocity, kept inside the range (the registration refuses a start outside it).
      const double limit = 0.95 * m_Settings.range[a];
      start[a] = std::clamp(2.0 * start[a] - before[a], -limit, limit);
    }
  }
  return start;
}

const RegistrationTracker::Frame &
RegistrationTracker::Track(const std::vector<RadiographType::ConstPointer> & radiographs,
                           const std::vector<std::string> &                  names)
{
  if (m_Views.empty())
  {
    lfdrrExceptionMacro("the tracker has no view");
  }
  if (radiographs.size() != m_Views.size())
  {
    lfdrrExceptionMacro("a frame set needs one radiograph per view: " << radiographs.size() << " for " << m_Views.size()
                                                                      << " views");
  }
  Frame frame;
  frame.index = static_cast<unsigned int>(m_Frames.size());
  frame.start = this->GetNextStart();
  m_Registration->RemoveAllViews();
  m_Registration->SetCT(m_CT);
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    View view = m_Views[k];
    view.radiograph = radiographs[k];
    view.name =
      k < names.size() ? names[k] : "frame " + std::to_string(frame.index + 1) + " of view " + std::to_string(k + 1);
    m_Registration->AddView(view);
  }
  // From the last frame's answer (a frame's move away), one pass of Powell's directions per run finds the answer:
  // less than half the DRRs of the settings' iterations for the same accuracy; from further (the first frame, or
  // after a flagged one) the settings' iterations (docs/BENCHMARKS.md, "Tracking a cine").
  const bool fromLastFrame = !m_GoodIndex.empty() && m_GoodIndex.back() + 1 == frame.index;
  m_Registration->SetMaximumPasses(fromLastFrame ? TrackingPasses : 0);
  Settings settings = m_Settings;
  settings.initialPose = frame.start;
  m_Registration->SetSettings(settings);
  const auto begin = std::chrono::steady_clock::now();
  m_Registration->Update();
  frame.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const RegistrationResult & result = m_Registration->GetResult();
  frame.pose = result.pose;
  frame.evaluations = result.evaluations;
  frame.couch = result.couch;
  frame.reasons = result.statusReasons;
  if (result.status == RegistrationResult::Status::AtRangeLimit)
  {
    frame.status = FrameStatus::AtRangeLimit;
  }
  else if (result.status == RegistrationResult::Status::Weak)
  {
    frame.status = FrameStatus::Weak;
  }
  // The jump: from the last good pose (the first frame: from the start pose given).
  const PoseType & last = m_Good.empty() ? m_Settings.initialPose : m_Good.back();
  for (int a = 0; a < 6; ++a)
  {
    const double        moved = std::abs(frame.pose[a] - last[a]);
    const double        threshold = a < 3 ? m_JumpMm : m_JumpDegrees;
    static const char * axes[] = { "tx", "ty", "tz", "rx", "ry", "rz" };
    if (moved > threshold)
    {
      std::ostringstream why;
      why << axes[a] << " jumped " << std::fixed << std::setprecision(2) << moved << (a < 3 ? " mm" : " degrees")
          << " from the last good pose (threshold " << threshold << ")";
      frame.reasons.push_back(why.str());
      if (frame.status == FrameStatus::Ok)
      {
        frame.status = FrameStatus::Jump;
      }
    }
  }
  if (frame.status == FrameStatus::Ok)
  {
    m_Good.push_back(frame.pose);
    m_GoodIndex.push_back(frame.index);
    if (m_Good.size() > 2)
    {
      m_Good.erase(m_Good.begin());
      m_GoodIndex.erase(m_GoodIndex.begin());
    }
  }
  m_Frames.push_back(frame);
  return m_Frames.back();
}

std::vector<std::vector<std::string>>
RegistrationTracker::ListFrames(const std::vector<std::string> & folders)
{
  namespace fs = std::filesystem;
  std::vector<std::vector<std::string>> lists;
  for (std::size_t v = 0; v < folders.size(); ++v)
  {
    const std::string & folder = folders[v];
    std::error_code     error;
    if (!fs::is_directory(folder, error))
    {
      lfdrrExceptionMacro(folder << ": not a folder of frames (view " << v + 1 << ")");
    }
    std::vector<std::string> files;
    for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error))
    {
      const std::string name = it->path().filename().string();
      if (!name.empty() && name[0] != '.' && it->is_regular_file(error))
      {
        files.push_back(it->path().string());
      }
    }
    if (error)
    {
      lfdrrExceptionMacro(folder << ": cannot list its frames: " << error.message());
    }
    if (files.empty())
    {
      lfdrrExceptionMacro(folder << ": no frames in the folder (view " << v + 1 << ")");
    }
    std::sort(files.begin(), files.end());
    if (!lists.empty() && files.size() != lists[0].size())
    {
      lfdrrExceptionMacro(folder << ": " << files.size() << " frames, but " << folders[0] << " has " << lists[0].size()
                                 << ": every view needs one frame per frame set");
    }
    lists.push_back(std::move(files));
  }
  return lists;
}

RegistrationTracker::RadiographType::Pointer
RegistrationTracker::ReadFrame(const std::string & path, const ProjectionGeometry & geometry, unsigned int view,
                               unsigned int frame)
{
  try
  {
    return RadiographReader::ReadView(path, &geometry).image;
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro("frame " << frame + 1 << " of view " << view + 1 << " (" << path
                                 << "): " << OneLineDescription(e.GetDescription()));
  }
}

std::string
RegistrationTracker::FormatCSV(const std::vector<Frame> & frames)
{
  std::ostringstream out;
  out << "frame,tx,ty,tz,rx,ry,rz,seconds,status,couch_lateral_mm,couch_longitudinal_mm,couch_vertical_mm,"
         "couch_pitch_deg,couch_roll_deg,couch_yaw_deg,couch_within_tolerance\n";
  for (const auto & f : frames)
  {
    out << f.index << std::fixed << std::setprecision(4);
    for (const double v : f.pose)
    {
      out << ',' << v;
    }
    out << ',' << std::setprecision(6) << f.seconds << ',' << ToName(f.status) << std::setprecision(4) << ','
        << f.couch.lateral << ',' << f.couch.longitudinal << ',' << f.couch.vertical << ',' << f.couch.pitch << ','
        << f.couch.roll << ',' << f.couch.yaw << ',' << (f.couch.withinTolerance ? "yes" : "no") << '\n';
    out.unsetf(std::ios::floatfield);
  }
  return out.str();
}

double
RegistrationTracker::SecondsPercentile(const std::vector<Frame> & frames, double p)
{
  if (frames.empty())
  {
    return 0.0;
  }
  std::vector<double> s;
  for (const auto & f : frames)
  {
    s.push_back(f.seconds);
  }
  std::sort(s.begin(), s.end());
  const double rank = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(s.size()));
  const auto   k = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return s[std::min(k, s.size() - 1)];
}

void
RegistrationTracker::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfViews: " << m_Views.size() << std::endl;
  os << indent << "JumpThreshold: " << m_JumpMm << " mm, " << m_JumpDegrees << " degrees" << std::endl;
  os << indent << "Prediction: " << (m_Prediction ? "on" : "off") << std::endl;
  os << indent << "TrustRegion: " << TrustRegionFactor << " times the jump thresholds" << std::endl;
  os << indent << "Frames: " << m_Frames.size() << std::endl;
}
} // namespace itk
