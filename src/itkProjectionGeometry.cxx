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
#include "itkProjectionGeometry.h"
#include "itkContinuousIndex.h"
#include "itkAtomicFileWriter.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"
#include "itkMath.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace itk
{
namespace
{
using json = nlohmann::json;


bool
AllFinite(const double * v, unsigned int n)
{
  for (unsigned int k = 0; k < n; ++k)
  {
    if (!std::isfinite(v[k]))
    {
      return false;
    }
  }
  return true;
}

// Reads `n` numbers from `parent[key]`, naming the key path and the file in every error.
std::array<double, 3>
ReadNumbers(const json & parent, const char * key, unsigned int n, const std::string & path, const std::string & src)
{
  const std::string where = src + ": '" + path + key + "'";
  if (!parent.contains(key))
  {
    lfdrrExceptionMacro(where + " is missing");
  }
  const json & a = parent.at(key);
  if (!a.is_array() || a.size() != n)
  {
    lfdrrExceptionMacro(where + " must be an array of " + std::to_string(n) + " numbers");
  }
  std::array<double, 3> out{ 0, 0, 0 };
  for (unsigned int k = 0; k < n; ++k)
  {
    if (!a[k].is_number())
    {
      lfdrrExceptionMacro(where + " must be an array of " + std::to_string(n) + " numbers");
    }
    out[k] = a[k].get<double>();
    if (!std::isfinite(out[k]))
    {
      lfdrrExceptionMacro(where + " holds a value that is not finite");
    }
  }
  return out;
}
} // namespace

ProjectionGeometry::ProjectionGeometry()
{
  m_SourcePoint.Fill(0.0);
  m_DetectorOrigin.Fill(0.0);
  m_DetectorU.Fill(0.0);
  m_DetectorU[0] = 1.0;
  m_DetectorV.Fill(0.0);
  m_DetectorV[2] = -1.0;
  m_DetectorSpacing.Fill(1.0);
  m_DetectorSize.Fill(1);
  m_Isocenter.Fill(0.0);
}

ProjectionGeometry::PointType
ProjectionGeometry::GetPixelCenter(double i, double j) const
{
  return m_DetectorOrigin + m_DetectorU * (i * m_DetectorSpacing[0]) + m_DetectorV * (j * m_DetectorSpacing[1]);
}

bool
ProjectionGeometry::ProjectToPixel(const PointType & p, std::array<double, 2> & ij) const
{
  // The detector plane: points x with n.(x - D0) = 0, n = u x v; the ray S + t (p - S) meets it at t.
  const VectorType n = CrossProduct(m_DetectorU, m_DetectorV);
  const VectorType d = p - m_SourcePoint;
  const double     along = n * d;
  const double     toPlane = n * (m_DetectorOrigin - m_SourcePoint);
  if (along == 0.0 || toPlane / along <= 0.0)
  {
    return false;
  }
  const VectorType onPlane = m_SourcePoint + d * (toPlane / along) - m_DetectorOrigin;
  ij[0] = (onPlane * m_DetectorU) / m_DetectorSpacing[0];
  ij[1] = (onPlane * m_DetectorV) / m_DetectorSpacing[1];
  return true;
}

ProjectionGeometry::Pointer
ProjectionGeometry::MakeBinned(unsigned int factor) const
{
  if (factor == 0 || m_DetectorSize[0] < factor || m_DetectorSize[1] < factor)
  {
    lfdrrExceptionMacro("cannot bin a " << m_DetectorSize[0] << "x" << m_DetectorSize[1] << " detector by " << factor);
  }
  auto binned = Self::New();
  binned->SetSourcePoint(m_SourcePoint);
  binned->SetDetectorU(m_DetectorU);
  binned->SetDetectorV(m_DetectorV);
  binned->SetIsocenter(m_Isocenter);
  binned->SetPatientPosition(m_PatientPosition);
  binned->SetCouchAngle(m_CouchAngle);
  binned->SetDetectorSize({ { m_DetectorSize[0] / factor, m_DetectorSize[1] / factor } });
  SpacingType spacing = m_DetectorSpacing;
  spacing[0] *= factor;
  spacing[1] *= factor;
  binned->SetDetectorSpacing(spacing);
  const double centre = 0.5 * (static_cast<double>(factor) - 1.0);
  binned->SetDetectorOrigin(this->GetPixelCenter(centre, centre));
  return binned;
}

ProjectionGeometry::PointType
ProjectionGeometry::GetDetectorCenter() const
{
  return this->GetPixelCenter(0.5 * (static_cast<double>(m_DetectorSize[0]) - 1.0),
                              0.5 * (static_cast<double>(m_DetectorSize[1]) - 1.0));
}

ProjectionGeometry::VectorType
ProjectionGeometry::GetDetectorNormal() const
{
  VectorType   n = CrossProduct(m_DetectorU, m_DetectorV);
  const double norm = n.GetNorm();
  if (norm > 0.0)
  {
    n /= norm;
  }
  return n;
}

void
ProjectionGeometry::Validate() const
{
  if (!AllFinite(m_SourcePoint.GetDataPointer(), 3) || !AllFinite(m_DetectorOrigin.GetDataPointer(), 3) ||
      !AllFinite(m_DetectorU.GetDataPointer(), 3) || !AllFinite(m_DetectorV.GetDataPointer(), 3) ||
      !AllFinite(m_DetectorSpacing.GetDataPointer(), 2) || !AllFinite(m_Isocenter.GetDataPointer(), 3))
  {
    lfdrrExceptionMacro("geometry holds a value that is not finite");
  }
  PatientPosition::VerifyCouchAngle(m_CouchAngle, "the couch angle");
  // Coordinates beyond a kilometre are no radiograph geometry, and distances between them could overflow.
  auto within = [](const double * v, unsigned int n) {
    return std::all_of(v, v + n, [](double x) { return std::abs(x) <= 1e6; });
  };
  if (!within(m_SourcePoint.GetDataPointer(), 3) || !within(m_DetectorOrigin.GetDataPointer(), 3) ||
      !within(m_Isocenter.GetDataPointer(), 3) || !within(m_DetectorSpacing.GetDataPointer(), 2))
  {
    lfdrrExceptionMacro("geometry holds a coordinate or spacing beyond 1e6 mm");
  }
  constexpr double tol = 1e-6;
  if (std::abs(m_DetectorU.GetNorm() - 1.0) > tol || std::abs(m_DetectorV.GetNorm() - 1.0) > tol ||
      std::abs(m_DetectorU * m_DetectorV) > tol)
  {
    lfdrrExceptionMacro("detector directions u and v must be orthonormal (unit length, perpendicular)");
  }
  if (!(m_DetectorSpacing[0] > 0.0) || !(m_DetectorSpacing[1] > 0.0))
  {
    lfdrrExceptionMacro("detector spacing must be positive");
  }
  if (m_DetectorSize[0] == 0 || m_DetectorSize[1] == 0)
  {
    lfdrrExceptionMacro("detector size must be at least 1x1");
  }
  if (m_DetectorSize[0] > MaximumDetectorSide || m_DetectorSize[1] > MaximumDetectorSide)
  {
    lfdrrExceptionMacro("detector size " + std::to_string(m_DetectorSize[0]) + "x" + std::to_string(m_DetectorSize[1]) +
                        " exceeds the limit of " + std::to_string(MaximumDetectorSide) + " pixels per side");
  }
  const VectorType n = this->GetDetectorNormal();
  const double     distance = (m_DetectorOrigin - m_SourcePoint) * n;
  if (std::abs(distance) < 1e-3)
  {
    lfdrrExceptionMacro("the detector plane passes through the source");
  }
  const VectorType beam = this->GetDetectorCenter() - m_SourcePoint;
  const VectorType toIso = m_Isocenter - m_SourcePoint;
  if (toIso.GetNorm() < 1e-3)
  {
    lfdrrExceptionMacro("the source lies on the isocenter");
  }
  if (std::abs(n * beam) < 0.1 * beam.GetNorm()) // more than 84 degrees off the beam
  {
    lfdrrExceptionMacro("the detector plane is (nearly) parallel to the beam: the source does not face the detector");
  }
  if (toIso * beam <= 0.0)
  {
    lfdrrExceptionMacro(
      "the detector lies behind the source (the isocenter and the detector are on opposite sides of it)");
  }
  if ((this->GetDetectorCenter() - m_Isocenter) * beam <= 0.0)
  {
    lfdrrExceptionMacro("the detector lies between the source and the isocenter; it must be beyond the isocenter");
  }
}

ProjectionGeometry::Pointer
ProjectionGeometry::FromConventional(double sad, double sid, double gantryDegrees, const PointType & isocenter,
                                     const SizeType & size, const SpacingType & spacing, PatientPositionEnum position,
                                     double couchDegrees)
{
  PatientPosition::VerifyCouchAngle(couchDegrees, "the couch angle");
  if (!std::isfinite(sad) || !std::isfinite(sid) || !std::isfinite(gantryDegrees) || !(sad > 0.0))
  {
    lfdrrExceptionMacro("SAD must be a positive number and SID and the gantry angle finite");
  }
  if (!(sid > sad))
  {
    lfdrrExceptionMacro("SID must be larger than SAD (the detector lies beyond the isocenter)");
  }
  if (!(gantryDegrees >= MinimumGantryAngle && gantryDegrees <= MaximumGantryAngle))
  {
    lfdrrExceptionMacro("the gantry angle must be within [" << MinimumGantryAngle << ", " << MaximumGantryAngle
                                                            << "] degrees, not " << gantryDegrees);
  }
  // In the fixed frame f (IEC 61217): the source at SAD (sin, 0, cos), the receptor's X_R = (cos, 0, -sin) and
  // Y_R = (0, 1, 0), the rows running down (-Y_R); then into the patient's LPS coordinates. HFS at couch 0 is a
  // signed permutation, so these are the bits of (sin, -cos, 0), (cos, sin, 0), (0, 0, -1).
  const double theta = gantryDegrees * Math::pi / 180.0;
  auto         lps = [&](double x, double y, double z) {
    VectorType f;
    f[0] = x;
    f[1] = y;
    f[2] = z;
    return PatientPosition::PatientDirection(position, couchDegrees, f);
  };
  const VectorType towardSource = lps(std::sin(theta), 0.0, std::cos(theta));

  Pointer g = Self::New();
  g->m_PatientPosition = position;
  g->m_CouchAngle = couchDegrees;
  g->m_Isocenter = isocenter;
  g->m_SourcePoint = isocenter + towardSource * sad;
  g->m_DetectorU = lps(std::cos(theta), 0.0, -std::sin(theta));
  g->m_DetectorV = lps(0.0, -1.0, 0.0);
  g->m_DetectorSpacing = spacing;
  g->m_DetectorSize = size;
  const PointType center = isocenter - towardSource * (sid - sad);
  g->m_DetectorOrigin = center - g->m_DetectorU * (0.5 * (static_cast<double>(size[0]) - 1.0) * spacing[0]) -
                        g->m_DetectorV * (0.5 * (static_cast<double>(size[1]) - 1.0) * spacing[1]);
  g->Validate();
  return g;
}

ProjectionGeometry::TransformType::Pointer
ProjectionGeometry::MakePoseTransform(const PoseType & pose) const
{
  auto transform = TransformType::New();
  transform->SetComputeZYX(true);
  transform->SetCenter(m_Isocenter);
  constexpr double              degree = Math::pi / 180.0;
  TransformType::ParametersType p(6);
  p[0] = pose[3] * degree;
  p[1] = pose[4] * degree;
  p[2] = pose[5] * degree;
  p[3] = pose[0];
  p[4] = pose[1];
  p[5] = pose[2];
  transform->SetParameters(p);
  return transform;
}

ProjectionGeometry::TransformType::ParametersType
ProjectionGeometry::MakeRegistrationParameters(const PoseType & pose) const
{
  auto inverse = TransformType::New();
  this->MakePoseTransform(pose)->GetInverse(inverse);
  return inverse->GetParameters();
}

ProjectionGeometry::PoseType
ProjectionGeometry::PoseFromRegistrationTransform(const TransformType * transform)
{
  auto motion = TransformType::New();
  if (!transform->GetInverse(motion))
  {
    lfdrrExceptionMacro("the transform is not invertible");
  }
  const auto   p = motion->GetParameters();
  const double degree = 180.0 / Math::pi;
  return { p[3], p[4], p[5], p[0] * degree, p[1] * degree, p[2] * degree };
}

ProjectionGeometry::Pointer
ProjectionGeometry::Read(const std::string & fileName)
{
  auto geometry = New();
  geometry->ReadJSON(fileName);
  return geometry;
}

void
ProjectionGeometry::ReadJSON(const std::string & fileName)
{
  // stat, not open, first: a FIFO with no writer would block the open, a device would be read without end.
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    lfdrrExceptionMacro(fileName + ": cannot open geometry file (" + std::strerror(errno) + ")");
  }
  ImageFileChecks::CheckRegularFile(fileName, "geometry file");
  if (!std::ifstream(fileName, std::ios::binary))
  {
    lfdrrExceptionMacro(fileName + ": cannot open geometry file (" + std::strerror(errno) + ")");
  }
  this->FromJSONString(
    ImageFileChecks::ReadTextFile(fileName, "geometry file", ImageFileChecks::MaximumGeometryFileBytes), fileName);
}

