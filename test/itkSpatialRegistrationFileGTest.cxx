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
// DICOM Spatial Registrations (SpatialRegistrationFile) against what the module did not write: the pose's motion
// written out here from docs/CONVENTIONS.md §2 (R = Rz Ry Rx about the isocenter), dciodvfy (dicom3tools) on every
// file written, and files damaged with GDCM. (The DICOM chest CT's frame, study and series: the command-line and
// Python tests.)
#include "itkAtomicFileWriter.h"
#include "itkDICOMFileCheck.h"
#include "itkRTImageFile.h"
#include "itkSpatialRegistrationFile.h"
#include "lfdrrTestUtilities.h"

#include "itksys/Process.h"

#include "gdcmItem.h"
#include "gdcmReader.h"
#include "gdcmSequenceOfItems.h"
#include "gdcmWriter.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

using namespace lfdrr_test;

namespace
{
using itk::SpatialRegistrationFile;
using PoseType = SpatialRegistrationFile::PoseType;
using Identity = SpatialRegistrationFile::Identity;
using Instance = SpatialRegistrationFile::Instance;

constexpr double Pi = 3.14159265358979323846;

PointType
Isocenter()
{
  PointType c;
  c[0] = 12.5;
  c[1] = -40.25;
  c[2] = 101.0;
  return c;
}

// The oracle of docs/CONVENTIONS.md §2: p' = R (p - c) + c + t, R = Rz(rz) Ry(ry) Rx(rx), written out.
PointType
Move(const PoseType & v, const PointType & c, const PointType & p)
{
  const double x = v[3] * Pi / 180, y = v[4] * Pi / 180, z = v[5] * Pi / 180;
  const double rx[3][3] = { { 1, 0, 0 }, { 0, std::cos(x), -std::sin(x) }, { 0, std::sin(x), std::cos(x) } };
  const double ry[3][3] = { { std::cos(y), 0, std::sin(y) }, { 0, 1, 0 }, { -std::sin(y), 0, std::cos(y) } };
  const double rz[3][3] = { { std::cos(z), -std::sin(z), 0 }, { std::sin(z), std::cos(z), 0 }, { 0, 0, 1 } };
  double       r[3][3] = {};
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      for (int k = 0; k < 3; ++k)
      {
        for (int l = 0; l < 3; ++l)
        {
          r[i][j] += rz[i][k] * ry[k][l] * rx[l][j];
        }
      }
    }
  }
  PointType q;
  for (int i = 0; i < 3; ++i)
  {
    q[i] = c[i] + v[i];
    for (int j = 0; j < 3; ++j)
    {
      q[i] += r[i][j] * (p[j] - c[j]);
    }
  }
  return q;
}

PointType
Apply(const SpatialRegistrationFile::MatrixType & m, const PointType & p)
{
  PointType q;
  for (int i = 0; i < 3; ++i)
  {
    q[i] = m[i][3];
    for (int j = 0; j < 3; ++j)
    {
      q[i] += m[i][j] * p[j];
    }
  }
  return q;
}

const std::vector<PoseType> &
Poses()
{
  static const std::vector<PoseType> poses = {
    { { 0, 0, 0, 0, 0, 0 } },           { { 1.5, -2, 3.25, 0, 0, 0 } },      { { 0, 0, 0, 4, 0, 0 } },
    { { 0, 0, 0, 0, -3.5, 0 } },        { { 0, 0, 0, 0, 0, 2.5 } },          { { 2, -1.5, 1, 1.5, -1, 2 } },
    { { -14, 18, -9.5, 12, -15, 14 } }, { { 40, -30, 25, 170, -80, -175 } },
  };
  return poses;
}

