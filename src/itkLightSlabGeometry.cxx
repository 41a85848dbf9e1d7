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
#include "itkLightSlabGeometry.h"

#include <algorithm>
#include "itkCTVolumeReader.h"
#include "itkLightFieldDRRCommon.h"
#include "itkMath.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace itk
{
namespace
{} // namespace

LightSlabGeometry::LightSlabGeometry()
{
  m_Source.Fill(0.0);
  m_Normal.Fill(0.0);
  m_Normal[1] = 1.0;
  m_Axis1.Fill(0.0);
  m_Axis1[0] = 1.0;
  m_Axis2.Fill(0.0);
  m_Axis2[2] = -1.0;
}

void
LightSlabGeometry::Fit(const ProjectionGeometry & geometry, const std::array<PointType, 8> & ctCorners,
                       const RangeType & range, unsigned int nu, unsigned int nv, unsigned int ns, unsigned int nt,
                       double virtualPlaneDistance)
{
  geometry.Validate();
  for (unsigned int n : { nu == 0 ? 2u : nu, nv == 0 ? 2u : nv, ns, nt }) // 0 focal samples: chosen below
  {
    if (n < 2 || n > 4096)
    {
      lfdrrExceptionMacro("light slab sizes must be from 2 to 4096 samples per axis");
    }
  }
  VerifyPoseRange(range, "the pose range");
  m_Source = geometry.GetSourcePoint();
  m_Normal = geometry.GetDetectorCenter() - m_Source;
  m_Normal.Normalize();
  m_Axis1 = geometry.GetDetectorU() - m_Normal * (geometry.GetDetectorU() * m_Normal);
  m_Axis1.Normalize();
  m_Axis2 = CrossProduct(m_Normal, m_Axis1);
  m_Range = range;

  double nearest = std::numeric_limits<double>::infinity();
  double farthest = 0.0;
  for (const auto & c : ctCorners)
  {
    const double depth = (c - m_Source) * m_Normal;
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  // Rays are identified on the focal plane, so no moved source may lie beyond it inside the CT: keep the CT
  // clear of it by the largest source displacement a pose can cause.
  const double isoDepth = (geometry.GetIsocenter() - m_Source) * m_Normal;
  const double maxAngle = std::max({ range[3], range[4], range[5] }) * Math::pi / 180.0;
  // A rotation by at most sqrt(3) maxAngle about the isocenter moves the source by 2 R sin(angle / 2).
  const double sourceShift = std::sqrt(range[0] * range[0] + range[1] * range[1] + range[2] * range[2]) +
                             2.0 * isoDepth * std::sin(0.5 * std::min(maxAngle * std::sqrt(3.0), Math::pi));
  if (!(nearest > sourceShift + 1.0))
  {
    lfdrrExceptionMacro(
      "the CT reaches the focal plane (it must lie beyond the source by more than the largest pose shift)");
  }
  // 0 asks for the default; anything else must be a distance the slab's arithmetic can use.
  if (virtualPlaneDistance != 0.0 && !(virtualPlaneDistance > 0.0 && virtualPlaneDistance <= MaximumPlaneDistance))
  {
    lfdrrExceptionMacro("the virtual image plane distance must be above 0 and at most "
                        << MaximumPlaneDistance << " mm (0: through the isocenter), not " << virtualPlaneDistance);
  }
  m_VirtualPlaneDistance = virtualPlaneDistance > 0.0 ? virtualPlaneDistance : isoDepth;
  m_EffectivePlaneDistance = farthest + sourceShift;

  // Poses: the corners of the box, its axis extremes, the nominal pose and seeded random ones.
  std::vector<ProjectionGeometry::PoseType> poses;
  for (int corner = 0; corner < 64; ++corner)
  {
    ProjectionGeometry::PoseType p;
    for (int k = 0; k < 6; ++k)
    {
      p[k] = (corner >> k) & 1 ? range[k] : -range[k];
    }
    poses.push_back(p);
  }
  for (int k = 0; k < 6; ++k)
  {
    for (double sign : { -1.0, 1.0 })
    {
      ProjectionGeometry::PoseType p{ { 0, 0, 0, 0, 0, 0 } };
      p[k] = sign * range[k];
      poses.push_back(p);
    }
  }
  poses.push_back({ { 0, 0, 0, 0, 0, 0 } });
  std::mt19937                           rng(20261213);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 512; ++k)
  {
    ProjectionGeometry::PoseType p;
    for (int a = 0; a < 6; ++a)
    {
      p[a] = range[a] * unit(rng);
    }
    poses.push_back(p);
  }
  const auto & size = geometry.GetDetectorSize();
  const double cornersIJ[4][2] = {
    { -0.5, -0.5 }, { size[0] - 0.5, -0.5 }, { -0.5, size[1] - 0.5 }, { size[0] - 0.5, size[1] - 0.5 }
  };
  double lo[4], hi[4];
  for (int k = 0; k < 4; ++k)
  {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  for (const auto & pose : poses)
  {
    auto       motion = geometry.MakePoseTransform(pose);
    auto       inverse = motion->GetInverseTransform();
    const auto s = inverse->TransformPoint(m_Source);
    for (const auto & ij : cornersIJ)
    {
      const auto   p = inverse->TransformPoint(geometry.GetPixelCenter(ij[0], ij[1]));
      const auto   d = p - s;
      const double dn = d * m_Normal;
      const double depth0 = (s - m_Source) * m_Normal;
      for (int plane = 0; plane < 2; ++plane)
      {
        const double    lambda = ((plane == 0 ? 0.0 : m_VirtualPlaneDistance) - depth0) / dn;
        const PointType x = s + d * lambda;
        const double    c1 = (x - m_Source) * m_Axis1;
        const double    c2 = (x - m_Source) * m_Axis2;
        lo[2 * plane] = std::min(lo[2 * plane], c1);
        hi[2 * plane] = std::max(hi[2 * plane], c1);
        lo[2 * plane + 1] = std::min(lo[2 * plane + 1], c2);
        hi[2 * plane + 1] = std::max(hi[2 * plane + 1], c2);
      }
    }
  }
  m_Size = { { nu, nv, ns, nt } };
  for (int k = 0; k < 2; ++k)
  {
    if (m_Size[k] == 0)
    {
      const double extent = 1.1 * (hi[k] - lo[k]);
      m_Size[k] = static_cast<unsigned int>(std::clamp(std::ceil(extent / AutomaticFocalSpacing) + 1.0,
                                                       static_cast<double>(DefaultFocalSize),
                                                       static_cast<double>(MaximumAutomaticFocalSize)));
    }
  }
  for (int k = 0; k < 4; ++k)
  {
    const double pad = std::max(0.05 * (hi[k] - lo[k]), 1.0);
    m_Start[k] = lo[k] - pad;
    m_Spacing[k] = (hi[k] - lo[k] + 2 * pad) / (m_Size[k] - 1);
  }
  this->Modified();
}

void
LightSlabGeometry::Fit(const ProjectionGeometry & geometry, const ImageBase<3> * ct, const RangeType & range,
                       unsigned int nu, unsigned int nv, unsigned int ns, unsigned int nt, double virtualPlaneDistance)
{
  geometry.VerifySourceOutside(ct);
  geometry.VerifyIsocenterInside(ct);
  this->Fit(geometry, ProjectionGeometry::ImageCorners(ct), range, nu, nv, ns, nt, virtualPlaneDistance);
}

void
LightSlabGeometry::VerifyPose(const PoseType & pose) const
{
  VerifyPoseInRange(pose, m_Range, "the light slab's range");
}

void
LightSlabGeometry::VerifyPoseRange(const RangeType & range, const std::string & what)
{
  for (double e : range)
  {
    if (!(e > 0.0 && e <= MaximumPoseRange)) // NaN fails too
    {
      lfdrrExceptionMacro(what << ": each value must be above 0 and at most " << MaximumPoseRange << " (mm, degrees)");
    }
  }
}

void
LightSlabGeometry::VerifyPoseInRange(const PoseType & pose, const RangeType & range, const std::string & rangeName)
{
  static const char * names[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
  for (int k = 0; k < 6; ++k)
  {
    if (!(std::abs(pose[k]) <= range[k] + 1e-9))
    {
      lfdrrExceptionMacro(names[k] << " = " << pose[k] << " lies outside " << rangeName << " +/-" << range[k]);
    }
  }
}

void
LightSlabGeometry::VerifyCTScale(bool convert, double waterAttenuation, const std::string & slabName,
                                 const std::string & ctName) const
{
  const std::string ct = ctName.empty() || ctName == "the CT" ? std::string("the CT") : "the CT " + ctName;
  if (m_ConvertHUToAttenuation != convert)
  {
    lfdrrExceptionMacro(slabName << ": the light slab was computed " << (m_ConvertHUToAttenuation ? "with" : "without")
                                 << " the HU to attenuation conversion, but " << ct << " is ray cast "
                                 << (convert ? "with" : "without") << " it");
  }
  const double mu = m_WaterAttenuation;
  if (convert && std::abs(mu - waterAttenuation) > 1e-9 * std::max(std::abs(mu), std::abs(waterAttenuation)))
  {
    lfdrrExceptionMacro(slabName << ": the light slab was computed with mu_water " << mu << " /mm, but " << ct
                                 << " is ray cast with mu_water " << waterAttenuation << " /mm: the CT scales differ");
  }
}

void
LightSlabGeometry::VerifyRange(const RangeType & range) const
{
  for (int k = 0; k < 6; ++k)
  {
    if (range[k] > m_Range[k] + 1e-9)
    {
      lfdrrExceptionMacro(range[0] << "," << range[1] << "," << range[2] << "," << range[3] << "," << range[4] << ","
                                   << range[5] << " exceeds the light slab's range");
    }
  }
}

void
LightSlabGeometry::VerifyProjectionGeometry(const ProjectionGeometry & geometry, const std::string & slabName) const
{
  auto normal = geometry.GetDetectorCenter() - geometry.GetSourcePoint();
  normal.Normalize();
  if ((m_Source - geometry.GetSourcePoint()).GetNorm() > SourceTolerance ||
      (m_Normal - normal).GetNorm() > NormalTolerance)
  {
    lfdrrExceptionMacro(
      slabName << ": the light slab was computed for another geometry (its source or beam axis differ)");
  }
}

void
LightSlabGeometry::VerifyCTRegion(const CTRegion & region, const std::string & slabName, const std::string & user) const
{
  if (region != m_CTRegion)
  {
    lfdrrExceptionMacro(slabName << ": the light slab was computed with " << m_CTRegion.Describe() << ", but " << user
                                 << " give " << region.Describe()
                                 << "; compute the slab with the same --hu-min, --hu-max and --ct-box");
  }
}

void
LightSlabGeometry::VerifyCTFingerprint(const std::string & actual, const std::string & slabName,
                                       const std::string & ctName) const
{
  if (m_CTFingerprint.empty() || m_CTFingerprint == actual)
  {
    return;
  }
  const std::string recordedSize = m_CTFingerprint.substr(0, m_CTFingerprint.find(' '));
  const std::string actualSize = actual.substr(0, actual.find(' '));
  lfdrrExceptionMacro(
    slabName << ": the light slab was computed from another CT ("
             << (recordedSize == actualSize ? "of the same size, other voxels" : recordedSize + " voxels")
             << "), not from " << ctName << " (" << actualSize << ")");
}

bool
LightSlabGeometry::RayToSlab(const PointType & p0, const PointType & p1, ContinuousIndexType & index) const
{
  const VectorType d = p1 - p0;
  const double     dn = d * m_Normal;
  if (std::abs(dn) < 1e-12 * d.GetNorm())
  {
    return false;
  }
  const double depth0 = (p0 - m_Source) * m_Normal;
  for (int plane = 0; plane < 2; ++plane)
  {
    const double     lambda = ((plane == 0 ? 0.0 : m_VirtualPlaneDistance) - depth0) / dn;
    const VectorType x = (p0 - m_Source) + d * lambda;
    index[2 * plane] = (x * m_Axis1 - m_Start[2 * plane]) / m_Spacing[2 * plane];
    index[2 * plane + 1] = (x * m_Axis2 - m_Start[2 * plane + 1]) / m_Spacing[2 * plane + 1];
  }
  return true;
}

LightSlabGeometry::PointType
LightSlabGeometry::FocalPoint(double a, double b) const
{
  return m_Source + m_Axis1 * (m_Start[0] + a * m_Spacing[0]) + m_Axis2 * (m_Start[1] + b * m_Spacing[1]);
}

LightSlabGeometry::PointType
LightSlabGeometry::VirtualPoint(double c, double d) const
{
  return m_Source + m_Normal * m_VirtualPlaneDistance + m_Axis1 * (m_Start[2] + c * m_Spacing[2]) +
         m_Axis2 * (m_Start[3] + d * m_Spacing[3]);
}

unsigned long long
LightSlabGeometry::GetNumberOfSamples() const
{
  return static_cast<unsigned long long>(m_Size[0]) * m_Size[1] * m_Size[2] * m_Size[3];
}

void
LightSlabGeometry::Validate() const
{
  auto finite = [](const double * v, int n) {
    for (int k = 0; k < n; ++k)
    {
      if (!std::isfinite(v[k]))
      {
        return false;
      }
    }
    return true;
  };
  if (!finite(m_Source.GetDataPointer(), 3) || !finite(m_Normal.GetDataPointer(), 3) ||
      !finite(m_Axis1.GetDataPointer(), 3) || !finite(m_Axis2.GetDataPointer(), 3) || !finite(m_Start.data(), 4) ||
      !finite(m_Spacing.data(), 4) || !finite(m_Range.data(), 6) || !std::isfinite(m_VirtualPlaneDistance))
  {
    lfdrrExceptionMacro("the light slab geometry holds a value that is not finite");
  }
  for (unsigned int n : m_Size)
  {
    if (n < 2 || n > 4096)
    {
      lfdrrExceptionMacro("light slab sizes must be from 2 to 4096 samples per axis");
    }
  }
  for (double s : m_Spacing)
  {
    if (!(s > 0.0))
    {
      lfdrrExceptionMacro("light slab sample spacings must be positive");
    }
  }
  const double tol = 1e-6;
  if (std::abs(m_Normal.GetNorm() - 1) > tol || std::abs(m_Axis1.GetNorm() - 1) > tol ||
      std::abs(m_Axis2.GetNorm() - 1) > tol || std::abs(m_Normal * m_Axis1) > tol ||
      std::abs(m_Normal * m_Axis2) > tol || std::abs(m_Axis1 * m_Axis2) > tol)
  {
    lfdrrExceptionMacro("the light slab axes are not orthonormal");
  }
  if (!(m_VirtualPlaneDistance > 0.0))
  {
    lfdrrExceptionMacro("the virtual image plane must lie beyond the focal plane");
  }
}

std::string
LightSlabGeometry::ToJSONString() const
{
  using json = nlohmann::json;
  auto v3 = [](const double * v) { return json::array({ v[0], v[1], v[2] }); };
  json doc;
  doc["source"] = v3(m_Source.GetDataPointer());
  doc["normal"] = v3(m_Normal.GetDataPointer());
  doc["axis1"] = v3(m_Axis1.GetDataPointer());
  doc["axis2"] = v3(m_Axis2.GetDataPointer());
  doc["virtual_plane_distance"] = m_VirtualPlaneDistance;
  doc["effective_plane_distance"] = m_EffectivePlaneDistance;
  doc["size"] = m_Size;
  doc["start"] = m_Start;
  doc["spacing"] = m_Spacing;
  doc["range"] = m_Range;
  doc["hu_to_attenuation"] = m_ConvertHUToAttenuation;
  doc["mu_water"] = m_WaterAttenuation;
  if (!m_CTFingerprint.empty())
  {
    doc["ct_fingerprint"] = m_CTFingerprint;
  }
  if (m_CTRegion.IsSet())
  {
    doc["ct_region"] = m_CTRegion.ToString();
  }
  return doc.dump();
}

void
LightSlabGeometry::FromJSONString(const std::string & text, const std::string & src)
{
  using json = nlohmann::json;
  try
  {
    const json doc = json::parse(text);
    auto       v3 = [&](const char * key, auto & out) {
      const auto a = doc.at(key).get<std::array<double, 3>>();
      for (int k = 0; k < 3; ++k)
      {
        out[k] = a[k];
      }
    };
    v3("source", m_Source);
    v3("normal", m_Normal);
    v3("axis1", m_Axis1);
    v3("axis2", m_Axis2);
    m_VirtualPlaneDistance = doc.at("virtual_plane_distance").get<double>();
    m_EffectivePlaneDistance = doc.at("effective_plane_distance").get<double>();
    m_Size = doc.at("size").get<SizeType>();
    m_Start = doc.at("start").get<ContinuousIndexType>();
    m_Spacing = doc.at("spacing").get<ContinuousIndexType>();
    m_Range = doc.at("range").get<RangeType>();
    m_ConvertHUToAttenuation = doc.at("hu_to_attenuation").get<bool>();
    m_WaterAttenuation = doc.at("mu_water").get<double>();
    m_CTFingerprint = doc.contains("ct_fingerprint") ? doc.at("ct_fingerprint").get<std::string>() : "";
    m_CTRegion =
      doc.contains("ct_region") ? CTRegion::FromString(doc.at("ct_region").get<std::string>(), src) : CTRegion();
    const std::string suffix = m_CTRegion.IsSet() ? " " + m_CTRegion.ToString() : std::string();
    const bool        tagged =
      m_CTFingerprint.find(" hu[") != std::string::npos || m_CTFingerprint.find(" box[") != std::string::npos;
    if (!m_CTFingerprint.empty() &&
        (m_CTFingerprint.size() < suffix.size() ||
         m_CTFingerprint.compare(m_CTFingerprint.size() - suffix.size(), suffix.size(), suffix) != 0 ||
         (suffix.empty() && tagged)))
    {
      lfdrrExceptionMacro(src << ": the light slab's ct_region and ct_fingerprint disagree (an edited header)");
    }
  }
  catch (const json::exception & e)
  {
    lfdrrExceptionMacro(src + ": the light slab geometry is missing or invalid (" + std::string(e.what()) + ")");
  }
  try
  {
    this->Validate();
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(src + ": " + e.GetDescription());
  }
  this->Modified();
}

std::string
LightSlabGeometry::Describe() const
{
  std::ostringstream os;
  os << "focal plane: through the source (" << m_Source[0] << ", " << m_Source[1] << ", " << m_Source[2]
     << ") mm, normal (" << m_Normal[0] << ", " << m_Normal[1] << ", " << m_Normal[2] << "); " << m_Size[0] << " x "
     << m_Size[1] << " samples, spacing " << m_Spacing[0] << " x " << m_Spacing[1] << " mm\n";
  os << "virtual image plane: " << m_VirtualPlaneDistance << " mm from the source; " << m_Size[2] << " x " << m_Size[3]
     << " samples, spacing " << m_Spacing[2] << " x " << m_Spacing[3] << " mm\n";
  os << "effective image plane: " << m_EffectivePlaneDistance << " mm from the source (beyond the CT)\n";
  os << "pose range: +/-" << m_Range[0] << ", " << m_Range[1] << ", " << m_Range[2] << " mm, +/-" << m_Range[3] << ", "
     << m_Range[4] << ", " << m_Range[5] << " deg\n";
  os << "samples: " << this->GetNumberOfSamples() << " (" << this->GetNumberOfBytes() / (1024.0 * 1024.0)
     << " MiB of float)";
  return os.str();
}

void
LightSlabGeometry::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Source: " << m_Source << std::endl;
  os << indent << "Normal: " << m_Normal << std::endl;
  os << indent << "Axis1: " << m_Axis1 << std::endl;
  os << indent << "Axis2: " << m_Axis2 << std::endl;
  os << indent << "VirtualPlaneDistance: " << m_VirtualPlaneDistance << std::endl;
  os << indent << "EffectivePlaneDistance: " << m_EffectivePlaneDistance << std::endl;
  os << indent << "Size: [" << m_Size[0] << ", " << m_Size[1] << ", " << m_Size[2] << ", " << m_Size[3] << "]"
     << std::endl;
  os << indent << "Start: [" << m_Start[0] << ", " << m_Start[1] << ", " << m_Start[2] << ", " << m_Start[3] << "]"
     << std::endl;
  os << indent << "Spacing: [" << m_Spacing[0] << ", " << m_Spacing[1] << ", " << m_Spacing[2] << ", " << m_Spacing[3]
     << "]" << std::endl;
  os << indent << "Range: [" << m_Range[0] << ", " << m_Range[1] << ", " << m_Range[2] << ", " << m_Range[3] << ", "
     << m_Range[4] << ", " << m_Range[5] << "]" << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "CTRegion: " << m_CTRegion.Describe() << std::endl;
  os << indent << "CTFingerprint: " << (m_CTFingerprint.empty() ? "(none)" : m_CTFingerprint) << std::endl;
}
} // namespace itk