void
ProjectionGeometry::FromJSONString(const std::string & text, const std::string & src)
{
  json doc;
  try
  {
    doc = json::parse(text);
  }
  catch (const json::parse_error & e)
  {
    lfdrrExceptionMacro(src + ": invalid JSON at byte " + std::to_string(e.byte));
  }
  catch (const json::exception &)
  {
    lfdrrExceptionMacro(src + ": invalid JSON (a number out of range)");
  }
  if (!doc.is_object())
  {
    lfdrrExceptionMacro(src + ": a geometry must be a JSON object");
  }
  if (!doc.contains("detector") || !doc.at("detector").is_object())
  {
    lfdrrExceptionMacro(src + ": 'detector' is missing or is not an object");
  }
  const json & det = doc.at("detector");
  const auto   s = ReadNumbers(doc, "source", 3, "", src);
  const auto   iso = ReadNumbers(doc, "isocenter", 3, "", src);
  const auto   o = ReadNumbers(det, "origin", 3, "detector.", src);
  const auto   u = ReadNumbers(det, "u", 3, "detector.", src);
  const auto   v = ReadNumbers(det, "v", 3, "detector.", src);
  const auto   sp = ReadNumbers(det, "spacing", 2, "detector.", src);
  const auto   sz = ReadNumbers(det, "size", 2, "detector.", src);
  for (unsigned int k = 0; k < 2; ++k)
  {
    if (sz[k] < 1.0 || sz[k] != std::floor(sz[k]) || sz[k] > static_cast<double>(MaximumDetectorSide))
    {
      lfdrrExceptionMacro(src + ": 'detector.size' must hold two whole numbers from 1 to " +
                          std::to_string(MaximumDetectorSide));
    }
  }
  for (unsigned int k = 0; k < 3; ++k)
  {
    m_SourcePoint[k] = s[k];
    m_Isocenter[k] = iso[k];
    m_DetectorOrigin[k] = o[k];
    m_DetectorU[k] = u[k];
    m_DetectorV[k] = v[k];
  }
  m_DetectorSpacing[0] = sp[0];
  m_DetectorSpacing[1] = sp[1];
  m_DetectorSize[0] = static_cast<SizeValueType>(sz[0]);
  m_DetectorSize[1] = static_cast<SizeValueType>(sz[1]);
  // Optional: files written before positions were recorded are head first supine at couch 0.
  m_PatientPosition = PatientPositionEnum::HFS;
  m_CouchAngle = 0.0;
  if (doc.contains("patient_position"))
  {
    if (!doc.at("patient_position").is_string())
    {
      lfdrrExceptionMacro(src + ": 'patient_position' must be a string (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR, FFDL)");
    }
    m_PatientPosition =
      PatientPosition::FromName(doc.at("patient_position").get<std::string>(), src + ": 'patient_position'");
  }
  if (doc.contains("couch_deg"))
  {
    if (!doc.at("couch_deg").is_number())
    {
      lfdrrExceptionMacro(src + ": 'couch_deg' must be a number (degrees)");
    }
    m_CouchAngle = doc.at("couch_deg").get<double>();
    PatientPosition::VerifyCouchAngle(m_CouchAngle, src + ": 'couch_deg'");
  }
  this->Modified();
  try
  {
    this->Validate();
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(src + ": " + e.GetDescription());
  }
}

