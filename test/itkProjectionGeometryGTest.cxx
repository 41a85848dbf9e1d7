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
#include "itkMath.h"
#include "itkPatientPosition.h"
#include "itkRTImageFile.h"
#include "itkRegistrationSettings.h"
#include "lfdrrTestUtilities.h"
#include "vnl/vnl_det.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

namespace
{
using itk::ProjectionGeometry;

ProjectionGeometry::Pointer
MakeAP()
{
  ProjectionGeometry::PointType iso;
  iso[0] = 10;
  iso[1] = -20;
  iso[2] = 30;
  ProjectionGeometry::SizeType    size = { { 5, 3 } };
  ProjectionGeometry::SpacingType spacing;
  spacing[0] = 2.0;
  spacing[1] = 1.5;
  return ProjectionGeometry::FromConventional(1000, 1500, 0, iso, size, spacing);
}

std::string
Message(const ProjectionGeometry * g)
{
  try
  {
    g->Validate();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}
} // namespace

TEST(ProjectionGeometry, ConventionalAPAndLateral)
{
  auto g = MakeAP();
  // Gantry 0: source anterior (-y), detector beyond the isocenter, u = +x, v = -z.
  EXPECT_NEAR(g->GetSourcePoint()[0], 10.0, 1e-12);
  EXPECT_NEAR(g->GetSourcePoint()[1], -1020.0, 1e-12);
  EXPECT_NEAR(g->GetSourcePoint()[2], 30.0, 1e-12);
  const auto c = g->GetDetectorCenter();
  EXPECT_NEAR(c[0], 10.0, 1e-12);
  EXPECT_NEAR(c[1], 480.0, 1e-12);
  EXPECT_NEAR(c[2], 30.0, 1e-12);
  // Pixel (0,0) is the top-left corner: patient's right (-x), head (+z).
  const auto p00 = g->GetPixelCenter(0, 0);
  EXPECT_NEAR(p00[0], 10.0 - 4.0, 1e-12);
  EXPECT_NEAR(p00[2], 30.0 + 1.5, 1e-12);
  const auto p41 = g->GetPixelCenter(4, 1);
  EXPECT_NEAR(p41[0], 10.0 + 4.0, 1e-12);
  EXPECT_NEAR(p41[2], 30.0, 1e-12);
  // The normal u x v points from the source towards the detector.
  const auto n = g->GetDetectorNormal();
  EXPECT_NEAR(n[1], 1.0, 1e-12);

  ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  auto lat = ProjectionGeometry::FromConventional(800, 1200, 90, iso, { { 4, 4 } }, g->GetDetectorSpacing());
  EXPECT_NEAR(lat->GetSourcePoint()[0], 800.0, 1e-9); // patient's left
  EXPECT_NEAR(lat->GetSourcePoint()[1], 0.0, 1e-9);
  EXPECT_NEAR(lat->GetDetectorCenter()[0], -400.0, 1e-9);
  EXPECT_NEAR(lat->GetDetectorU()[1], 1.0, 1e-12);
  EXPECT_NO_THROW(lat->Validate());
}

TEST(ProjectionGeometry, APointProjectsOntoThePixelWhoseRayCrossesIt)
{
  // Magnification by hand: gantry 0, SAD 1000, SID 1500; a point 10 mm to the patient's left (+x) and 20 mm
  // superior of the isocenter, 100 mm anterior of it (nearer the source), lands at 10 * 1500 / 900 mm along u and
  // -20 * 1500 / 900 along v from the detector centre.
  ProjectionGeometry::PointType iso;
  iso[0] = 5.0;
  iso[1] = -7.0;
  iso[2] = 11.0;
  auto g =
    ProjectionGeometry::FromConventional(1000, 1500, 0, iso, { { 64, 48 } }, ProjectionGeometry::SpacingType(0.5));
  ProjectionGeometry::PointType p = iso;
  p[0] += 10.0;
  p[1] -= 100.0;
  p[2] += 20.0;
  std::array<double, 2> ij{};
  ASSERT_TRUE(g->ProjectToPixel(p, ij));
  EXPECT_NEAR(ij[0], 31.5 + 10.0 * 1500.0 / 900.0 / 0.5, 1e-9);
  EXPECT_NEAR(ij[1], 23.5 - 20.0 * 1500.0 / 900.0 / 0.5, 1e-9);
  // Every point of a pixel's ray projects onto that pixel, on an oblique view too.
  auto oblique =
    ProjectionGeometry::FromConventional(900, 1400, 37, iso, { { 32, 32 } }, ProjectionGeometry::SpacingType(1.25));
  for (const double t : { 0.2, 0.5, 0.9, 1.0 })
  {
    const auto on = oblique->GetSourcePoint() + (oblique->GetPixelCenter(3.25, 27.5) - oblique->GetSourcePoint()) * t;
    ASSERT_TRUE(oblique->ProjectToPixel(on, ij));
    EXPECT_NEAR(ij[0], 3.25, 1e-9);
    EXPECT_NEAR(ij[1], 27.5, 1e-9);
  }
  // Behind the source, or level with it: no projection.
  const auto behind = oblique->GetSourcePoint() - (oblique->GetPixelCenter(3, 3) - oblique->GetSourcePoint());
  EXPECT_FALSE(oblique->ProjectToPixel(behind, ij));
  EXPECT_FALSE(oblique->ProjectToPixel(oblique->GetSourcePoint(), ij));
}

TEST(ProjectionGeometry, JSONRoundTripIsExact)
{
  auto              g = MakeAP();
  const std::string file = lfdrr_test::OutputDir() + "/geometry_roundtrip.json";
  g->WriteJSON(file);
  auto h = ProjectionGeometry::New();
  h->ReadJSON(file);
  EXPECT_EQ(g->GetSourcePoint(), h->GetSourcePoint());
  EXPECT_EQ(g->GetDetectorOrigin(), h->GetDetectorOrigin());
  EXPECT_EQ(g->GetDetectorU(), h->GetDetectorU());
  EXPECT_EQ(g->GetDetectorV(), h->GetDetectorV());
  EXPECT_EQ(g->GetDetectorSpacing(), h->GetDetectorSpacing());
  EXPECT_EQ(g->GetDetectorSize(), h->GetDetectorSize());
  EXPECT_EQ(g->GetIsocenter(), h->GetIsocenter());
  EXPECT_EQ(g->ToJSONString(), h->ToJSONString());
  std::ostringstream os;
  h->Print(os);
  EXPECT_NE(os.str().find("DetectorSize"), std::string::npos);
}

TEST(ProjectionGeometry, InvalidGeometryIsRefusedWithAReason)
{
  auto g = MakeAP();
  EXPECT_EQ(Message(g), "");
  auto bad = MakeAP();
  auto u = bad->GetDetectorU();
  u[1] = 0.3;
  bad->SetDetectorU(u);
  EXPECT_NE(Message(bad).find("orthonormal"), std::string::npos);

  bad = MakeAP();
  bad->SetDetectorSpacing(ProjectionGeometry::SpacingType(0.0));
  EXPECT_NE(Message(bad).find("spacing"), std::string::npos);

  bad = MakeAP();
  bad->SetDetectorSize({ { 0, 3 } });
  EXPECT_NE(Message(bad).find("size"), std::string::npos);

  bad = MakeAP();
  bad->SetDetectorSize({ { 1000000, 1000000 } });
  EXPECT_NE(Message(bad).find("exceeds"), std::string::npos);

  // Detector plane through the source.
  bad = MakeAP();
  auto o = bad->GetDetectorOrigin();
  o[1] = bad->GetSourcePoint()[1];
  bad->SetDetectorOrigin(o);
  EXPECT_NE(Message(bad).find("through the source"), std::string::npos);

  // Detector behind the source.
  bad = MakeAP();
  o = bad->GetDetectorOrigin();
  o[1] = -2000.0;
  bad->SetDetectorOrigin(o);
  EXPECT_NE(Message(bad).find("behind the source"), std::string::npos);

  bad = MakeAP();
  auto s = bad->GetSourcePoint();
  s[0] = std::numeric_limits<double>::quiet_NaN();
  bad->SetSourcePoint(s);
  EXPECT_NE(Message(bad).find("not finite"), std::string::npos);

  ProjectionGeometry::PointType iso;
  iso.Fill(0);
  EXPECT_THROW(ProjectionGeometry::FromConventional(1000, 900, 0, iso, { { 4, 4 } }, g->GetDetectorSpacing()),
               itk::ExceptionObject);
  EXPECT_THROW(ProjectionGeometry::FromConventional(-5, 900, 0, iso, { { 4, 4 } }, g->GetDetectorSpacing()),
               itk::ExceptionObject);
}

TEST(ProjectionGeometry, JSONErrorsNameTheFileAndTheKey)
{
  auto expectError = [](const std::string & text, const std::string & needle) {
    auto g = ProjectionGeometry::New();
    try
    {
      g->FromJSONString(text, "geom.json");
      ADD_FAILURE() << "accepted: " << text;
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string msg = e.GetDescription();
      EXPECT_EQ(msg.rfind("geom.json: ", 0), 0u) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
  };
  const std::string good = MakeAP()->ToJSONString();
  auto              g = ProjectionGeometry::New();
  EXPECT_NO_THROW(g->FromJSONString(good, "geom.json"));
  expectError("{ \"source\": [1,2", "invalid JSON");
  expectError("[1,2,3]", "JSON object");
  expectError("{\"source\":[0,-1000,0],\"isocenter\":[0,0,0]}", "'detector'");
  std::string noU = good;
  noU.replace(noU.find("\"u\""), 3, "\"w\"");
  expectError(noU, "'detector.u' is missing");
  std::string wrongType = good;
  wrongType.replace(wrongType.find("\"source\": ["), 11, "\"source\": [\"a\",");
  expectError(wrongType, "'source' must be an array of 3 numbers");
  expectError("{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-2,500,2],\"u\":[1,0,0],"
              "\"v\":[0,0,-1],\"spacing\":[1,1],\"size\":[1e12,4]}}",
              "'detector.size'");
  expectError("{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-2,500,2],\"u\":[1,0,0],"
              "\"v\":[0,0,-1],\"spacing\":[1e999,1],\"size\":[4,4]}}",
              "invalid JSON");
  expectError("{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-2,500,2],\"u\":[1,0,0],"
              "\"v\":[0,0.5,-1],\"spacing\":[1,1],\"size\":[4,4]}}",
              "orthonormal");
  expectError("{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-2,500,2],\"u\":[1,0,0],"
              "\"v\":[0,1,0],\"spacing\":[1,1],\"size\":[4,4]}}",
              "parallel to the beam");
  auto h = ProjectionGeometry::New();
  EXPECT_THROW(h->ReadJSON("/nonexistent/geom.json"), itk::ExceptionObject);
}

TEST(ProjectionGeometry, PoseTransformIsZYXAboutTheIsocenter)
{
  auto g = MakeAP();
  auto t = g->MakePoseTransform({ 1, 2, 3, 10, 20, 30 });
  EXPECT_TRUE(t->GetComputeZYX());
  // The isocenter moves by the translation only.
  const auto c = t->TransformPoint(g->GetIsocenter());
  EXPECT_NEAR(c[0], 11.0, 1e-12);
  EXPECT_NEAR(c[1], -18.0, 1e-12);
  EXPECT_NEAR(c[2], 33.0, 1e-12);
  // R = Rz Ry Rx: check against matrices built by hand.
  const double              ax = 10 * itk::Math::pi / 180, ay = 20 * itk::Math::pi / 180, az = 30 * itk::Math::pi / 180;
  itk::Matrix<double, 3, 3> rx, ry, rz;
  rx.SetIdentity();
  ry.SetIdentity();
  rz.SetIdentity();
  rx[1][1] = std::cos(ax);
  rx[1][2] = -std::sin(ax);
  rx[2][1] = std::sin(ax);
  rx[2][2] = std::cos(ax);
  ry[0][0] = std::cos(ay);
  ry[0][2] = std::sin(ay);
  ry[2][0] = -std::sin(ay);
  ry[2][2] = std::cos(ay);
  rz[0][0] = std::cos(az);
  rz[0][1] = -std::sin(az);
  rz[1][0] = std::sin(az);
  rz[1][1] = std::cos(az);
  const auto r = rz * ry * rx;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      EXPECT_NEAR(t->GetMatrix()[i][j], r[i][j], 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Patient positions and the couch (docs/CONVENTIONS.md §3.1)

namespace
{
using itk::PatientPosition;
using Position = PatientPosition::Position;

PatientPosition::VectorType
Vec(double x, double y, double z)
{
  PatientPosition::VectorType v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  return v;
}

// Anatomy stated in words, independently of the matrices: where the table top's up (+Z_t) and the direction
// towards the gantry (+Y_t) point on the patient, in LPS (x the patient's left, y posterior, z the head).
struct Anatomy
{
  Position                    position;
  PatientPosition::VectorType up, towardsGantry;
};
const std::vector<Anatomy> &
Anatomies()
{
  static const std::vector<Anatomy> all = {
    { Position::HFS, Vec(0, -1, 0), Vec(0, 0, 1) },  // supine: the front up; the head to the gantry
    { Position::FFS, Vec(0, -1, 0), Vec(0, 0, -1) }, // the feet to the gantry
    { Position::HFP, Vec(0, 1, 0), Vec(0, 0, 1) },   // prone: the back up
    { Position::FFP, Vec(0, 1, 0), Vec(0, 0, -1) },
    { Position::HFDR, Vec(1, 0, 0), Vec(0, 0, 1) },  // decubitus right: the right side down, the left up
    { Position::HFDL, Vec(-1, 0, 0), Vec(0, 0, 1) }, // decubitus left: the left side down, the right up
    { Position::FFDR, Vec(1, 0, 0), Vec(0, 0, -1) },
    { Position::FFDL, Vec(-1, 0, 0), Vec(0, 0, -1) },
  };
  return all;
}

PatientPosition::MatrixType
RotationZ(double degrees)
{
  const double                a = degrees * itk::Math::pi / 180.0;
  PatientPosition::MatrixType r;
  r.SetIdentity();
  r[0][0] = std::cos(a);
  r[0][1] = -std::sin(a);
  r[1][0] = std::sin(a);
  r[1][1] = std::cos(a);
  return r;
}

ProjectionGeometry::PointType
Iso()
{
  ProjectionGeometry::PointType iso;
  iso[0] = 10;
  iso[1] = -20;
  iso[2] = 30;
  return iso;
}

ProjectionGeometry::SpacingType
Spacing(double su, double sv)
{
  ProjectionGeometry::SpacingType s;
  s[0] = su;
  s[1] = sv;
  return s;
}
} // namespace

TEST(PatientPosition, EachMatrixIsAProperRotationWithTheAnatomyOfItsName)
{
  ASSERT_EQ(Anatomies().size(), PatientPosition::AllPositions.size());
  for (const auto & a : Anatomies())
  {
    const std::string what = PatientPosition::ToName(a.position);
    const auto        m = PatientPosition::TableTopToPatient(a.position);
    // A signed permutation with determinant +1 (a rotation, no mirror).
    const auto mtm = PatientPosition::MatrixType(m.GetTranspose()) * m;
    for (unsigned int i = 0; i < 3; ++i)
    {
      for (unsigned int j = 0; j < 3; ++j)
      {
        EXPECT_TRUE(m[i][j] == 0.0 || m[i][j] == 1.0 || m[i][j] == -1.0) << what;
        EXPECT_EQ(mtm[i][j], i == j ? 1.0 : 0.0) << what;
      }
    }
    EXPECT_EQ(vnl_det(m.GetVnlMatrix()), 1.0) << what;
    // Up and towards the gantry as the name says; with det +1 these fix the matrix.
    EXPECT_EQ(m * Vec(0, 0, 1), a.up) << what;
    EXPECT_EQ(m * Vec(0, 1, 0), a.towardsGantry) << what;
    EXPECT_EQ(PatientPosition::FromName(what, "test"), a.position);
  }
  // The issue's statements, entry by entry: HFS x = X_t, y = -Z_t, z = Y_t; HFDL x = -Z_t, y = -X_t, z = Y_t.
  const auto hfs = PatientPosition::TableTopToPatient(Position::HFS);
  EXPECT_EQ(hfs * Vec(1, 2, 3), Vec(1, -3, 2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::FFS) * Vec(1, 2, 3), Vec(-1, -3, -2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::HFP) * Vec(1, 2, 3), Vec(-1, 3, 2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::FFP) * Vec(1, 2, 3), Vec(1, 3, -2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::HFDL) * Vec(1, 2, 3), Vec(-3, -1, 2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::HFDR) * Vec(1, 2, 3), Vec(3, 1, 2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::FFDL) * Vec(1, 2, 3), Vec(-3, 1, -2));
  EXPECT_EQ(PatientPosition::TableTopToPatient(Position::FFDR) * Vec(1, 2, 3), Vec(3, -1, -2));
  // A supine patient head first, seen from the couch foot: the patient's left is on the observer's right (+X).
  EXPECT_EQ(hfs * Vec(1, 0, 0), Vec(1, 0, 0));

  // Words of the table-top axes.
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFS, 0, true), "the patient's left");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFS, 0, false), "the patient's right");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::FFS, 0, true), "the patient's right");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFS, 1, true), "the head");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::FFP, 1, true), "the feet");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFS, 2, true), "the patient's front");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFP, 2, true), "the patient's back");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFDL, 2, true), "the patient's right");
  EXPECT_STREQ(PatientPosition::TableTopDirection(Position::HFDR, 2, false), "the patient's right");
}