// Runs the program of argument vector `argv` (no shell); its exit status and stdout and stderr together.
struct Output
{
  int         status{ -1 };
  std::string text;
};
Output
RunProgram(const std::vector<std::string> & argv)
{
  std::vector<const char *> args;
  for (const auto & a : argv)
  {
    args.push_back(a.c_str());
  }
  args.push_back(nullptr);
  Output                                                    out;
  std::unique_ptr<itksysProcess, void (*)(itksysProcess *)> process(itksysProcess_New(), itksysProcess_Delete);
  if (!process || !itksysProcess_SetCommand(process.get(), args.data()))
  {
    return out;
  }
  itksysProcess_SetOption(process.get(), itksysProcess_Option_MergeOutput, 1);
  itksysProcess_Execute(process.get());
  char * data = nullptr;
  int    length = 0;
  while (itksysProcess_WaitForData(process.get(), &data, &length, nullptr) > 0)
  {
    out.text.append(data, length);
  }
  itksysProcess_WaitForExit(process.get(), nullptr);
  if (itksysProcess_GetState(process.get()) == itksysProcess_State_Exited)
  {
    out.status = itksysProcess_GetExitValue(process.get());
  }
  return out;
}

// dciodvfy's report on the file: it names the IOD and reports no error.
void
ExpectValidREG(const std::string & path)
{
  const Output check = RunProgram({ "dciodvfy", path });
  ASSERT_NE(check.status, -1) << "dciodvfy did not run (dicom3tools installed?)";
  EXPECT_NE(check.text.find("SpatialRegistration"), std::string::npos) << check.text;
  EXPECT_EQ(check.text.find("Error"), std::string::npos) << check.text;
}

std::string
Fresh(const std::string & name)
{
  const std::string path = OutputDir() + "/spatialregistration_" + name;
  std::remove(path.c_str());
  return path;
}

bool
Exists(const std::string & path)
{
  std::ifstream in(path);
  return in.good();
}

Identity
DICOMCT()
{
  Identity ct;
  ct.patientName = "Chest^Phantom";
  ct.patientID = "LFDRR-REG-1";
  ct.patientBirthDate = "19700101";
  ct.patientSex = "O";
  ct.studyInstanceUID = "1.2.826.0.1.3680043.9.7433.1.1";
  ct.studyDate = "20250102";
  ct.studyTime = "101500";
  ct.studyID = "S7";
  ct.accessionNumber = "A42";
  ct.frameOfReferenceUID = "1.2.826.0.1.3680043.9.7433.1.2";
  return ct;
}

// A REG of `pose` with the CT above, two RT Images of the treatment room's frame (another study) and three CT slices.
std::string
WriteExample(const std::string & name, const PoseType & pose)
{
  const Identity ct = DICOMCT();
  Identity       room;
  room.studyInstanceUID = "1.2.826.0.1.3680043.9.7433.2.1";
  room.frameOfReferenceUID = "1.2.826.0.1.3680043.9.7433.2.2";
  std::vector<Instance> slices, images;
  for (int k = 0; k < 3; ++k)
  {
    slices.push_back({ ct.studyInstanceUID,
                       "1.2.826.0.1.3680043.9.7433.1.3",
                       "1.2.840.10008.5.1.4.1.1.2",
                       "1.2.826.0.1.3680043.9.7433.1.4." + std::to_string(k + 1) });
  }
  for (int k = 0; k < 2; ++k)
  {
    images.push_back({ room.studyInstanceUID,
                       "1.2.826.0.1.3680043.9.7433.2.3",
                       "1.2.840.10008.5.1.4.1.1.481.1",
                       "1.2.826.0.1.3680043.9.7433.2.4." + std::to_string(k + 1) });
  }
  const std::string path = Fresh(name);
  const std::string frame =
    SpatialRegistrationFile::Write(path, pose, Isocenter(), ct, { room, room }, slices, images, "a test");
  EXPECT_EQ(frame, room.frameOfReferenceUID);
  return path;
}

// Rewrites the REG at `from` to `to` with `edit` applied to its data set.
void
EditREG(const std::string & from, const std::string & to, const std::function<void(gdcm::DataSet &)> & edit)
{
  itk::DICOMFileCheck::QuietGDCM quiet; // GDCM's warnings of the damage made on purpose
  gdcm::Reader                   reader;
  reader.SetFileName(from.c_str());
  ASSERT_TRUE(reader.Read());
  edit(reader.GetFile().GetDataSet());
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(to.c_str());
  ASSERT_TRUE(writer.Write());
}