std::string
ProjectionGeometry::ToJSONString() const
{
  auto arr = [](const double * v, unsigned int n) {
    json a = json::array();
    for (unsigned int k = 0; k < n; ++k)
    {
      a.push_back(v[k]);
    }
    return a;
  };
  json doc;
  doc["source"] = arr(m_SourcePoint.GetDataPointer(), 3);
  doc["detector"]["origin"] = arr(m_DetectorOrigin.GetDataPointer(), 3);
  doc["detector"]["u"] = arr(m_DetectorU.GetDataPointer(), 3);
  doc["detector"]["v"] = arr(m_DetectorV.GetDataPointer(), 3);
  doc["detector"]["spacing"] = arr(m_DetectorSpacing.GetDataPointer(), 2);
  doc["detector"]["size"] = json::array({ m_DetectorSize[0], m_DetectorSize[1] });
  doc["isocenter"] = arr(m_Isocenter.GetDataPointer(), 3);
  doc["patient_position"] = PatientPosition::ToName(m_PatientPosition);
  doc["couch_deg"] = m_CouchAngle;
  return doc.dump(2) + "\n";
}

namespace
{
// How far (mm) the point lies outside the volume's voxels (their faces), 0 inside: per axis the excess beyond the
// index range times the spacing.
double
DistanceOutside(const ImageBase<3> * ct, const ProjectionGeometry::PointType & point)
{
  ContinuousIndex<double, 3> index;
  ct->TransformPhysicalPointToContinuousIndex(point, index);
  const auto & region = ct->GetLargestPossibleRegion();
  double       squared = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double low = region.GetIndex()[d] - 0.5;
    const double high = region.GetIndex()[d] + static_cast<double>(region.GetSize()[d]) - 0.5;
    const double excess = (index[d] < low    ? low - index[d]
                           : index[d] > high ? index[d] - high
                                             : 0.0) *
                          ct->GetSpacing()[d];
    squared += excess * excess;
  }
  return std::sqrt(squared);
}
} // namespace