TEST(PatientPosition, NamesAreDICOMsAndOthersAreRefusedInOneLine)
{
  for (const char * bad : { "hfs", "HF S", "", "SUPINE", "HFS\\FFS" })
  {
    const std::string message = lfdrr_test::Refusal([&] { PatientPosition::FromName(bad, "file.dcm: tag"); });
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_EQ(message,
              std::string("file.dcm: tag: '") + bad +
                "' is not a patient position (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR or FFDL)");
  }
  EXPECT_STREQ(PatientPosition::ToWords(Position::FFDL), "feet first decubitus left");
}

TEST(PatientPosition, TheCouchTurnsTheTableTopCounterClockwiseSeenFromAbove)
{
  for (const auto & a : Anatomies())
  {
    const auto m = PatientPosition::TableTopToPatient(a.position);
    for (const double couch : { 0.0, 10.0, 90.0, -45.0, 270.0 })
    {
      // LPS = M R_z(phi)^T f, against a product of matrices built here.
      const auto expected = m * PatientPosition::MatrixType(RotationZ(couch).GetTranspose());
      const auto a2p = PatientPosition::FixedToPatient(a.position, couch);
      for (unsigned int i = 0; i < 3; ++i)
      {
        for (unsigned int j = 0; j < 3; ++j)
        {
          EXPECT_NEAR(a2p[i][j], expected[i][j], 1e-15);
        }
      }
    }
    EXPECT_EQ(PatientPosition::FixedToPatient(a.position, 0.0), m); // exactly M at couch 0
  }
  // Couch 90: the couch foot (-Y_t), which faced the observer (-Y_F), has turned to +X_F; so for HFS the room's +X
  // points to the feet and the room's +Y (towards the gantry) to the patient's left. Up stays anterior.
  const auto x = PatientPosition::PatientDirection(Position::HFS, 90.0, Vec(1, 0, 0));
  const auto y = PatientPosition::PatientDirection(Position::HFS, 90.0, Vec(0, 1, 0));
  EXPECT_LT((x - Vec(0, 0, -1)).GetNorm(), 1e-15);
  EXPECT_LT((y - Vec(1, 0, 0)).GetNorm(), 1e-15);
  EXPECT_EQ(PatientPosition::PatientDirection(Position::HFS, 90.0, Vec(0, 0, 1)), Vec(0, -1, 0));
  for (const double bad : { std::nan(""), std::numeric_limits<double>::infinity(), 721.0, -361.0 })
  {
    const std::string message = lfdrr_test::Refusal([&] { PatientPosition::VerifyCouchAngle(bad, "--couch"); });
    EXPECT_EQ(message.find("--couch must be a number within [-360, 720] degrees"), 0u) << message;
  }
}

