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
// lfdrr register --reg-out (a DICOM Spatial Registration), --init-from and --drr-out X.dcm: the files dciodvfy
// (dicom3tools) accepts, the pose back from the REG, the next registration started at it, the frames and study of the
// DICOM chest CT as GDCM reads them from a slice, and the refusals before any work.
#include "lfdrrCommandLineTest.h"

#include "itkSpatialRegistrationFile.h"

#include "itksys/Process.h"

#include "gdcmReader.h"

#include <memory>
#include <nlohmann/json.hpp>

using namespace lfdrr_test;

namespace
{
// Runs the program of argument vector `argv` (no shell): its stdout and stderr together, or "" if it did not run.
std::string
RunProgram(const std::vector<std::string> & argv)
{
  std::vector<const char *> args;
  for (const auto & a : argv)
  {
    args.push_back(a.c_str());
  }
  args.push_back(nullptr);
  std::string                                               text;
  std::unique_ptr<itksysProcess, void (*)(itksysProcess *)> process(itksysProcess_New(), itksysProcess_Delete);
  if (!process || !itksysProcess_SetCommand(process.get(), args.data()))
  {
    return text;
  }
  itksysProcess_SetOption(process.get(), itksysProcess_Option_MergeOutput, 1);
  itksysProcess_Execute(process.get());
  char * data = nullptr;
  int    length = 0;
  while (itksysProcess_WaitForData(process.get(), &data, &length, nullptr) > 0)
  {
    text.append(data, length);
  }
  itksysProcess_WaitForExit(process.get(), nullptr);
  return text;
}

// What GDCM reads of the element (group, element) of the file's data set, padding removed.
std::string
TagOf(const std::string & path, uint16_t group, uint16_t element)
{
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read() || !reader.GetFile().GetDataSet().FindDataElement(gdcm::Tag(group, element)))
  {
    return "(missing)";
  }
  const auto * bytes = reader.GetFile().GetDataSet().GetDataElement(gdcm::Tag(group, element)).GetByteValue();
  std::string  s = bytes ? std::string(bytes->GetPointer(), bytes->GetLength()) : "";
  while (!s.empty() && (s.back() == '\0' || s.back() == ' '))
  {
    s.pop_back();
  }
  return s;
}

class SpatialRegistrationCLI : public CommandLine
{
protected:
  // Two views (AP and lateral) of `ct` at `pose`, with their geometries (a view alone leaves its depth weak).
  void
  MakeViews(const std::string & ct, const std::string & pose) const
  {
    for (const char * g : { "0", "90" })
    {
      const std::string n = g;
      ASSERT_EQ(
        Run("geometry --gantry " + n + " --detector 40x32 --spacing 8 --ct " + ct + " -o g" + n + ".json").status, 0);
      ASSERT_EQ(Run("drr --ct " + ct + " --geometry g" + n + ".json --pose " + pose + " -o x" + n + ".mha").status, 0);
    }
  }
  static constexpr const char * Views = "--xray x0.mha --geometry g0.json --xray x90.mha --geometry g90.json";

  void
  ExpectValid(const std::string & file, const char * iod) const
  {
    const std::string report = RunProgram({ "dciodvfy", dir + "/" + file });
    EXPECT_NE(report.find(iod), std::string::npos) << report;
    EXPECT_EQ(report.find("Error"), std::string::npos) << file << ": " << report;
  }

  nlohmann::json
  Result(const std::string & file) const
  {
    return nlohmann::json::parse(ReadText(dir + "/" + file));
  }

  itk::ProjectionGeometry::PointType
  Isocenter() const
  {
    return itk::ProjectionGeometry::Read(dir + "/g0.json")->GetIsocenter();
  }
};
} // namespace

TEST_F(SpatialRegistrationCLI, RegisterWritesAREGOfThePoseAndInitFromStartsThere)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  MakeViews("ct.mha", "2,-1.5,1,1,-2,1.5");
  auto r = Run(std::string("register --ct ct.mha ") + Views +
               " -o r.json --reg-out reg.dcm --drr-out d0.dcm --drr-out d90.mha");
  ASSERT_EQ(r.status, 0) << r.err;
  ExpectValid("reg.dcm", "SpatialRegistration");
  ExpectValid("d0.dcm", "RTImage");
  EXPECT_TRUE(Exists(dir + "/d90.mha"));
  const auto result = Result("r.json");
  const auto reg = itk::SpatialRegistrationFile::Read(dir + "/reg.dcm");
  const auto pose = reg.Pose(Isocenter());
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(pose[k], result["pose"][k].get<double>(), 1e-6) << "axis " << k;
  }
  // The phantom is no DICOM: the REG's frame and study are new, the radiographs' frame new and named.
  EXPECT_NE(reg.contentDescription.find(reg.Moving().frameOfReferenceUID), std::string::npos);
  EXPECT_NE(reg.Moving().frameOfReferenceUID, reg.frameOfReferenceUID);

  // The next registration starts at the REG's pose, exactly.
  r = Run(std::string("register --ct ct.mha ") + Views + " -o again.json --init-from reg.dcm --max-iterations 1");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto again = Result("again.json");
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(again["initial_pose"][k].get<double>(), result["pose"][k].get<double>(), 1e-6) << "axis " << k;
  }
}

