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
#include "itkPatientPosition.h"
#include "itkLightFieldDRRCommon.h"
#include "itkMath.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace itk
{
namespace
{
struct PositionRow
{
  PatientPosition::Position position;
  const char *              name;
  const char *              words;
  // LPS component i is sign[i] times table-top component axis[i] (M's rows as a signed permutation).
  int axis[3];
  int sign[3];
};
// The signed permutations M (docs/CONVENTIONS.md §3.1). Supine: posterior is down (y = -Z_t), prone: up; head
// first: the head towards the gantry (z = Y_t); decubitus right: the patient's right side down (x = Z_t).
constexpr PositionRow Rows[] = {
  { PatientPosition::Position::HFS, "HFS", "head first supine", { 0, 2, 1 }, { 1, -1, 1 } },
  { PatientPosition::Position::FFS, "FFS", "feet first supine", { 0, 2, 1 }, { -1, -1, -1 } },
  { PatientPosition::Position::HFP, "HFP", "head first prone", { 0, 2, 1 }, { -1, 1, 1 } },
  { PatientPosition::Position::FFP, "FFP", "feet first prone", { 0, 2, 1 }, { 1, 1, -1 } },
  { PatientPosition::Position::HFDR, "HFDR", "head first decubitus right", { 2, 0, 1 }, { 1, 1, 1 } },
  { PatientPosition::Position::HFDL, "HFDL", "head first decubitus left", { 2, 0, 1 }, { -1, -1, 1 } },
  { PatientPosition::Position::FFDR, "FFDR", "feet first decubitus right", { 2, 0, 1 }, { 1, -1, -1 } },
  { PatientPosition::Position::FFDL, "FFDL", "feet first decubitus left", { 2, 0, 1 }, { -1, 1, -1 } },
};

const PositionRow &
RowOf(PatientPosition::Position position)
{
  for (const auto & row : Rows)
  {
    if (row.position == position)
    {
      return row;
    }
  }
  lfdrrExceptionMacro("unknown patient position " << static_cast<int>(position));
}

// The couch's turn R_z(phi)^T applied to an f vector: its table-top coordinates. phi = 0 leaves it as it is.
PatientPosition::VectorType
FixedToTableTop(double couchDegrees, const PatientPosition::VectorType & f)
{
  if (couchDegrees == 0.0)
  {
    return f;
  }
  const double                phi = couchDegrees * Math::pi / 180.0;
  const double                c = std::cos(phi);
  const double                s = std::sin(phi);
  PatientPosition::VectorType t;
  t[0] = c * f[0] + s * f[1];
  t[1] = -s * f[0] + c * f[1];
  t[2] = f[2];
  return t;
}

// A signed number with one decimal, "+" for positives: how a couch move is read.
std::string
Signed(double value, int decimals)
{
  char text[64];
  // -0.0 prints as 0.0: a move too small to show has no sign.
  const double shown = std::round(value * std::pow(10.0, decimals)) / std::pow(10.0, decimals);
  std::snprintf(text, sizeof(text), shown == 0.0 ? "%.*f" : "%+.*f", decimals, shown == 0.0 ? 0.0 : value);
  return text;
}
} // namespace

const char *
PatientPosition::ToName(Position position)
{
  return RowOf(position).name;
}

const char *
PatientPosition::ToWords(Position position)
{
  return RowOf(position).words;
}

PatientPosition::Position
PatientPosition::FromName(const std::string & name, const std::string & where)
{
  for (const auto & row : Rows)
  {
    if (name == row.name)
    {
      return row.position;
    }
  }
  lfdrrExceptionMacro(where << ": '" << name
                            << "' is not a patient position (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR or FFDL)");
}

void
PatientPosition::VerifyCouchAngle(double couchDegrees, const std::string & where)
{
  if (!(couchDegrees >= MinimumCouchAngle && couchDegrees <= MaximumCouchAngle))
  {
    lfdrrExceptionMacro(where << " must be a number within [" << MinimumCouchAngle << ", " << MaximumCouchAngle
                              << "] degrees, not " << couchDegrees);
  }
}

void
PatientPosition::VerifyTolerance(double toleranceMm, double toleranceDegrees, const std::string & where)
{
  if (!(toleranceMm > 0.0 && toleranceMm <= MaximumToleranceMm) ||
      !(toleranceDegrees > 0.0 && toleranceDegrees <= MaximumToleranceDegrees))
  {
    lfdrrExceptionMacro(where << " must be positive, at most " << MaximumToleranceMm << " mm and "
                              << MaximumToleranceDegrees << " degrees, not " << toleranceMm << " mm, "
                              << toleranceDegrees << " degrees");
  }
}

PatientPosition::MatrixType
PatientPosition::TableTopToPatient(Position position)
{
  const PositionRow & row = RowOf(position);
  MatrixType          m;
  m.Fill(0.0);
  for (unsigned int i = 0; i < 3; ++i)
  {
    m(i, row.axis[i]) = row.sign[i];
  }
  return m;
}

PatientPosition::MatrixType
PatientPosition::FixedToPatient(Position position, double couchDegrees)
{
  MatrixType m;
  for (unsigned int j = 0; j < 3; ++j)
  {
    VectorType e;
    e.Fill(0.0);
    e[j] = 1.0;
    const VectorType column = PatientDirection(position, couchDegrees, e);
    for (unsigned int i = 0; i < 3; ++i)
    {
      m(i, j) = column[i];
    }
  }
  return m;
}

PatientPosition::VectorType
PatientPosition::PatientDirection(Position position, double couchDegrees, const VectorType & fixed)
{
  const PositionRow & row = RowOf(position);
  const VectorType    t = FixedToTableTop(couchDegrees, fixed);
  VectorType          lps;
  for (unsigned int i = 0; i < 3; ++i)
  {
    lps[i] = (row.sign[i] > 0 ? t[row.axis[i]] : -t[row.axis[i]]) + 0.0;
  }
  return lps;
}

const char *
PatientPosition::TableTopDirection(Position position, unsigned int axis, bool towardsPositive)
{
  if (axis > 2)
  {
    lfdrrExceptionMacro("table-top axis " << axis << " does not exist (0, 1, 2)");
  }
  const PositionRow & row = RowOf(position);
  for (unsigned int i = 0; i < 3; ++i)
  {
    if (row.axis[i] == static_cast<int>(axis))
    {
      // +X_t lies along LPS axis i with the sign of M's entry.
      const bool                plus = (row.sign[i] > 0) == towardsPositive;
      static const char * const words[3][2] = { { "the patient's right", "the patient's left" },
                                                { "the patient's front", "the patient's back" },
                                                { "the feet", "the head" } };
      return words[i][plus ? 1 : 0];
    }
  }
  return "";
}

PatientPosition::CouchCorrection
PatientPosition::CorrectionOf(const PoseType & pose, Position position, double couchDegrees, double toleranceMm,
                              double toleranceDegrees)
{
  constexpr double degree = Math::pi / 180.0;
  auto             axisRotation = [](unsigned int axis, double angle) {
    MatrixType   r;
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    r.SetIdentity();
    const unsigned int a = (axis + 1) % 3;
    const unsigned int b = (axis + 2) % 3;
    r(a, a) = c;
    r(a, b) = -s;
    r(b, a) = s;
    r(b, b) = c;
    return r;
  };
  const MatrixType r =
    axisRotation(2, pose[5] * degree) * axisRotation(1, pose[4] * degree) * axisRotation(0, pose[3] * degree);
  const MatrixType m = TableTopToPatient(position);
  const MatrixType rt(r.GetTranspose());
  const MatrixType mt(m.GetTranspose());
  VectorType       t;
  t[0] = pose[0];
  t[1] = pose[1];
  t[2] = pose[2];
  const VectorType move = mt * (-(rt * t));
  const MatrixType q = mt * rt * m;

  CouchCorrection c;
  c.position = position;
  c.couchDegrees = couchDegrees;
  c.lateral = move[0];
  c.longitudinal = move[1];
  c.vertical = move[2];
  c.roll = std::asin(std::max(-1.0, std::min(1.0, -q(2, 0)))) / degree;
  c.pitch = std::atan2(q(2, 1), q(2, 2)) / degree;
  c.yaw = std::atan2(q(1, 0), q(0, 0)) / degree;
  c.toleranceMm = toleranceMm;
  c.toleranceDegrees = toleranceDegrees;
  c.withinTolerance =
    std::max({ std::abs(c.lateral), std::abs(c.longitudinal), std::abs(c.vertical) }) <= toleranceMm &&
    std::max({ std::abs(c.pitch), std::abs(c.roll), std::abs(c.yaw) }) <= toleranceDegrees;
  return c;
}

std::string
PatientPosition::CouchCorrection::Describe() const
{
  const char * names[3] = { "lateral", "longitudinal", "vertical" };
  const double moves[3] = { lateral, longitudinal, vertical };
  std::string  line;
  for (unsigned int a = 0; a < 3; ++a)
  {
    line += std::string(a ? ", " : "") + names[a] + " " + Signed(moves[a], 1) + " mm";
    if (std::round(moves[a] * 10.0) != 0.0)
    {
      line += std::string(" (towards ") + TableTopDirection(position, a, moves[a] > 0.0) + ")";
    }
  }
  line += "; pitch " + Signed(pitch, 2) + " deg, roll " + Signed(roll, 2) + " deg, yaw " + Signed(yaw, 2) + " deg";
  char tolerance[96];
  std::snprintf(tolerance, sizeof(tolerance), " (%g mm, %g deg)", toleranceMm, toleranceDegrees);
  line += std::string(withinTolerance ? "; within tolerance" : "; beyond tolerance") + tolerance;
  return line;
}

std::ostream &
operator<<(std::ostream & out, const PatientPosition::Position value)
{
  return out << PatientPosition::ToName(value);
}
} // namespace itk
