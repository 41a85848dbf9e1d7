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
#include "lfdrrTestUtilities.h"

#include <fstream>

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