TEST(ProjectionGeometry, ConventionalHeadFirstSupineAtCouch0IsBitIdenticalToTheFormerFormulas)
{
  const auto size = ProjectionGeometry::SizeType{ { 7, 5 } };
  for (double gantry = -360.0; gantry <= 720.0; gantry += 7.25)
  {
    const auto g = ProjectionGeometry::FromConventional(1000, 1500, gantry, Iso(), size, Spacing(0.8, 1.1));
    const auto h =
      ProjectionGeometry::FromConventional(1000, 1500, gantry, Iso(), size, Spacing(0.8, 1.1), Position::HFS, 0.0);
    // The formulas before positions existed, copied: S = c + SAD (sin, -cos, 0), u = (cos, sin, 0), v = (0, 0, -1).
    const double                        theta = gantry * itk::Math::pi / 180.0;
    ProjectionGeometry::VectorType      toward = Vec(std::sin(theta), -std::cos(theta), 0.0);
    ProjectionGeometry::VectorType      u = Vec(std::cos(theta), std::sin(theta), 0.0);
    ProjectionGeometry::VectorType      v = Vec(0.0, 0.0, -1.0);
    const ProjectionGeometry::PointType centre = Iso() - toward * 500.0;
    const auto                          origin = centre - u * (0.5 * (7.0 - 1.0) * 0.8) - v * (0.5 * (5.0 - 1.0) * 1.1);
    for (const auto * geometry : { g.GetPointer(), h.GetPointer() })
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        // Bits, signs of zero included.
        EXPECT_EQ(std::memcmp(&geometry->GetSourcePoint()[k], &(Iso() + toward * 1000.0)[k], sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&geometry->GetDetectorU()[k], &u[k], sizeof(double)), 0) << gantry;
        EXPECT_EQ(std::memcmp(&geometry->GetDetectorV()[k], &v[k], sizeof(double)), 0) << gantry;
        EXPECT_EQ(std::memcmp(&geometry->GetDetectorOrigin()[k], &origin[k], sizeof(double)), 0) << gantry;
      }
      EXPECT_EQ(geometry->GetPatientPosition(), Position::HFS);
      EXPECT_EQ(geometry->GetCouchAngle(), 0.0);
    }
    EXPECT_EQ(g->ToJSONString(), h->ToJSONString());
  }
}