// The first Matrix Sequence item of Registration Sequence item `k` (1-based), edited in place.
void
EditMatrixItem(gdcm::DataSet & ds, unsigned int k, const std::function<void(gdcm::DataSet &)> & edit)
{
  auto registrations = ds.GetDataElement(gdcm::Tag(0x0070, 0x0308)).GetValueAsSQ();
  auto matrixRegistrations =
    registrations->GetItem(k).GetNestedDataSet().GetDataElement(gdcm::Tag(0x0070, 0x0309)).GetValueAsSQ();
  auto matrices =
    matrixRegistrations->GetItem(1).GetNestedDataSet().GetDataElement(gdcm::Tag(0x0070, 0x030A)).GetValueAsSQ();
  edit(matrices->GetItem(1).GetNestedDataSet());
}

void
SetText(gdcm::DataSet & ds, uint16_t group, uint16_t element, const gdcm::VR & vr, std::string value)
{
  if (value.size() % 2)
  {
    value += vr == gdcm::VR::UI ? '\0' : ' ';
  }
  gdcm::DataElement e(gdcm::Tag(group, element));
  e.SetVR(vr);
  e.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(e);
}

std::string
Matrix(const std::array<double, 16> & m)
{
  std::string s;
  for (double v : m)
  {
    char text[32];
    std::snprintf(text, sizeof(text), "%.10g", v);
    s += (s.empty() ? "" : "\\") + std::string(text);
  }
  return s;
}
} // namespace

TEST(SpatialRegistrationFile, TheMatrixTakesWhereTheAnatomyWasFoundBackToWherePlanned)
{
  const PointType c = Isocenter();
  for (const auto & pose : Poses())
  {
    const auto m = SpatialRegistrationFile::MatrixOfPose(pose, c);
    for (int k = 0; k < 8; ++k)
    {
      PointType p;
      p[0] = c[0] + (k & 1 ? 120.0 : -95.0);
      p[1] = c[1] + (k & 2 ? 80.0 : -60.0);
      p[2] = c[2] + (k & 4 ? 150.0 : -130.0);
      const PointType found = Move(pose, c, p);
      EXPECT_LT((Apply(m, found) - p).GetNorm(), 1e-9) << "pose " << pose[0] << " ... " << pose[5];
    }
    EXPECT_EQ(m[3][0], 0.0);
    EXPECT_EQ(m[3][1], 0.0);
    EXPECT_EQ(m[3][2], 0.0);
    EXPECT_EQ(m[3][3], 1.0);
    // And back: the same pose, all six numbers.
    const auto back = SpatialRegistrationFile::PoseOfMatrix(m, c, "test");
    for (int a = 0; a < 6; ++a)
    {
      EXPECT_NEAR(back[a], pose[a], 1e-9) << "axis " << a;
    }
  }
  // At ry = 90 degrees only rz - rx is known: the pose found moves every point as the one written.
  const PoseType gimbal{ { 3, -4, 5, 20, 90, 35 } };
  const auto     m = SpatialRegistrationFile::MatrixOfPose(gimbal, c);
  const auto     back = SpatialRegistrationFile::PoseOfMatrix(m, c, "test");
  PointType      p;
  p[0] = 60;
  p[1] = -20;
  p[2] = 170;
  EXPECT_LT((Move(back, c, p) - Move(gimbal, c, p)).GetNorm(), 1e-6);
}