TEST_F(SpatialRegistrationCLI, BadREGOptionsAreRefusedBeforeTheRegistrationRuns)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  MakeViews("ct.mha", "2,-1.5,1,1,-2,1.5");
  ASSERT_EQ(Run(std::string("register --ct ct.mha ") + Views + " -o r.json --reg-out reg.dcm --drr-out d.dcm " +
                "--drr-out d90.dcm")
              .status,
            0);
  const std::string base = std::string("register --ct ct.mha ") + Views + " -o out.json ";
  ExpectRefused(base + "--reg-out no/such/folder/reg.dcm", "--reg-out", "the folder 'no/such/folder' does not exist");
  ExpectRefused(base + "--reg-out reg.json", "--reg-out", "'reg.json' must end in one of .dcm");
  ExpectRefused(base + "--reg-out out.dcm --drr-out no/d.dcm --drr-out d2.mha", "--drr-out", "does not exist");
  ExpectRefused(base + "--init 0,0,0,0,0,0 --init-from reg.dcm", "--init", "excludes --init-from");
  ExpectRefused(base + "--init-from reg.dcm --range 1,1,1,1,1,1", "--init-from", "lies outside the range +/-1");
  ExpectRefused(base + "--init-from d.dcm",
                "--init-from: d.dcm",
                "SOP Class UID (0008,0016) is '1.2.840.10008.5.1.4.1.1.481.1', not Spatial Registration Storage");
  ExpectRefused(base + "--init-from x0.mha", "--init-from: x0.mha", "not a DICOM file");
  ExpectRefused(base + "--init-from none.dcm", "--init-from: none.dcm", "no such DICOM file");
}

TEST_F(SpatialRegistrationCLI, ADICOMCTGivesTheREGAndTheRTImagesItsFrameAndStudy)
{
  const std::string chest = DataDir() + "/chest_ct_dicom";
  if (!Exists(chest + "/00-slice000.dcm"))
  {
    if (UnderCI())
    {
      FAIL() << "no test CT series at " << chest << " (set LFDRR_DATA_DIR)";
    }
    GTEST_SKIP() << "no test CT series at " << chest;
  }
  // 16 slices of the series (a 32 mm slab of the chest) keep the test short; their frame, study and patient are the
  // series'.
  ASSERT_TRUE(std::filesystem::create_directory(dir + "/chest"));
  for (int k = 60; k < 76; ++k)
  {
    const std::string name = "00-slice0" + std::to_string(k) + ".dcm";
    ASSERT_TRUE(std::filesystem::copy_file(chest + "/" + name, dir + "/chest/" + name)) << name;
  }
  const std::string slice = chest + "/00-slice000.dcm";
  MakeViews("chest", "1.5,-2,1,-1,1.5,2");
  auto r = Run(std::string("register --ct chest ") + Views +
               " -o r.json --reg-out reg.dcm --drr-out d0.dcm --drr-out d90.dcm");
  ASSERT_EQ(r.status, 0) << r.err;
  ExpectValid("reg.dcm", "SpatialRegistration");
  ExpectValid("d0.dcm", "RTImage");
  const std::string frame = TagOf(slice, 0x0020, 0x0052);
  const std::string study = TagOf(slice, 0x0020, 0x000D);
  ASSERT_GT(frame.size(), 8u);
  for (const char * file : { "reg.dcm", "d0.dcm", "d90.dcm" })
  {
    EXPECT_EQ(TagOf(dir + "/" + file, 0x0020, 0x0052), frame) << file;
    EXPECT_EQ(TagOf(dir + "/" + file, 0x0020, 0x000D), study) << file;
    EXPECT_EQ(TagOf(dir + "/" + file, 0x0010, 0x0010), TagOf(slice, 0x0010, 0x0010)) << file;
  }
  const auto reg = itk::SpatialRegistrationFile::Read(dir + "/reg.dcm");
  EXPECT_EQ(reg.registrations[0].frameOfReferenceUID, frame);
  EXPECT_EQ(reg.registrations[0].images.size(), 16u); // the CT's slices
  const auto pose = reg.Pose(Isocenter());
  const auto result = Result("r.json");
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(pose[k], result["pose"][k].get<double>(), 1e-6) << "axis " << k;
  }
  // The DICOM RT Images registered as radiographs: the REG names them in the radiographs' frame, new since they
  // say the CT's, and --init-from starts at the pose again.
  r = Run("register --ct chest --xray d0.dcm --xray d90.dcm -o r2.json --reg-out reg2.dcm --init-from reg.dcm");
  ASSERT_EQ(r.status, 0) << r.err;
  ExpectValid("reg2.dcm", "SpatialRegistration");
  const auto second = itk::SpatialRegistrationFile::Read(dir + "/reg2.dcm");
  EXPECT_EQ(
    second.Moving().images,
    (std::vector<std::string>{ TagOf(dir + "/d0.dcm", 0x0008, 0x0018), TagOf(dir + "/d90.dcm", 0x0008, 0x0018) }));
  EXPECT_NE(second.Moving().frameOfReferenceUID, frame);
  const auto started = Result("r2.json");
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(started["initial_pose"][k].get<double>(), pose[k], 1e-6) << "axis " << k;
  }
  // A REG of another CT's frame does not start a registration of this one.
  itk::RTImageFile::Identity other;
  other.frameOfReferenceUID = "1.2.826.0.1.3680043.9.7433.9.9";
  itk::SpatialRegistrationFile::Write(dir + "/phantom.dcm", pose, Isocenter(), other, {}, {}, {});
  ExpectRefused(std::string("register --ct chest ") + Views + " -o out.json --init-from phantom.dcm",
                "--init-from: phantom.dcm",
                "the REG registers to the Frame of Reference (0020,0052) ");
}