TEST(ProjectionGeometry, ConventionalFollowsThePatientPositionAndTheCouch)
{
  const auto size = ProjectionGeometry::SizeType{ { 6, 4 } };
  for (const auto & a : Anatomies())
  {
    for (const double couch : { 0.0, 10.0, -30.0, 90.0 })
    {
      for (const double gantry : { 0.0, 90.0, 33.5, 270.0 })
      {
        const std::string what = std::string(PatientPosition::ToName(a.position)) + " couch " + std::to_string(couch) +
                                 " gantry " + std::to_string(gantry);
        const auto g =
          ProjectionGeometry::FromConventional(1000, 1400, gantry, Iso(), size, Spacing(1, 1), a.position, couch);
        EXPECT_EQ(g->GetPatientPosition(), a.position) << what;
        EXPECT_EQ(g->GetCouchAngle(), couch) << what;
        // In the fixed frame, from the IEC formulas and LPS = M R_z(phi)^T f built here.
        const auto toLPS =
          PatientPosition::TableTopToPatient(a.position) * PatientPosition::MatrixType(RotationZ(couch).GetTranspose());
        const double r = gantry * itk::Math::pi / 180.0;
        const auto   source = Iso() + toLPS * Vec(std::sin(r), 0, std::cos(r)) * 1000.0;
        EXPECT_LT(g->GetSourcePoint().EuclideanDistanceTo(source), 1e-9) << what;
        EXPECT_LT((g->GetDetectorU() - toLPS * Vec(std::cos(r), 0, -std::sin(r))).GetNorm(), 1e-12) << what;
        EXPECT_LT((g->GetDetectorV() - toLPS * Vec(0, -1, 0)).GetNorm(), 1e-12) << what;
        EXPECT_LT(g->GetDetectorCenter().EuclideanDistanceTo(Iso() + (Iso() - source) * 0.4), 1e-9) << what;
      }
    }
  }
  // Anatomy at gantry 90 (source on the room's +X, the right seen from the couch foot): FFS the patient's right;
  // HFDL (left side down) gantry 0 (source above): the patient's right; HFP gantry 0: posterior.
  auto at = [&](Position p, double gantry, double couch) {
    const auto g = ProjectionGeometry::FromConventional(1000, 1400, gantry, Iso(), size, Spacing(1, 1), p, couch);
    return ProjectionGeometry::VectorType((g->GetSourcePoint() - Iso()) / 1000.0);
  };
  EXPECT_LT((at(Position::FFS, 90, 0) - Vec(-1, 0, 0)).GetNorm(), 1e-12);
  EXPECT_LT((at(Position::HFDL, 0, 0) - Vec(-1, 0, 0)).GetNorm(), 1e-12);
  EXPECT_LT((at(Position::HFP, 0, 0) - Vec(0, 1, 0)).GetNorm(), 1e-12);
  EXPECT_LT((at(Position::HFS, 90, 90) - Vec(0, 0, -1)).GetNorm(), 1e-12); // the couch turned: towards the feet
  for (const double bad : { std::nan(""), std::numeric_limits<double>::infinity() })
  {
    const std::string message = lfdrr_test::Refusal(
      [&] { ProjectionGeometry::FromConventional(1000, 1400, 0, Iso(), size, Spacing(1, 1), Position::HFS, bad); });
    EXPECT_EQ(message.find("the couch angle must be a number within"), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(ProjectionGeometry, PositionAndCouchGoThroughJSONAndBinning)
{
  const auto g =
    ProjectionGeometry::FromConventional(1000, 1400, 30, Iso(), { { 8, 6 } }, Spacing(1, 1), Position::FFDL, 12.5);
  const auto h = ProjectionGeometry::New();
  h->FromJSONString(g->ToJSONString(), "g.json");
  EXPECT_EQ(h->GetPatientPosition(), Position::FFDL);
  EXPECT_EQ(h->GetCouchAngle(), 12.5);
  EXPECT_EQ(g->ToJSONString(), h->ToJSONString());
  EXPECT_NE(g->ToJSONString().find("\"patient_position\": \"FFDL\""), std::string::npos);
  EXPECT_NE(g->ToJSONString().find("\"couch_deg\": 12.5"), std::string::npos);
  EXPECT_EQ(g->MakeBinned(2)->GetPatientPosition(), Position::FFDL);
  EXPECT_EQ(g->MakeBinned(2)->GetCouchAngle(), 12.5);
  // A file without the keys is head first supine at couch 0.
  const std::string bare =
    R"({"source": [0, -1000, 0], "isocenter": [0, 0, 0], "detector": {"origin": [-1.5, 500, 1.5], "u": [1, 0, 0],
        "v": [0, 0, -1], "spacing": [1, 1], "size": [4, 4]}})";
  h->FromJSONString(bare, "bare.json");
  EXPECT_EQ(h->GetPatientPosition(), Position::HFS);
  EXPECT_EQ(h->GetCouchAngle(), 0.0);
  auto withKey = [&](const std::string & key) { return bare.substr(0, bare.size() - 1) + ", " + key + "}"; };
  EXPECT_EQ(lfdrr_test::Refusal([&] { h->FromJSONString(withKey(R"("patient_position": "XYZ")"), "p.json"); }),
            "p.json: 'patient_position': 'XYZ' is not a patient position (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR or "
            "FFDL)");
  EXPECT_EQ(lfdrr_test::Refusal([&] { h->FromJSONString(withKey(R"("patient_position": 3)"), "p.json"); }),
            "p.json: 'patient_position' must be a string (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR, FFDL)");
  EXPECT_EQ(lfdrr_test::Refusal([&] { h->FromJSONString(withKey(R"("couch_deg": "ten")"), "p.json"); }),
            "p.json: 'couch_deg' must be a number (degrees)");
  EXPECT_EQ(lfdrr_test::Refusal([&] { h->FromJSONString(withKey(R"("couch_deg": 1000)"), "p.json"); }),
            "p.json: 'couch_deg' must be a number within [-360, 720] degrees, not 1000");
}