TEST(SpatialRegistrationFile, AWrittenREGPassesDciodvfyAndReadsBackFramesMatrixAndPose)
{
  const PoseType    pose{ { 2, -1.5, 1, 1.5, -1, 2 } };
  const std::string path = WriteExample("example.dcm", pose);
  ExpectValidREG(path);
  const auto reg = SpatialRegistrationFile::Read(path);
  const auto ct = DICOMCT();
  EXPECT_EQ(reg.frameOfReferenceUID, ct.frameOfReferenceUID);
  EXPECT_EQ(reg.studyInstanceUID, ct.studyInstanceUID);
  EXPECT_EQ(reg.patientID, ct.patientID);
  EXPECT_EQ(reg.contentDescription, "a test");
  ASSERT_EQ(reg.registrations.size(), 2u);
  EXPECT_EQ(reg.registrations[0].frameOfReferenceUID, ct.frameOfReferenceUID);
  EXPECT_EQ(reg.registrations[0].matrixType, "RIGID");
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      EXPECT_EQ(reg.registrations[0].matrix[r][c], r == c ? 1.0 : 0.0);
    }
  }
  EXPECT_EQ(reg.Moving().frameOfReferenceUID, "1.2.826.0.1.3680043.9.7433.2.2");
  EXPECT_EQ(reg.Moving().matrixType, "RIGID");
  EXPECT_EQ(reg.registrations[0].images,
            (std::vector<std::string>{ "1.2.826.0.1.3680043.9.7433.1.4.1",
                                       "1.2.826.0.1.3680043.9.7433.1.4.2",
                                       "1.2.826.0.1.3680043.9.7433.1.4.3" }));
  EXPECT_EQ(reg.Moving().images,
            (std::vector<std::string>{ "1.2.826.0.1.3680043.9.7433.2.4.1", "1.2.826.0.1.3680043.9.7433.2.4.2" }));
  // Within the 16 characters of a DS: a pose back to 1e-6 (stated), in fact to about 1e-10.
  const auto back = reg.Pose(Isocenter());
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_NEAR(back[a], pose[a], 1e-6) << "axis " << a;
  }
  std::set<std::string> named;
  for (const auto & i : reg.instances)
  {
    named.insert(i.studyInstanceUID + " " + i.seriesInstanceUID + " " + i.sopClassUID + " " + i.sopInstanceUID);
  }
  EXPECT_EQ(named.size(), 5u);
  EXPECT_EQ(named.count("1.2.826.0.1.3680043.9.7433.1.1 1.2.826.0.1.3680043.9.7433.1.3 1.2.840.10008.5.1.4.1.1.2 "
                        "1.2.826.0.1.3680043.9.7433.1.4.3"),
            1u);
  EXPECT_EQ(named.count("1.2.826.0.1.3680043.9.7433.2.1 1.2.826.0.1.3680043.9.7433.2.3 1.2.840.10008.5.1.4.1.1.481.1 "
                        "1.2.826.0.1.3680043.9.7433.2.4.2"),
            1u);
  // Every pose of the list, through the file.
  for (const auto & p : Poses())
  {
    const auto again = SpatialRegistrationFile::Read(WriteExample("each.dcm", p)).Pose(Isocenter());
    for (int a = 0; a < 6; ++a)
    {
      EXPECT_NEAR(again[a], p[a], 1e-6) << "axis " << a;
    }
  }
}

TEST(SpatialRegistrationFile, ANewFrameIsMadeAndNamedWhereTheRadiographsShareTheCTsOrNameNone)
{
  const PoseType pose{ { 1, 2, 3, 1, 2, 3 } };
  const Identity ct = DICOMCT();
  for (const bool share : { true, false })
  {
    Identity view;
    if (share)
    {
      view.frameOfReferenceUID = ct.frameOfReferenceUID; // a DRR of the CT written as an RT Image
    }
    const std::string path = Fresh("new_frame.dcm");
    const std::string frame = SpatialRegistrationFile::Write(path, pose, Isocenter(), ct, { view }, {}, {});
    EXPECT_EQ(frame.rfind("2.25.", 0), 0u) << frame;
    EXPECT_LE(frame.size(), 64u);
    EXPECT_NE(frame, ct.frameOfReferenceUID);
    ExpectValidREG(path);
    const auto reg = SpatialRegistrationFile::Read(path);
    EXPECT_EQ(reg.Moving().frameOfReferenceUID, frame);
    EXPECT_NE(reg.contentDescription.find(frame), std::string::npos) << reg.contentDescription;
  }
  // A CT that is not DICOM: a new study and a new frame for the REG, the radiographs' one again new.
  const std::string path = Fresh("no_dicom.dcm");
  const std::string frame = SpatialRegistrationFile::Write(path, pose, Isocenter(), Identity{}, { Identity{} }, {}, {});
  ExpectValidREG(path);
  const auto reg = SpatialRegistrationFile::Read(path);
  EXPECT_FALSE(reg.frameOfReferenceUID.empty());
  EXPECT_FALSE(reg.studyInstanceUID.empty());
  EXPECT_NE(reg.frameOfReferenceUID, frame);
  EXPECT_EQ(reg.registrations[0].frameOfReferenceUID, reg.frameOfReferenceUID);
  EXPECT_EQ(reg.Moving().frameOfReferenceUID, frame);
}

