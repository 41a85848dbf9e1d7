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
// itk::PlastimatchProjector: its argument vector, and renders of CT files whose names a shell would have
// interpreted.
#include "itkPlastimatchProjector.h"
#include "itkImageFileWriter.h"
#include "lfdrrTestUtilities.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace lfdrr_test;
namespace fs = std::filesystem;

namespace
{
using itk::PlastimatchProjector;
using itk::ProjectionGeometry;

#define LFDRR_REQUIRE_PLASTIMATCH()                                                                                    \
  if (!PlastimatchProjector::IsAvailable())                                                                            \
  {                                                                                                                    \
    GTEST_SKIP() << "plastimatch is not installed";                                                                    \
  }

// 24 x 20 pixels of 8 x 6 mm at gantry `gantry` about the isocenter (10, -20, 30).
ProjectionGeometry::Pointer
Geometry(double gantry)
{
  ProjectionGeometry::PointType iso;
  iso[0] = 10;
  iso[1] = -20;
  iso[2] = 30;
  ProjectionGeometry::SpacingType spacing;
  spacing[0] = 8.0;
  spacing[1] = 6.0;
  return ProjectionGeometry::FromConventional(1000, 1500, gantry, iso, { { 24, 20 } }, spacing);
}

// 32^3 voxels of 4 mm centred on the isocenter: air, a water box and an off-centre bone box.
VolumeType::Pointer
SmallCT()
{
  VolumeType::SpacingType spacing(4.0);
  VolumeType::PointType   origin;
  origin[0] = 10 - 62;
  origin[1] = -20 - 62;
  origin[2] = 30 - 62;
  VolumeType::DirectionType direction;
  direction.SetIdentity();
  auto      ct = MakeVolume({ { 32, 32, 32 } }, spacing, origin, direction, -1000.0f);
  const int lo[3] = { 6, 8, 4 }, hi[3] = { 26, 24, 28 };
  FillBox(ct, lo, hi, 0.0f);
  const int boneLo[3] = { 16, 10, 6 }, boneHi[3] = { 22, 14, 14 };
  FillBox(ct, boneLo, boneHi, 1000.0f);
  return ct;
}

// The three numbers of a "x y z" argument.
std::vector<double>
Numbers(const std::string & text)
{
  std::istringstream  in(text);
  std::vector<double> v;
  for (double x; in >> x;)
  {
    v.push_back(x);
  }
  return v;
}

// The value following `option` in the argument vector.
std::string
ValueOf(const std::vector<std::string> & arguments, const std::string & option)
{
  const auto it = std::find(arguments.begin(), arguments.end(), option);
  return it == arguments.end() || it + 1 == arguments.end() ? std::string("<missing>") : *(it + 1);
}

// Names of the files whose name starts with "PWNED" in `folder`.
std::vector<std::string>
Pwned(const fs::path & folder)
{
  std::vector<std::string> found;
  std::error_code          error;
  for (const auto & entry : fs::directory_iterator(folder, error))
  {
    const std::string name = entry.path().filename().string();
    if (name.rfind("PWNED", 0) == 0)
    {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

// A fresh, empty folder under the test output folder.
fs::path
FreshFolder(const std::string & name)
{
  const fs::path folder = fs::absolute(fs::path(OutputDir()) / name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

double
MaxAbsDiff(const DRRType * a, const DRRType * b)
{
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  double       d = 0;
  for (size_t k = 0; k < n; ++k)
  {
    d = std::max(d, double(std::abs(a->GetBufferPointer()[k] - b->GetBufferPointer()[k])));
  }
  return d;
}
} // namespace

TEST(PlastimatchProjector, ArgumentsAreTheFormerCommandLine)
{
  auto                           g = Geometry(0);
  const std::string              ct = "some dir/q'$(touch PWNED)'q `id` \n.mha";
  const auto                     a = PlastimatchProjector::Arguments(ct, *g, { 0, 0, 0, 0, 0, 0 }, "/tmp/x y/pm_");
  const std::vector<std::string> expected = { "drr",
                                              "-i",
                                              "exact",
                                              "-t",
                                              "raw",
                                              "-r",
                                              "24 20",
                                              "-z",
                                              "192.000000 120.000000",
                                              "--sad",
                                              "1000.000000",
                                              "--sid",
                                              "1500.000000",
                                              "-o",
                                              "10.000000 -20.000000 30.000000",
                                              "--nrm",
                                              "0.000000000 -1.000000000 0.000000000",
                                              "--vup",
                                              "0.000000000 0.000000000 1.000000000",
                                              "-O",
                                              "/tmp/x y/pm_",
                                              ct };
  EXPECT_EQ(a, expected);
  EXPECT_EQ(std::count(a.begin(), a.end(), ct), 1);
}

TEST(PlastimatchProjector, ArgumentsMoveTheGeometryByTheInversePose)
{
  // The CT moved by (5, 0, 0) mm and 90 degrees about z (centred on the isocenter c): the inverse motion
  // p -> Rz(-90) (p - c - t) + c takes c to c + Rz(-90)(-5, 0, 0) = c + (0, 5, 0) and the normal (0, -1, 0)
  // to (-1, 0, 0); the up vector (0, 0, 1) stays.
  auto       g = Geometry(0);
  const auto a = PlastimatchProjector::Arguments("ct.mha", *g, { 5, 0, 0, 0, 0, 90 }, "pm_");
  ASSERT_EQ(a.size(), 22u);
  const double iso[3] = { 10, -15, 30 }, nrm[3] = { -1, 0, 0 }, up[3] = { 0, 0, 1 };
  const auto   o = Numbers(ValueOf(a, "-o")), n = Numbers(ValueOf(a, "--nrm")), v = Numbers(ValueOf(a, "--vup"));
  ASSERT_EQ(o.size(), 3u);
  ASSERT_EQ(n.size(), 3u);
  ASSERT_EQ(v.size(), 3u);
  for (int d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(o[d], iso[d], 1e-6) << d;
    EXPECT_NEAR(n[d], nrm[d], 1e-9) << d;
    EXPECT_NEAR(v[d], up[d], 1e-9) << d;
  }
  EXPECT_EQ(ValueOf(a, "--sad"), "1000.000000");
  EXPECT_EQ(ValueOf(a, "--sid"), "1500.000000");
  EXPECT_EQ(a.back(), "ct.mha");
}

TEST(PlastimatchProjector, ArgumentsNeverMakeTheCTAnOption)
{
  auto g = Geometry(30);
  for (const std::string ct : { "-ct.mha", "--help.mha", "-O PWNED.mha", "-" })
  {
    const auto a = PlastimatchProjector::Arguments(ct, *g, { 0, 0, 0, 0, 0, 0 }, "pm_");
    EXPECT_EQ(a.back(), "./" + ct);
  }
  for (const std::string ct : { "/data/-ct.mha", "dir/-ct.mha", "ct-.mha", "./-ct.mha" })
  {
    const auto a = PlastimatchProjector::Arguments(ct, *g, { 0, 0, 0, 0, 0, 0 }, "pm_");
    EXPECT_EQ(a.back(), ct);
  }
}

TEST(PlastimatchProjector, HostileFileNamesRenderLikeAnInnocentOne)
{
  LFDRR_REQUIRE_PLASTIMATCH();
  const fs::path                     folder = FreshFolder("PlastimatchProjectorHostile");
  const auto                         ct = SmallCT();
  const auto                         g = Geometry(30);
  const ProjectionGeometry::PoseType pose{ 3, -2, 4, 2, -3, 5 };
  const std::string                  work = PlastimatchProjector::MakeWorkFolder();

  const fs::path innocent = folder / "ct.mha";
  itk::WriteImage(ct, innocent.string());
  const auto reference = PlastimatchProjector::Render(innocent.string(), *g, pose, work);
  ASSERT_NE(reference, nullptr);
  const auto & size = reference->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(size[0], 24u);
  EXPECT_EQ(size[1], 20u);
  EXPECT_DOUBLE_EQ(reference->GetSpacing()[0], 8.0);
  EXPECT_DOUBLE_EQ(reference->GetSpacing()[1], 6.0);
  EXPECT_DOUBLE_EQ(reference->GetOrigin()[0], -0.5 * 23 * 8.0);
  const float * p = reference->GetBufferPointer();
  const double  peak = *std::max_element(p, p + size[0] * size[1]);
  ASSERT_GT(peak, 0.0) << "plastimatch rendered an empty DRR";

  const std::vector<std::string> names = {
    "q'$(touch PWNED)'q.mha",
    "b`touch PWNED_BACKTICK`b.mha",
    "x'; touch PWNED_SEMICOLON; '.mha",
    "with  spaces and $(touch PWNED_UNQUOTED).mha",
    "line\nbreak'\ntouch PWNED_NEWLINE\n'.mha",
    "-ct.mha",
    "--help.mha",
    "-O PWNED_DASH.mha",
  };
  for (const auto & name : names)
  {
    const fs::path file = folder / name;
    itk::WriteImage(ct, file.string());
    ASSERT_TRUE(fs::exists(file)) << name;
    // The absolute path, then the bare name from within the folder (a name starting with '-' as it is).
    const auto drr = PlastimatchProjector::Render(file.string(), *g, pose, work);
    ASSERT_NE(drr, nullptr) << file;
    EXPECT_LE(MaxAbsDiff(drr, reference), 1e-5 * peak) << file;
    const fs::path here = fs::current_path();
    fs::current_path(folder);
    const auto bare = PlastimatchProjector::Render(name, *g, pose, work);
    fs::current_path(here);
    ASSERT_NE(bare, nullptr) << name;
    EXPECT_LE(MaxAbsDiff(bare, reference), 1e-5 * peak) << name;
  }
  // A hostile work folder too (the output prefix).
  const fs::path hostileWork = folder / "-w '$(touch PWNED_WORK)' `touch PWNED_WORK2`";
  fs::create_directories(hostileWork);
  const auto drr = PlastimatchProjector::Render(innocent.string(), *g, pose, hostileWork.string());
  ASSERT_NE(drr, nullptr);
  EXPECT_LE(MaxAbsDiff(drr, reference), 1e-5 * peak);

  for (const fs::path & where : { folder, fs::current_path(), fs::path(work), hostileWork })
  {
    EXPECT_EQ(Pwned(where), std::vector<std::string>()) << where;
  }
  PlastimatchProjector::RemoveWorkFolder(work);
  fs::remove_all(folder);
}

TEST(PlastimatchProjector, MissingCTGivesNull)
{
  LFDRR_REQUIRE_PLASTIMATCH();
  const fs::path                     folder = FreshFolder("PlastimatchProjectorMissing");
  const auto                         g = Geometry(0);
  const ProjectionGeometry::PoseType identity{ 0, 0, 0, 0, 0, 0 };
  const auto                         work = PlastimatchProjector::MakeWorkFolder();
  // An earlier good render leaves pm_0000.raw behind: it must not pass for a failed one's (plastimatch exits 0
  // when it cannot read the CT).
  const fs::path good = folder / "ct.mha";
  itk::WriteImage(SmallCT(), good.string());
  ASSERT_NE(PlastimatchProjector::Render(good.string(), *g, identity, work), nullptr);
  EXPECT_TRUE(PlastimatchProjector::Render((folder / "missing.mha").string(), *g, identity, work) == nullptr);
  EXPECT_TRUE(PlastimatchProjector::Render("-missing.mha", *g, identity, work) == nullptr);
  EXPECT_TRUE(PlastimatchProjector::Render("", *g, identity, work) == nullptr);
  // Not a CT at all.
  const fs::path text = folder / "not a ct.mha";
  std::ofstream(text) << "hello\n";
  EXPECT_TRUE(PlastimatchProjector::Render(text.string(), *g, identity, work) == nullptr);
  // A work folder that cannot be made (a file is in the way; plastimatch makes missing folders itself).
  EXPECT_TRUE(PlastimatchProjector::Render(good.string(), *g, identity, (text / "sub").string()) == nullptr);
  // An empty detector.
  auto empty = Geometry(0);
  empty->SetDetectorSize({ { 0, 20 } });
  EXPECT_TRUE(PlastimatchProjector::Render(good.string(), *empty, identity, work) == nullptr);
  PlastimatchProjector::RemoveWorkFolder(work);
  fs::remove_all(folder);
}

TEST(PlastimatchProjector, NoProgramOnPathGivesNull)
{
  const char *      old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  const fs::path    empty = FreshFolder("PlastimatchProjectorEmptyPath");
  ::setenv("PATH", empty.string().c_str(), 1);
  const bool available = PlastimatchProjector::IsAvailable();
  const auto found = PlastimatchProjector::FindExecutable();
  const auto drr = PlastimatchProjector::Render("ct.mha", *Geometry(0), { 0, 0, 0, 0, 0, 0 }, empty.string());
  if (old)
  {
    ::setenv("PATH", saved.c_str(), 1);
  }
  else
  {
    ::unsetenv("PATH");
  }
  EXPECT_FALSE(available);
  EXPECT_EQ(found, "");
  EXPECT_TRUE(drr == nullptr);
  fs::remove_all(empty);
}

TEST(PlastimatchProjector, FindExecutableIsAFullPath)
{
  LFDRR_REQUIRE_PLASTIMATCH();
  const fs::path program = PlastimatchProjector::FindExecutable();
  EXPECT_TRUE(program.is_absolute()) << program;
  EXPECT_EQ(program.filename(), "plastimatch");
}

TEST(PlastimatchProjector, WorkFoldersArePrivateAndRemovable)
{
  const fs::path a = PlastimatchProjector::MakeWorkFolder();
  const fs::path b = PlastimatchProjector::MakeWorkFolder();
  EXPECT_NE(a, b);
  ASSERT_TRUE(fs::is_directory(a));
  ASSERT_TRUE(fs::is_directory(b));
  EXPECT_EQ(a.parent_path(), fs::temp_directory_path());
  EXPECT_EQ(fs::status(a).permissions() & fs::perms::all, fs::perms::owner_all);
  // Files and a subfolder in it.
  std::ofstream(a / "pm_0000.raw") << "data";
  fs::create_directories(a / "sub" / "deeper");
  std::ofstream(a / "sub" / "deeper" / "file") << "data";
  PlastimatchProjector::RemoveWorkFolder(a.string());
  PlastimatchProjector::RemoveWorkFolder(b.string());
  EXPECT_FALSE(fs::exists(a));
  EXPECT_FALSE(fs::exists(b));
  // Nothing to remove, or nothing named: no throw.
  EXPECT_NO_THROW(PlastimatchProjector::RemoveWorkFolder(a.string()));
  EXPECT_NO_THROW(PlastimatchProjector::RemoveWorkFolder(""));
}

TEST(PlastimatchProjector, UnusableTemporaryFolderThrowsOneLine)
{
  const char *      old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  const fs::path    missing = fs::absolute(fs::path(OutputDir()) / "PlastimatchProjectorNoSuchTmp");
  fs::remove_all(missing);
  ::setenv("TMPDIR", missing.string().c_str(), 1);
  std::string message;
  try
  {
    PlastimatchProjector::RemoveWorkFolder(PlastimatchProjector::MakeWorkFolder());
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  if (old)
  {
    ::setenv("TMPDIR", saved.c_str(), 1);
  }
  else
  {
    ::unsetenv("TMPDIR");
  }
  ASSERT_FALSE(message.empty());
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("temporary folder"), std::string::npos) << message;
  EXPECT_EQ(message.rfind(missing.string(), 0), 0u) << message; // names the folder
}