TEST(ProjectionGeometry, ViewsOfDifferentPatientPositionsAreRefused)
{
  const auto a = ProjectionGeometry::FromConventional(1000, 1400, 0, Iso(), { { 4, 4 } }, Spacing(1, 1));
  const auto b =
    ProjectionGeometry::FromConventional(1000, 1400, 90, Iso(), { { 4, 4 } }, Spacing(1, 1), Position::HFS, 10);
  const auto c =
    ProjectionGeometry::FromConventional(1000, 1400, 90, Iso(), { { 4, 4 } }, Spacing(1, 1), Position::FFS, 0);
  EXPECT_NO_THROW(ProjectionGeometry::VerifyViews({ a.GetPointer(), b.GetPointer() })); // couches may differ
  EXPECT_EQ(lfdrr_test::Refusal([&] {
              ProjectionGeometry::VerifyViews({ a.GetPointer(), b.GetPointer(), c.GetPointer() });
            }),
            "views 1 and 3 have different patient positions (HFS, FFS): one pose needs one patient, lying one way");
}

TEST(RTImageFile, PatientPositionAndCouchRoundTrip)
{
  auto drr = itk::Image<float, 2>::New();
  drr->SetRegions(itk::Image<float, 2>::SizeType{ { 6, 4 } });
  drr->Allocate();
  drr->FillBuffer(1.5f);
  const std::string path = lfdrr_test::OutputDir() + "/position_round_trip.dcm";
  for (const auto & a : Anatomies())
  {
    for (const double couch : { 0.0, 10.0, -30.0, 270.0 })
    {
      for (const double gantry : { 0.0, 90.0, 33.5 })
      {
        const std::string what = std::string(PatientPosition::ToName(a.position)) + " couch " + std::to_string(couch) +
                                 " gantry " + std::to_string(gantry);
        const auto written = ProjectionGeometry::FromConventional(
          1000, 1500, gantry, Iso(), { { 6, 4 } }, Spacing(0.8, 1.2), a.position, couch);
        itk::RTImageFile::Write(drr, *written, path, itk::RTImageFile::Identity{});
        const auto back = itk::RTImageFile::ReadGeometry(path);
        EXPECT_EQ(back->GetPatientPosition(), a.position) << what;
        EXPECT_EQ(back->GetCouchAngle(), couch) << what;
        EXPECT_LT(back->GetSourcePoint().EuclideanDistanceTo(written->GetSourcePoint()), 1e-6) << what;
        EXPECT_LT(back->GetDetectorOrigin().EuclideanDistanceTo(written->GetDetectorOrigin()), 1e-6) << what;
        EXPECT_LT((back->GetDetectorU() - written->GetDetectorU()).GetNorm(), 1e-9) << what;
        EXPECT_LT((back->GetDetectorV() - written->GetDetectorV()).GetNorm(), 1e-9) << what;
      }
    }
  }
  std::remove(path.c_str());
}