TEST(SpatialRegistrationFile, BadOutputsAreRefusedInOneLineAndNothingIsWritten)
{
  const PoseType pose{ { 1, 2, 3, 1, 2, 3 } };
  const Identity ct = DICOMCT();
  auto           write = [&](const std::string &           path,
                   const std::vector<Identity> & views,
                   const PoseType &              p,
                   const std::string &           description) {
    return Refusal([&]() { SpatialRegistrationFile::Write(path, p, Isocenter(), ct, views, {}, {}, description); });
  };
  const std::string missing = OutputDir() + "/spatialregistration_no_such_folder/reg.dcm";
  EXPECT_NE(write(missing, {}, pose, "").find("spatialregistration_no_such_folder' does not exist"), std::string::npos);
  const std::string json = Fresh("reg.json");
  EXPECT_NE(write(json, {}, pose, "").find("must end in one of .dcm"), std::string::npos);
  EXPECT_FALSE(Exists(json));
  Identity a, b;
  a.frameOfReferenceUID = "1.2.3.4";
  b.frameOfReferenceUID = "1.2.3.5";
  const std::string two = Fresh("two_frames.dcm");
  const std::string frames = write(two, { a, Identity{}, b }, pose, "");
  EXPECT_NE(frames.find("view 3's Frame of Reference UID (0020,0052) 1.2.3.5 is not view 1's 1.2.3.4"),
            std::string::npos)
    << frames;
  EXPECT_NE(write(two, {}, pose, std::string(65, 'x')).find("at most 64 characters"), std::string::npos);
  PoseType bad = pose;
  bad[4] = std::nan("");
  EXPECT_NE(write(two, {}, bad, "").find("not finite"), std::string::npos);
  EXPECT_FALSE(Exists(two));
  for (const auto & message : { frames })
  {
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(SpatialRegistrationFile, WrittenInATransactionThatIsNotCommittedLeavesNoFile)
{
  const std::string path = Fresh("transaction.dcm");
  {
    itk::AtomicFileWriter::Transaction outputs;
    SpatialRegistrationFile::Write(path, { { 1, 0, 0, 0, 0, 0 } }, Isocenter(), DICOMCT(), {}, {}, {});
    EXPECT_FALSE(Exists(path));
    EXPECT_EQ(outputs.GetPendingFiles(), std::vector<std::string>{ path });
  }
  EXPECT_FALSE(Exists(path));
  EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
  {
    itk::AtomicFileWriter::Transaction outputs;
    SpatialRegistrationFile::Write(path, { { 1, 0, 0, 0, 0, 0 } }, Isocenter(), DICOMCT(), {}, {}, {});
    outputs.Commit();
  }
  EXPECT_NEAR(SpatialRegistrationFile::Read(path).Pose(Isocenter())[0], 1.0, 1e-9);
}

TEST(SpatialRegistrationFile, FilesThatAreNoUsableREGAreRefusedInOneLineNamingTheFileAndTheTag)
{
  const std::string good = WriteExample("good.dcm", { { 1, 2, 3, 1, 2, 3 } });
  struct Case
  {
    std::string                          name;
    std::function<void(gdcm::DataSet &)> edit;
    std::string                          problem;
    bool                                 pose; // refused by Pose(), not by Read()
  };
  const std::vector<Case> cases = {
    { "no_sequence.dcm",
      [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x0070, 0x0308)); },
      "Registration Sequence (0070,0308) is missing or empty",
      false },
    { "no_frame.dcm",
      [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x0020, 0x0052)); },
      "Frame of Reference UID (0020,0052) is missing",
      false },
    { "fifteen.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) {
          SetText(m, 0x3006, 0x00C6, gdcm::VR::DS, "1\\0\\0\\0\\0\\1\\0\\0\\0\\0\\1\\0\\0\\0\\0");
        });
      },
      "item 2 of the Registration Sequence (0070,0308): Frame of Reference Transformation Matrix (3006,00c6) holds 15 "
      "values, not 16",
      false },
    { "letters.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) {
          SetText(m, 0x3006, 0x00C6, gdcm::VR::DS, "1\\0\\0\\0\\0\\1\\0\\0\\0\\0\\1\\x\\0\\0\\0\\1");
        });
      },
      "Frame of Reference Transformation Matrix (3006,00c6) holds 'x', not a number",
      false },
    { "type.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) { SetText(m, 0x0070, 0x030C, gdcm::VR::CS, "WARPED"); });
      },
      "Frame of Reference Transformation Matrix Type (0070,030c) is 'WARPED'",
      false },
    { "scaled.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) {
          SetText(m, 0x3006, 0x00C6, gdcm::VR::DS, Matrix({ 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1 }));
          SetText(m, 0x0070, 0x030C, gdcm::VR::CS, "RIGID_SCALE");
        });
      },
      "Frame of Reference Transformation Matrix (3006,00c6) is not rigid: its 3 x 3 part is not a rotation",
      true },
    { "mirrored.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) {
          SetText(m, 0x3006, 0x00C6, gdcm::VR::DS, Matrix({ -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 }));
        });
      },
      "is not rigid: its 3 x 3 part is not a rotation (off orthonormal by 0, determinant -1)",
      true },
    { "projective.dcm",
      [](gdcm::DataSet & ds) {
        EditMatrixItem(ds, 2, [](gdcm::DataSet & m) {
          SetText(m, 0x3006, 0x00C6, gdcm::VR::DS, Matrix({ 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, 0, 1 }));
        });
      },
      "is not rigid: its last row is not (0, 0, 0, 1)",
      true },
    { "one_frame.dcm",
      [](gdcm::DataSet & ds) {
        // Both items name the REG's own frame: none is the radiographs'.
        auto              items = ds.GetDataElement(gdcm::Tag(0x0070, 0x0308)).GetValueAsSQ();
        SetText(items->GetItem(2).GetNestedDataSet(), 0x0020, 0x0052, gdcm::VR::UI, DICOMCT().frameOfReferenceUID);
      },
      "Registration Sequence (0070,0308) holds 0 items of another Frame of Reference than the REG's own",
      true },
    { "broken_uid.dcm",
      [](gdcm::DataSet & ds) {
        // The REG's own frame with a line break and a NUL in it (found by the fuzzer): quoted, the message stays
        // one line.
        auto              items = ds.GetDataElement(gdcm::Tag(0x0070, 0x0308)).GetValueAsSQ();
        const std::string broken = std::string("1.2\n3") + '\0' + "4";
        SetText(ds, 0x0020, 0x0052, gdcm::VR::UI, broken);
        SetText(items->GetItem(1).GetNestedDataSet(), 0x0020, 0x0052, gdcm::VR::UI, broken);
        SetText(items->GetItem(2).GetNestedDataSet(), 0x0020, 0x0052, gdcm::VR::UI, broken);
      },
      "holds 0 items of another Frame of Reference than the REG's own (1.2\\n3\\x004)",
      true },
    { "other_class.dcm",
      [](gdcm::DataSet & ds) { SetText(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.66.3"); },
      "SOP Class UID (0008,0016) is '1.2.840.10008.5.1.4.1.1.66.3', not Spatial Registration Storage",
      false },
  };
  for (const auto & c : cases)
  {
    const std::string path = Fresh(c.name);
    EditREG(good, path, c.edit);
    const std::string message = Refusal([&]() {
      const auto reg = SpatialRegistrationFile::Read(path);
      EXPECT_TRUE(c.pose) << c.name << " was read";
      reg.Pose(Isocenter());
    });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << c.name << ": " << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << c.name << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  // Not a REG at all: a text file, a missing one, an RT Image, a file cut in its sequences.
  const std::string text = Fresh("text.dcm");
  std::ofstream(text) << "not DICOM\n";
  EXPECT_EQ(Refusal([&]() { SpatialRegistrationFile::Read(text); }), text + ": not a DICOM file");
  EXPECT_NE(Refusal([&]() { SpatialRegistrationFile::Read(Fresh("absent.dcm")); }).find("absent.dcm: no such"),
            std::string::npos);
  auto geometry = itk::ProjectionGeometry::FromConventional(
    1000, 1500, 0, Isocenter(), { { 8, 6 } }, itk::ProjectionGeometry::SpacingType(2.0));
  auto drr = DRRType::New();
  drr->SetRegions(DRRType::RegionType(DRRType::SizeType{ { 8, 6 } }));
  drr->Allocate();
  drr->FillBuffer(1.0f);
  const std::string rtImage = Fresh("rtimage.dcm");
  {
    itk::DICOMFileCheck::QuietGDCM quiet; // GDCM's ImageWriter asks for a Photometric Interpretation it then sets
    itk::RTImageFile::Write(drr, *geometry, rtImage, DICOMCT());
  }
  EXPECT_NE(Refusal([&]() {
              SpatialRegistrationFile::Read(rtImage);
            }).find("SOP Class UID (0008,0016) is '1.2.840.10008.5.1.4.1.1.481.1'"),
            std::string::npos);
  std::ifstream           in(good, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string       cut = Fresh("cut.dcm");
  std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 3));
  const std::string message = Refusal([&]() { SpatialRegistrationFile::Read(cut); });
  EXPECT_EQ(message.rfind(cut + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  // The CT's frame, checked: the REG's own against another.
  const auto reg = SpatialRegistrationFile::Read(good);
  EXPECT_EQ(Refusal([&]() { reg.VerifyRegisteredFrame(DICOMCT().frameOfReferenceUID, "the CT"); }), "");
  EXPECT_EQ(Refusal([&]() { reg.VerifyRegisteredFrame("", "the CT"); }), "");
  EXPECT_EQ(Refusal([&]() { reg.VerifyRegisteredFrame("1.2.3", "the CT"); }),
            good + ": the REG registers to the Frame of Reference (0020,0052) " + DICOMCT().frameOfReferenceUID +
              ", not the CT's 1.2.3");
}

TEST(SpatialRegistrationFile, AREGCutAnywhereIsRefusedInOneLineAndTheProcessGoesOn)
{
  // GDCM asserts on some cut files and so ends the process: DICOMFileCheck must refuse every cut before it reads.
  const std::string       good = WriteExample("whole.dcm", { { 1, 2, 3, 1, 2, 3 } });
  std::ifstream           in(good, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string       cut = Fresh("cut_at.dcm");
  unsigned int            refused = 0;
  for (std::size_t length = 0; length < bytes.size(); length += length < 400 ? 1 : 7)
  {
    std::ofstream(cut, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(length));
    const std::string message = Refusal([&]() { SpatialRegistrationFile::Read(cut).Pose(Isocenter()); });
    EXPECT_EQ(message.rfind(cut + ": ", 0), 0u) << length << " bytes: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    refused += !message.empty();
  }
  EXPECT_GT(refused, 400u);
}

TEST(DICOMFileCheck, AFileEndingWithItsFileMetaInformationIsRefusedBeforeGDCMAsserts)
{
  // A REG cut right after its File Meta Information: GDCM's reader asserts on it (gdcmFileMetaInformation.cxx:375),
  // ending the process; in a CT's series folder it ended lfdrr drr --ct FOLDER so (exit 134).
  const std::string       good = WriteExample("meta_source.dcm", { { 1, 2, 3, 1, 2, 3 } });
  std::ifstream           in(good, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t       metaEnd =
    144 + (static_cast<unsigned char>(bytes[140]) | (static_cast<unsigned char>(bytes[141]) << 8));
  const std::string folder = OutputDir() + "/spatialregistration_meta_folder";
  std::filesystem::remove_all(folder);
  ASSERT_TRUE(std::filesystem::create_directory(folder));
  const std::string cut = folder + "/meta_only.dcm";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(metaEnd));
  const std::string expected = cut + ": the data set is empty: the file ends at byte " + std::to_string(metaEnd) +
                               " with its File Meta Information (cut?)";
  EXPECT_EQ(Refusal([&]() { itk::DICOMFileCheck::Check(cut, false); }), expected);
  EXPECT_EQ(Refusal([&]() { SpatialRegistrationFile::Read(cut); }), expected);
  EXPECT_EQ(Refusal([&]() { itk::RTImageFile::ReadIdentity(cut); }), expected);
  EXPECT_EQ(Refusal([&]() { itk::RTImageFile::ReadIdentity(folder); }), expected);
  EXPECT_EQ(Refusal([&]() { SpatialRegistrationFile::ReadInstances(folder); }), expected);
}