void
ProjectionGeometry::VerifySourceOutside(const ImageBase<3> * ct) const
{
  if (DistanceOutside(ct, m_SourcePoint) == 0.0)
  {
    lfdrrExceptionMacro("the source lies inside the CT volume; move it outside the CT");
  }
}

void
ProjectionGeometry::VerifyIsocenterInside(const ImageBase<3> * ct, const std::string & ctName) const
{
  const double outside = DistanceOutside(ct, m_Isocenter);
  if (outside > 0.0)
  {
    lfdrrExceptionMacro("the isocenter (" << m_Isocenter[0] << ", " << m_Isocenter[1] << ", " << m_Isocenter[2]
                                          << ") lies " << outside << " mm outside " << ctName
                                          << "; the pose turns about it and the views look through it: put it "
                                             "inside the CT (its world coordinates, mm)");
  }
}

void
ProjectionGeometry::WriteJSON(const std::string & fileName) const
{
  AtomicFileWriter::WriteText(fileName, this->ToJSONString());
}

void
ProjectionGeometry::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "SourcePoint: " << m_SourcePoint << std::endl;
  os << indent << "DetectorOrigin: " << m_DetectorOrigin << std::endl;
  os << indent << "DetectorU: " << m_DetectorU << std::endl;
  os << indent << "DetectorV: " << m_DetectorV << std::endl;
  os << indent << "DetectorSpacing: " << m_DetectorSpacing << std::endl;
  os << indent << "DetectorSize: " << m_DetectorSize << std::endl;
  os << indent << "Isocenter: " << m_Isocenter << std::endl;
  os << indent << "PatientPosition: " << m_PatientPosition << std::endl;
  os << indent << "CouchAngle: " << m_CouchAngle << std::endl;
}
void
ProjectionGeometry::VerifyViews(const std::vector<const ProjectionGeometry *> & views)
{
  for (std::size_t k = 0; k < views.size(); ++k)
  {
    for (std::size_t j = 0; j < k; ++j)
    {
      const ProjectionGeometry & a = *views[j];
      const ProjectionGeometry & b = *views[k];
      if (a.GetPatientPosition() != b.GetPatientPosition())
      {
        lfdrrExceptionMacro("views " << j + 1 << " and " << k + 1 << " have different patient positions ("
                                     << a.GetPatientPosition() << ", " << b.GetPatientPosition()
                                     << "): one pose needs one patient, lying one way");
      }
      const double apart = a.GetIsocenter().EuclideanDistanceTo(b.GetIsocenter());
      if (apart > ViewTolerance)
      {
        lfdrrExceptionMacro("the isocenters of views " << j + 1 << " and " << k + 1 << " differ by " << apart
                                                       << " mm: one pose needs one centre");
      }
      if (a.GetSourcePoint().EuclideanDistanceTo(b.GetSourcePoint()) <= ViewTolerance &&
          a.GetDetectorOrigin().EuclideanDistanceTo(b.GetDetectorOrigin()) <= ViewTolerance &&
          (a.GetDetectorU() - b.GetDetectorU()).GetNorm() < 1e-6 &&
          (a.GetDetectorV() - b.GetDetectorV()).GetNorm() < 1e-6)
      {
        lfdrrExceptionMacro("views " << j + 1 << " and " << k + 1
                                     << " have the same geometry: a second view must look from elsewhere");
      }
    }
  }
}

std::array<ProjectionGeometry::PointType, 8>
ProjectionGeometry::ImageCorners(const ImageBase<3> * image)
{
  std::array<PointType, 8> corners;
  const auto &             region = image->GetLargestPossibleRegion();
  for (int k = 0; k < 8; ++k)
  {
    ContinuousIndex<double, 3> c;
    for (int d = 0; d < 3; ++d)
    {
      c[d] = region.GetIndex()[d] + ((k >> d) & 1 ? region.GetSize()[d] - 0.5 : -0.5);
    }
    image->TransformContinuousIndexToPhysicalPoint(c, corners[k]);
  }
  return corners;
}

} // namespace itk