TEST(PatientPosition, TheCouchCorrectionUndoesThePose)
{
  // The worked example: a patient found 5 mm to his left (pose +5 mm along LPS x). Head first supine the couch moves
  // 5 mm towards the patient's right, which is -X_t: lateral -5; feet first supine -X_t is his left: lateral +5.
  const PatientPosition::PoseType left{ { 5, 0, 0, 0, 0, 0 } };
  const auto                      hfs = PatientPosition::CorrectionOf(left, Position::HFS, 0.0);
  EXPECT_NEAR(hfs.lateral, -5.0, 1e-12);
  EXPECT_NEAR(hfs.longitudinal, 0.0, 1e-12);
  EXPECT_NEAR(hfs.vertical, 0.0, 1e-12);
  EXPECT_FALSE(hfs.withinTolerance);
  EXPECT_EQ(hfs.Describe(),
            "lateral -5.0 mm (towards the patient's right), longitudinal 0.0 mm, vertical 0.0 mm; "
            "pitch 0.00 deg, roll 0.00 deg, yaw 0.00 deg; beyond tolerance (2 mm, 1 deg)");
  const auto ffs = PatientPosition::CorrectionOf(left, Position::FFS, 0.0);
  EXPECT_NEAR(ffs.lateral, 5.0, 1e-12);
  EXPECT_EQ(ffs.Describe().substr(0, 44), "lateral +5.0 mm (towards the patient's right");
  // Found 3 mm towards the head, HFS: the couch moves 3 mm towards the feet, out of the gantry (-Y_t).
  const auto head = PatientPosition::CorrectionOf({ { 0, 0, 3, 0, 0, 0 } }, Position::HFS, 0.0, 5.0, 1.0);
  EXPECT_NEAR(head.longitudinal, -3.0, 1e-12);
  EXPECT_TRUE(head.withinTolerance);

  // Any pose and position: the pose's motion G (ITK's Euler3DTransform about the isocenter) followed by the
  // correction, applied as a motion in table-top axes about the isocenter, is the identity.
  const auto   geometry = ProjectionGeometry::FromConventional(1000, 1400, 0, Iso(), { { 4, 4 } }, Spacing(1, 1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto & a : Anatomies())
  {
    for (int trial = 0; trial < 20; ++trial)
    {
      PatientPosition::PoseType pose;
      for (int k = 0; k < 6; ++k)
      {
        pose[k] = (k < 3 ? 10.0 : 8.0) * unit(rng);
      }
      const auto c = PatientPosition::CorrectionOf(pose, a.position, 15.0);
      EXPECT_EQ(c.position, a.position);
      EXPECT_EQ(c.couchDegrees, 15.0);
      // The correction's rotation R_z(yaw) R_y(roll) R_x(pitch) in table-top axes, built by an Euler3DTransform.
      auto q = itk::Euler3DTransform<double>::New();
      q->SetComputeZYX(true);
      q->SetRotation(c.pitch * itk::Math::pi / 180.0, c.roll * itk::Math::pi / 180.0, c.yaw * itk::Math::pi / 180.0);
      const auto m = PatientPosition::TableTopToPatient(a.position);
      const auto motion = geometry->MakePoseTransform(pose);
      for (const auto & p : { Iso(), Iso() + Vec(100, -50, 80), Iso() + Vec(-70, 30, -120) })
      {
        const auto moved = motion->TransformPoint(p);
        const auto local = PatientPosition::MatrixType(m.GetTranspose()) * (moved - Iso());
        const auto back = Iso() + m * (q->GetMatrix() * local + Vec(c.lateral, c.longitudinal, c.vertical));
        EXPECT_LT(back.EuclideanDistanceTo(p), 1e-9) << PatientPosition::ToName(a.position);
      }
    }
  }
  // Rotations alone: a yaw of the table top about Z_t; HFS Z_t is anterior (-y), so a pose rotated +2 degrees about
  // LPS y is corrected by a yaw of +2 degrees (about -y, undoing it).
  const auto yaw = PatientPosition::CorrectionOf({ { 0, 0, 0, 0, 2, 0 } }, Position::HFS, 0.0);
  EXPECT_NEAR(yaw.yaw, 2.0, 1e-12);
  EXPECT_NEAR(yaw.pitch, 0.0, 1e-12);
  EXPECT_NEAR(yaw.roll, 0.0, 1e-12);
  EXPECT_FALSE(yaw.withinTolerance);
}

TEST(PatientPosition, TolerancesOutOfBoundsAreRefusedWhereTheyEnter)
{
  for (const auto & bad : std::vector<std::pair<double, double>>{ { 0.0, 1.0 },
                                                                  { 2.0, -1.0 },
                                                                  { std::nan(""), 1.0 },
                                                                  { 2.0, std::numeric_limits<double>::infinity() },
                                                                  { 101.0, 1.0 } })
  {
    const std::string message =
      lfdrr_test::Refusal([&] { PatientPosition::VerifyTolerance(bad.first, bad.second, "--tolerance"); });
    EXPECT_EQ(message.find("--tolerance must be positive, at most 100 mm and 90 degrees"), 0u) << message;
    itk::RegistrationSettings settings;
    settings.couchToleranceMm = bad.first;
    settings.couchToleranceDegrees = bad.second;
    EXPECT_EQ(lfdrr_test::Refusal([&] { settings.Verify(); }).find("couchToleranceMm, couchToleranceDegrees must be "),
              0u);
  }
  EXPECT_NO_THROW(itk::RegistrationSettings{}.Verify()); // the defaults, 2 mm and 1 degree
  EXPECT_EQ(itk::RegistrationSettings{}.couchToleranceMm, 2.0);
  EXPECT_EQ(itk::RegistrationSettings{}.couchToleranceDegrees, 1.0);
}
