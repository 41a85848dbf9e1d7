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
// The lfdrr command line as a user meets it: every subcommand's help, the normal runs, and bad input, each
// checked for a non-zero exit, a one-line message naming the file or option and the problem, and no output
// file (nor a temporary one) left behind.
#include "lfdrrCommandLineTest.h"
#include "lfdrrDetectorSimulator.h"

#include <algorithm>
#include <fstream>

#include <sstream>
#include "itkImageFileReader.h"
#include <nlohmann/json.hpp>
#include "itkImageFileWriter.h"
#include "itkCTRegion.h"
#include "itkPatientPosition.h"
#include "itkRadiographReader.h"
#include "itkPlastimatchProjector.h"

#include <climits>
#include <filesystem>
#include <cmath>
#include <map>

namespace
{
using lfdrr_test::CommandLine;
using lfdrr_test::Exists;
using lfdrr_test::Listing;
using lfdrr_test::ReadText;

const char * kHeader3D = "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 1 1\n";
} // namespace

TEST_F(CommandLine, EverySubcommandDescribesItsOptions)
{
  const std::map<std::string, std::vector<std::string>> options = {
    { "phantom", { "--size", "--fov", "--output" } },
    { "geometry",
      { "--sad",
        "--sid",
        "--gantry",
        "--detector",
        "--spacing",
        "--patient-position",
        "--couch",
        "--isocenter",
        "--ct",
        "--output" } },
    { "drr", { "--ct", "--slab", "--geometry", "--pose", "--threads", "--serial", "--raw", "--repeat", "--output" } },
    { "register",
      { "--xray",
        "--geometry",
        "--ct",
        "--slab",
        "--corrections",
        "--metric",
        "--init",
        "--range",
        "--tolerance",
        "--threads",
        "--output",
        "--drr-out",
        "--overlay" } },
    { "evaluate",
      { "--ct",
        "--geometry",
        "--slab",
        "--poses",
        "--seed",
        "--range",
        "--noise",
        "--metrics",
        "--methods",
        "--corrections",
        "--plastimatch",
        "--output",
        "--csv" } },
    { "similarity", { "--ct", "--geometry", "--range", "--slabs", "--steps", "--threads", "--output" } },
    { "slab",
      { "--ct",
        "--geometry",
        "--range",
        "--focal-size",
        "--image-size",
        "--virtual-plane",
        "--threads",
        "--dry-run",
        "--output" } },
  };
  for (const auto & [name, opts] : options)
  {
    const auto r = Run(name + " --help");
    EXPECT_EQ(r.status, 0) << name;
    for (const auto & o : opts)
    {
      EXPECT_NE(r.out.find(o), std::string::npos) << name << " --help lacks " << o;
    }
  }
  const auto r = Run("");
  EXPECT_NE(r.status, 0);
}

TEST_F(CommandLine, PhantomGeometryAndDRR)
{
  MakePhantomAndGeometry();
  const auto json = ReadText(dir + "/g.json");
  for (const char * key :
       { "\"source\"", "\"detector\"", "\"origin\"", "\"u\"", "\"v\"", "\"spacing\"", "\"size\"", "\"isocenter\"" })
  {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  auto r = Run("drr --ct ct.mha --geometry g.json -o ap.mha --repeat 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("median render time: "), std::string::npos) << r.out;
  EXPECT_TRUE(Exists(dir + "/ap.mha"));
  r = Run("drr --ct ct.mha --geometry g.json --pose 1,2,3,4,5,6 --serial -o ap.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("serial"), std::string::npos);
  r = Run("drr --ct ct.mha --geometry g.json --threads 3 --raw -o raw.nrrd");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Run("drr --ct ct.mha --geometry g.json -o ap.tif").status, 0);
  EXPECT_EQ(Run("drr --ct ct.mha --geometry g.json -o ap.nii.gz").status, 0);
  EXPECT_EQ(
    Run("geometry --sad 800 --sid 1200 --gantry 90 --detector 16x16 --spacing 2,3 --isocenter 1,2,3 -o l.json").status,
    0);
  // Only the requested files: no temporaries.
  EXPECT_EQ(
    Listing(dir),
    (std::set<std::string>{ "ct.mha", "g.json", "ap.mha", "ap.png", "raw.nrrd", "ap.tif", "ap.nii.gz", "l.json" }));
}

TEST_F(CommandLine, BadCTFilesAreRefused)
{
  MakePhantomAndGeometry();
  const std::string drr = "drr --geometry g.json -o out.mha --ct ";
  ExpectRefused(drr + "missing.mha", "missing.mha", "no such file");
  {
    std::ofstream(dir + "/empty.mha");
  }
  ExpectRefused(drr + "empty.mha", "empty.mha", "empty");
  {
    std::ofstream(dir + "/text.mha") << "this is not an image\n";
  }
  ExpectRefused(drr + "text.mha", "text.mha", "not an image");
  {
    std::ofstream(dir + "/garbage.xyz") << "garbage\n";
  }
  ExpectRefused(drr + "garbage.xyz", "garbage.xyz", "not an image");
  ASSERT_TRUE(std::filesystem::create_directories(dir + "/nodicom"));
  ExpectRefused(drr + "nodicom", "nodicom", "no DICOM series");
  WriteMHA("flat.mha", "ObjectType = Image\nNDims = 2\nDimSize = 4 4\nElementSpacing = 1 1\n", std::vector<float>(16));
  ExpectRefused(drr + "flat.mha", "flat.mha", "3-D CT is needed");
  std::vector<float> nan(64, 0.0f);
  nan[10] = std::nanf("");
  nan[20] = INFINITY;
  WriteMHA("nan.mha", kHeader3D, nan);
  ExpectRefused(drr + "nan.mha", "nan.mha", "2 voxels are NaN or infinite");
  WriteMHA(
    "zero.mha", "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 0 1\n", std::vector<float>(64));
  ExpectRefused(drr + "zero.mha", "zero.mha", "spacing");
  WriteMHA("skew.mha", std::string(kHeader3D) + "TransformMatrix = 1 0 0 0.5 1 0 0 0 1\n", std::vector<float>(64));
  ExpectRefused(drr + "skew.mha", "skew.mha", "not orthonormal");
  WriteMHA("truncated.mha", kHeader3D, std::vector<float>(20));
  ExpectRefused(drr + "truncated.mha", "truncated.mha", "truncated");
  WriteMHA("vector.mha", std::string(kHeader3D) + "ElementNumberOfChannels = 3\n", std::vector<float>(192));
  ExpectRefused(drr + "vector.mha", "vector.mha", "unsupported pixel type");
}

TEST_F(CommandLine, BadGeometryIsRefused)
{
  MakePhantomAndGeometry();
  const std::string drr = "drr --ct ct.mha -o out.mha --geometry ";
  ExpectRefused(drr + "missing.json", "missing.json", "cannot open");
  {
    std::ofstream(dir + "/syntax.json") << "{ \"source\": [0, 0, ";
  }
  ExpectRefused(drr + "syntax.json", "syntax.json", "invalid JSON");
  std::string json = ReadText(dir + "/g.json");
  std::string noIso = json;
  noIso.replace(noIso.find("\"isocenter\""), 11, "\"isocentre\"");
  std::ofstream(dir + "/nokey.json") << noIso;
  ExpectRefused(drr + "nokey.json", "nokey.json", "'isocenter' is missing");
  // The detector behind the source, and zero pixel spacing, written by hand.
  const std::string bad = "{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-10,-1500,10],"
                          "\"u\":[1,0,0],\"v\":[0,0,-1],\"spacing\":[1,1],\"size\":[21,21]}}";
  std::ofstream(dir + "/behind.json") << bad;
  ExpectRefused(drr + "behind.json", "behind.json", "behind the source");
  std::string zero = bad;
  zero.replace(zero.find("-1500"), 5, "500");
  zero.replace(zero.find("\"spacing\":[1,1]"), 15, "\"spacing\":[0,1]");
  std::ofstream(dir + "/zero.json") << zero;
  ExpectRefused(drr + "zero.json", "zero.json", "spacing must be positive");
  // Source inside the CT: SAD 50 mm puts it within the phantom's 400 mm cube.
  ASSERT_EQ(
    Run("geometry --sad 50 --sid 1500 --gantry 0 --detector 8x8 --spacing 1 --isocenter 0,0,0 -o in.json").status, 0);
  ExpectRefused(drr + "in.json", "source", "inside the CT");
  // A pose can put the source inside the CT too.
  ASSERT_EQ(
    Run("geometry --sad 230 --sid 1500 --gantry 0 --detector 8x8 --spacing 1 --isocenter 0,0,0 -o near.json").status,
    0);
  ExpectRefused("drr --ct ct.mha -o out.mha --geometry near.json --pose 0,-40,0,0,0,0", "source", "inside the CT");
}

TEST_F(CommandLine, BadOptionsAreRefused)
{
  MakePhantomAndGeometry();
  const std::string drr = "drr --ct ct.mha --geometry g.json ";
  ExpectRefused(drr + "--pose 1,2,3 -o out.mha", "--pose", "expected 6");
  ExpectRefused(drr + "--pose 1,2,3,a,5,6 -o out.mha", "--pose", "not a list of finite numbers");
  ExpectRefused(drr + "--pose 1,2,3,nan,5,6 -o out.mha", "--pose", "finite");
  ExpectRefused(drr + "--threads 0 -o out.mha", "--threads", "from 1 to 1024");
  ExpectRefused(drr + "--threads -3 -o out.mha", "--threads", "from 1 to 1024");
  ExpectRefused(drr + "--threads 100000 -o out.mha", "--threads", "from 1 to 1024");
  ExpectRefused(drr + "-o out.bmp", "--output", "must end in one of");
  ExpectRefused(drr + "-o nofolder/out.mha", "--output", "does not exist");
  ExpectRefused(drr + "--repeat 0 -o out.mha", "--repeat", "");
  ExpectRefused("drr --geometry g.json -o out.mha", "--ct", "required");
  const std::string geom = "geometry --sad 1000 --sid 1500 --isocenter 0,0,0 ";
  ExpectRefused(geom + "--detector 1000000x1000000 -o x.json", "--detector", "from 1 to");
  ExpectRefused(geom + "--detector 0x10 -o x.json", "--detector", "from 1 to");
  ExpectRefused(geom + "--detector 10 -o x.json", "--detector", "NUxNV");
  ExpectRefused(geom + "--spacing 0 -o x.json", "--spacing", "positive");
  ExpectRefused(geom + "--spacing -1,2 -o x.json", "--spacing", "positive");
  ExpectRefused("geometry --sad 1000 --sid 900 --isocenter 0,0,0 -o x.json", "SID", "larger than SAD");
  ExpectRefused("geometry --sad 1000 --sid 1500 -o x.json", "--isocenter", "required");
  ExpectRefused("geometry --sad 1000 --sid 1500 --isocenter 0,0 -o x.json", "--isocenter", "expected 3");
  ExpectRefused("phantom --size 4 -o p.mha", "--size", "");
  ExpectRefused("phantom -o p.png", "--output", "must end in one of");
}

TEST_F(CommandLine, SlabAndLightFieldDRR)
{
  MakePhantomAndGeometry();
  auto r = Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 40x30 --dry-run -o s.nrrd");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("focal plane"), std::string::npos);
  EXPECT_NE(r.out.find("virtual image plane"), std::string::npos);
  EXPECT_NE(r.out.find("MiB"), std::string::npos);
  EXPECT_FALSE(Exists(dir + "/s.nrrd")) << "--dry-run computes nothing";
  r = Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 40x30 --range 4,4,4,4,4,4 -o s.nrrd");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(Exists(dir + "/s.nrrd"));
  r = Run("drr --slab s.nrrd --geometry g.json --pose 1,-2,3,2,-3,1 --repeat 3 -o lf.mha");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("median render time: "), std::string::npos);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(Run("drr --slab s.nrrd --geometry g.json --serial -o lf.png").status, 0);
  EXPECT_EQ(Listing(dir), (std::set<std::string>{ "ct.mha", "g.json", "s.nrrd", "lf.mha", "lf.png" }));
}

TEST_F(CommandLine, BadSlabUseIsRefused)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(
    Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 20x20 --range 4,4,4,4,4,4 -o s.nrrd").status,
    0);
  ExpectRefused(
    "drr --slab s.nrrd --geometry g.json --pose 0,0,0,0,0,4.5 -o x.mha", "--pose", "outside the light slab");
  ASSERT_EQ(Run("geometry --sad 900 --sid 1500 --detector 32x24 --spacing 8 --ct ct.mha -o other.json").status, 0);
  ExpectRefused("drr --slab s.nrrd --geometry other.json -o x.mha", "s.nrrd", "another geometry");
  ExpectRefused("drr --slab missing.nrrd --geometry g.json -o x.mha", "missing.nrrd", "no such");
  ExpectRefused("drr --slab ct.mha --geometry g.json -o x.mha", "ct.mha", "not a light slab");
  ExpectRefused("drr --slab s.nrrd --ct ct.mha --geometry g.json -o x.mha", "--ct", "excludes");
  ExpectRefused("slab --ct ct.mha --geometry g.json --focal-size 1x4 -o t.nrrd", "--focal-size", "at least 2");
  ExpectRefused("slab --ct ct.mha --geometry g.json --range 1,2,3 -o t.nrrd", "--range", "expected 6");
  ExpectRefused(
    "slab --ct ct.mha --geometry g.json --range 1,2,3,4,5,-1 -o t.nrrd", "--range", "above 0 and at most 90");
  ExpectRefused("slab --ct ct.mha --geometry g.json --focal-size 4096x4096 --image-size 4096x4096 -o t.nrrd",
                "light slab needs",
                "MiB are available");
  ExpectRefused("slab --ct ct.mha --geometry g.json -o t.mha", "--output", "must end in one of");
  ExpectRefused("slab --ct ct.mha --geometry g.json --threads 0 -o t.nrrd", "--threads", "from 1 to 1024");
}

// No silent wrong answer: a patient 8 mm off registered within +/-5 mm lands at the range's bound; the result is
// written with status at-range-limit, stderr says which axis and what to do, and the exit status is 3.
TEST_F(CommandLine, RegisterAtTheRangeLimitSaysSo)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json --pose 0,0,8,0,0,0 -o far.mha").status, 0);
  auto r = Run("register --xray far.mha --geometry g.json --ct ct.mha --metric cc -o far.json");
  EXPECT_EQ(r.status, 3) << r.err;
  const auto json = ReadText(dir + "/far.json");
  EXPECT_NE(json.find("\"status\": \"at-range-limit\""), std::string::npos) << json;
  EXPECT_NE(r.err.find("lfdrr register: at-range-limit: tz = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("widen --range"), std::string::npos) << r.err;
  // Within the range the answer is not at the limit, but one view sees the depth (ty) through magnification
  // only: weak, exit 4, said on stderr and in the file, which is written.
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json --pose 0,0,2,0,0,0 -o near.mha").status, 0);
  r = Run("register --xray near.mha --geometry g.json --ct ct.mha --metric cc -o near.json");
  EXPECT_EQ(r.status, 4) << r.err;
  const auto near = ReadText(dir + "/near.json");
  EXPECT_NE(near.find("\"status\": \"weak\""), std::string::npos) << near;
  EXPECT_NE(near.find("ty is weakly constrained"), std::string::npos) << near;
  EXPECT_EQ(near.find("tx is weakly"), std::string::npos) << near;
  EXPECT_NE(r.err.find("lfdrr register: weak: ty is weakly constrained"), std::string::npos) << r.err;
}

TEST_F(CommandLine, RegisterARadiograph)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 64x48 -o s.nrrd").status, 0);
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json --pose 2,-1,1.5,1,-2,2 -o pr.mha").status, 0);
  auto r = Run("register --xray pr.mha --geometry g.json --slab s.nrrd --true-pose 2,-1,1.5,1,-2,2 -o result.json "
               "--drr-out final.png --overlay overlay.png");
  ASSERT_EQ(r.status, 4) << r.err; // one view: its depth is weak, and the answer written all the same
  EXPECT_NE(r.out.find("iteration 1: cost"), std::string::npos) << "a progress line per Powell iteration";
  const auto json = ReadText(dir + "/result.json");
  for (const char * key : { "\"pose\"",
                            "\"metric\"",
                            "\"method\"",
                            "\"cost\"",
                            "\"evaluations\"",
                            "\"iterations\"",
                            "\"seconds\"",
                            "\"xi_percent\"",
                            "\"error_per_axis\"",
                            "\"isocenter_error_mm\"",
                            "\"status\"" })
  {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_TRUE(Exists(dir + "/final.png"));
  EXPECT_TRUE(Exists(dir + "/overlay.png"));
  r = Run("register --xray pr.mha --geometry g.json --ct ct.mha --metric cc -o rc.json");
  ASSERT_EQ(r.status, 4) << r.err;
  EXPECT_NE(ReadText(dir + "/rc.json").find("ray cast"), std::string::npos);
  // With the slab and the CT: the light field, corrected by the ray caster.
  r = Run("register --xray pr.mha --geometry g.json --slab s.nrrd --ct ct.mha --true-pose 2,-1,1.5,1,-2,2 "
          "-o corrected.json");
  ASSERT_EQ(r.status, 4) << r.err;
  const auto corrected = ReadText(dir + "/corrected.json");
  EXPECT_NE(corrected.find("\"mtre_mm\""), std::string::npos) << "with the CT: the mTRE over its target points";
  EXPECT_NE(corrected.find("\"method\": \"light field + RC correction\""), std::string::npos) << corrected;
  EXPECT_NE(corrected.find("\"correction_rounds\": "), std::string::npos) << corrected;
  EXPECT_EQ(corrected.find("\"correction_rounds\": 0"), std::string::npos) << corrected;
}

TEST_F(CommandLine, BadRegistrationInputIsRefused)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 32x32 -o s.nrrd").status, 0);
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0);
  ASSERT_EQ(Run("geometry --sad 1000 --sid 1500 --detector 16x16 --spacing 8 --ct ct.mha -o small.json").status, 0);
  ASSERT_EQ(Run("drr --ct ct.mha --geometry small.json -o small.mha").status, 0);
  const std::string reg = "register --geometry g.json --slab s.nrrd -o out.json ";
  ExpectRefused(reg + "--xray small.mha", "small.mha", "16x16 pixels but the geometry's detector is 32x24");
  ExpectRefused(reg + "--xray ct.mha", "ct.mha", "must be 2-D");
  ExpectRefused(reg + "--xray missing.png", "missing.png", "no such radiograph");
  ExpectRefused(reg + "--xray pr.mha --init 0,0,0,0,0,7", "--init", "outside");
  ExpectRefused(reg + "--xray pr.mha --range 6,5,5,5,5,5", "--range", "exceeds the light slab");
  ExpectRefused(reg + "--xray pr.mha --metric ssd", "--metric", "");
  ExpectRefused(reg + "--xray pr.mha --restarts -1", "--restarts", "");
  ExpectRefused(reg + "--xray pr.mha --restarts 11", "--restarts", "");
  ExpectRefused(reg + "--xray pr.mha --restarts nan", "--restarts", "");
  ExpectRefused("register --xray pr.mha --geometry g.json -o out.json", "--ct or --slab", "required");
  ExpectRefused("register --xray pr.mha --geometry g.json --ct missing.mha -o out.json", "missing.mha", "no such");
}

TEST_F(CommandLine, EvaluateWritesTheTable)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 64x48 -o s.nrrd").status, 0);
  const auto r = Run("evaluate --ct ct.mha --geometry g.json --slab s.nrrd --poses 2 --methods lf,lfc,rc --metrics mi "
                     "--plastimatch off --noise 0.01 -o table.md --csv table.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto md = ReadText(dir + "/table.md");
  EXPECT_NE(md.find("| lfdrr | one | MI | light field | 4 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| lfdrr | one | MI | ray cast | 4 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| lfdrr | one | MI | light field + RC correction | 4 |"), std::string::npos) << md;
  const auto csv = ReadText(dir + "/table.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 12) << csv;
  ExpectRefused("evaluate --ct ct.mha --geometry g.json --slab s.nrrd --metrics mi,ssd -o t.md", "--metrics", "ssd");
  ExpectRefused("evaluate --ct ct.mha --geometry g.json --slab s.nrrd --poses 0 -o t.md", "--poses", "");
}

// The capture range protocol: starts at known initial mTRE around the true poses, bins, capture range, plot data.
TEST_F(CommandLine, EvaluateCaptureRange)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(
    Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 32x24 --spacing 8 --ct ct.mha -o g90.json").status, 0);
  const std::string range = "--range 10,10,10,8,8,8 ";
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json " + range + "--focal-size 8x8 --image-size 64x48 -o s.nrrd").status,
            0);
  ASSERT_EQ(
    Run("slab --ct ct.mha --geometry g90.json " + range + "--focal-size 8x8 --image-size 64x48 -o s90.nrrd").status, 0);
  const auto r =
    Run("evaluate --ct ct.mha --geometry g.json --geometry g90.json --slab s.nrrd --slab s90.nrrd " + range +
        "--poses 2 --starts 6 --start-mtre 0:6 --methods lf --metrics mi --plastimatch off -o cr.md --csv "
        "cr.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto md = ReadText(dir + "/cr.md");
  EXPECT_NE(md.find("## Capture range (van de Kraats et al. 2005): 6 starts, initial mTRE 0 to 6 mm, around 2 true "
                    "poses"),
            std::string::npos)
    << md;
  EXPECT_NE(md.find("### lfdrr, joint, MI, light field"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0–2 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 4–6 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Capture range (≥ 95 % per bin):"), std::string::npos) << md;
  // Two views jointly and each alone, six starts each; every row carries its initial mTRE, spread over 0-6 mm.
  const auto         csv = ReadText(dir + "/cr.csv");
  std::size_t        rows = 0;
  std::istringstream lines(csv);
  std::string        line;
  std::getline(lines, line);
  EXPECT_NE(line.find(",initial_mtre_mm"), std::string::npos) << line;
  std::vector<double> initial;
  while (std::getline(lines, line))
  {
    ++rows;
    initial.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  }
  EXPECT_EQ(rows, 3u * 6u) << csv;
  EXPECT_NEAR(*std::min_element(initial.begin(), initial.end()), 0.5, 0.5);
  EXPECT_NEAR(*std::max_element(initial.begin(), initial.end()), 5.5, 0.5);
}

// DRRs in bulk: one stack, slice k bit for bit the DRR of pose k alone, whatever the thread count.
TEST_F(CommandLine, DRRBatch)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 64x48 -o s.nrrd").status, 0);
  const std::vector<std::string> poses{ "0,0,0,0,0,0", "1.5,-2,0.5,2,-1,3", "-3,1,2,-1.5,4,-2" };
  {
    std::ofstream csv(dir + "/poses.csv");
    csv << "tx,ty,tz,rx,ry,rz\n";
    for (const auto & p : poses)
    {
      csv << p << "\n\n";
    }
  }
  using StackType = itk::Image<float, 3>;
  using ImageType = itk::Image<float, 2>;
  for (const std::string source : { "--slab s.nrrd", "--ct ct.mha" })
  {
    auto r = Run("drr " + source + " --geometry g.json --poses poses.csv --threads 2 -o stack.nrrd");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("rendered 3 DRRs in "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(" DRRs/s); written to stack.nrrd"), std::string::npos) << r.out;
    ASSERT_EQ(Run("drr " + source + " --geometry g.json --poses poses.csv --threads 1 -o stack1.mha").status, 0);
    const auto stack = itk::ReadImage<StackType>(dir + "/stack.nrrd");
    const auto one = itk::ReadImage<StackType>(dir + "/stack1.mha");
    const auto size = stack->GetLargestPossibleRegion().GetSize();
    ASSERT_EQ(size[0], 32u);
    ASSERT_EQ(size[1], 24u);
    ASSERT_EQ(size[2], 3u);
    const std::size_t pixels = size[0] * size[1];
    EXPECT_TRUE(std::equal(stack->GetBufferPointer(), stack->GetBufferPointer() + 3 * pixels, one->GetBufferPointer()));
    for (std::size_t k = 0; k < poses.size(); ++k)
    {
      ASSERT_EQ(Run("drr " + source + " --geometry g.json --pose " + poses[k] + " -o single.mha").status, 0);
      const auto single = itk::ReadImage<ImageType>(dir + "/single.mha");
      EXPECT_TRUE(std::equal(
        single->GetBufferPointer(), single->GetBufferPointer() + pixels, stack->GetBufferPointer() + k * pixels))
        << source << ", pose " << k;
    }
  }
  {
    std::ofstream(dir + "/bad.csv") << "1,2,3,4,5,6\n1,2,x,4,5,6\n";
    std::ofstream(dir + "/far.csv") << "0,0,0,0,0,0\n0,0,0,0,0,9\n";
    std::ofstream(dir + "/none.csv") << "tx,ty,tz,rx,ry,rz\n";
  }
  const std::string lf = "drr --slab s.nrrd --geometry g.json ";
  ExpectRefused(lf + "--poses missing.csv -o st.mha", "missing.csv", "cannot read the poses");
  ExpectRefused(lf + "--poses bad.csv -o st.mha", "bad.csv", "line 2: expected six numbers");
  ExpectRefused(lf + "--poses none.csv -o st.mha", "none.csv", "no pose in the file");
  ExpectRefused(lf + "--poses far.csv -o st.mha", "pose 2", "range");
  ExpectRefused(lf + "--poses poses.csv -o st.png", "--output", "");
  ExpectRefused(lf + "--poses poses.csv --pose 1,0,0,0,0,0 -o st.mha", "--poses", "not both");
}

// Several views in one call: each output bit for bit the view rendered alone, from the CT (one weights computation)
// and from one slab per view, single poses and batches; the pairing and the shared isocenter are checked.
TEST_F(CommandLine, DRRSeveralViews)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(
    Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 24x16 --spacing 8 --ct ct.mha -o lat.json").status, 0);
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 64x48 -o s.nrrd").status, 0);
  ASSERT_EQ(Run("slab --ct ct.mha --geometry lat.json --focal-size 8x8 --image-size 48x32 -o l.nrrd").status, 0);
  std::ofstream(dir + "/poses.csv") << "0,0,0,0,0,0\n1.5,-2,0.5,2,-1,3\n";
  using ImageType = itk::Image<float, 2>;
  using StackType = itk::Image<float, 3>;
  auto same = [this](const std::string & a, const std::string & b, auto image) {
    using T = typename decltype(image)::ObjectType;
    const auto x = itk::ReadImage<T>(dir + "/" + a);
    const auto y = itk::ReadImage<T>(dir + "/" + b);
    const auto n = x->GetLargestPossibleRegion().GetNumberOfPixels();
    return x->GetLargestPossibleRegion() == y->GetLargestPossibleRegion() &&
           std::equal(x->GetBufferPointer(), x->GetBufferPointer() + n, y->GetBufferPointer());
  };
  const std::string pose = " --pose 1,-2,0.5,1.5,-1,2";
  for (const std::string source : { "--ct ct.mha", "--slab s.nrrd --slab l.nrrd" })
  {
    auto r = Run("drr " + source + " --geometry g.json --geometry lat.json" + pose + " -o ap.mha -o lat.mha");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("written to ap.mha"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("written to lat.mha"), std::string::npos) << r.out;
    const std::string one = source == "--ct ct.mha" ? "--ct ct.mha" : "--slab s.nrrd";
    const std::string other = source == "--ct ct.mha" ? "--ct ct.mha" : "--slab l.nrrd";
    ASSERT_EQ(Run("drr " + one + " --geometry g.json" + pose + " -o ap1.mha").status, 0);
    ASSERT_EQ(Run("drr " + other + " --geometry lat.json" + pose + " -o lat1.mha").status, 0);
    EXPECT_TRUE(same("ap.mha", "ap1.mha", ImageType::Pointer())) << source;
    EXPECT_TRUE(same("lat.mha", "lat1.mha", ImageType::Pointer())) << source;
    r = Run("drr " + source + " --geometry g.json --geometry lat.json --poses poses.csv -o aps.mha -o lats.mha");
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_EQ(Run("drr " + one + " --geometry g.json --poses poses.csv -o aps1.mha").status, 0);
    ASSERT_EQ(Run("drr " + other + " --geometry lat.json --poses poses.csv -o lats1.mha").status, 0);
    EXPECT_TRUE(same("aps.mha", "aps1.mha", StackType::Pointer())) << source;
    EXPECT_TRUE(same("lats.mha", "lats1.mha", StackType::Pointer())) << source;
  }
  ASSERT_EQ(
    Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 24x16 --spacing 8 --isocenter 0,5,0 -o off.json").status,
    0);
  const std::string two = "drr --ct ct.mha --geometry g.json --geometry lat.json ";
  ExpectRefused(two + "-o a.mha", "--output", "given 1 times for 2 --geometry");
  ExpectRefused(two + "-o a.mha -o a.mha", "--output", "give each view its own file");
  ExpectRefused("drr --slab s.nrrd --geometry g.json --geometry lat.json -o a.mha -o b.mha",
                "--slab",
                "given 1 times for 2 --geometry");
  ExpectRefused("drr --ct ct.mha --geometry g.json --geometry off.json -o a.mha -o b.mha",
                "--geometry",
                "isocenters of views 1 and 2 differ");
  ExpectRefused("drr --ct ct.mha --geometry g.json --geometry g.json -o a.mha -o b.mha", "--geometry", "same geometry");
}

// A patient 12 mm and 8 degrees off: the same --range for the slab and the registration is all it takes (the slab's
// focal samples and the image pyramid follow from it).
TEST_F(CommandLine, RegisterFromFarAway)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  const std::string pose = "12,-6,5,8,-4,6";
  const std::string range = " --range 20,20,20,15,15,15";
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(Run("geometry --gantry " + n + " --detector 96x96 --spacing 3 --ct ct.mha -o g" + n + ".json").status, 0);
    ASSERT_EQ(Run("slab --ct ct.mha --geometry g" + n + ".json --image-size 80x80 -o s" + n + ".nrrd" + range).status,
              0);
    ASSERT_EQ(Run("drr --ct ct.mha --geometry g" + n + ".json --pose " + pose + " -o x" + n + ".mha").status, 0);
  }
  const auto r = Run("register --xray x0.mha --geometry g0.json --slab s0.nrrd --xray x90.mha --geometry g90.json "
                     "--slab s90.nrrd --metric mi+gc --true-pose " +
                     pose + range + " -o far.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(ReadText(dir + "/far.json"));
  EXPECT_EQ(json["pyramid"], nlohmann::json::array({ 4, 2, 1 })) << json.dump();
  const std::vector<double> truth{ 12, -6, 5, 8, -4, 6 };
  // Measured on this coarse phantom and slab: at most 0.27 mm (tx) and 0.05 deg off; 0.5 leaves room for the blur.
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(json["pose"][k].get<double>(), truth[k], 0.5) << "axis " << k << ": " << json.dump();
  }
  // Without the range the same start is refused: the slab of +/-5 cannot hold that pose, nor can the registration.
  ExpectRefused(
    "register --xray x0.mha --geometry g0.json --slab s0.nrrd --init 12,-6,5,8,-4,6 -o no.json", "--init", "outside");
}

// Two views at one pose: the lateral view sees the AP view's depth (y) in its plane.
TEST_F(CommandLine, RegisterTwoViews)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  const std::string pose = "2,-1.5,1,1,-2,1.5";
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(Run("geometry --gantry " + n + " --detector 64x48 --spacing 4 --ct ct.mha -o g" + n + ".json").status, 0);
    ASSERT_EQ(
      Run("slab --ct ct.mha --geometry g" + n + ".json --focal-size 8x8 --image-size 64x48 -o s" + n + ".nrrd").status,
      0);
    ASSERT_EQ(Run("drr --ct ct.mha --geometry g" + n + ".json --pose " + pose + " -o x" + n + ".mha").status, 0);
  }
  auto xi = [this](const std::string & file) {
    const auto json = ReadText(dir + "/" + file);
    const auto at = json.find("\"xi_percent\": ");
    return at == std::string::npos ? 1e9 : std::stod(json.substr(at + 14));
  };
  auto r = Run("register --xray x0.mha --geometry g0.json --slab s0.nrrd --xray x90.mha --geometry g90.json --slab "
               "s90.nrrd --true-pose " +
               pose + " -o two.json --drr-out d0.mha --drr-out d90.mha");
  ASSERT_EQ(r.status, 0) << r.err; // two views hold every axis: ok
  EXPECT_NE(ReadText(dir + "/two.json").find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NE(r.out.find("view 2 (x90.mha): mi+gc "), std::string::npos) << r.out;
  const auto json = ReadText(dir + "/two.json");
  EXPECT_NE(json.find("\"views\": ["), std::string::npos) << json;
  EXPECT_NE(json.find("\"radiograph\": \"x90.mha\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"similarity\": "), std::string::npos) << json;
  EXPECT_TRUE(Exists(dir + "/d0.mha") && Exists(dir + "/d90.mha"));
  // The AP view alone cannot see the depth: weak (exit 4), the answer written.
  ASSERT_EQ(Run("register --xray x0.mha --geometry g0.json --slab s0.nrrd --true-pose " + pose + " -o one.json").status,
            4);
  // Measured on this coarse phantom and slab: two views 1.6 %, the AP view alone 12 % (its depth error).
  EXPECT_LT(xi("two.json"), 2.5);
  EXPECT_LT(xi("two.json"), 0.5 * xi("one.json"));

  // The same views as a detector records them: intensities 4000 exp(-p), collimated borders of 4 pixels at 2 %
  // transmission: converted and masked, they register as the line integrals do.
  for (const char * g : { "0", "90" })
  {
    using ImageType = itk::Image<float, 2>;
    auto       image = itk::ReadImage<ImageType>(dir + "/x" + g + ".mha");
    const auto size = image->GetLargestPossibleRegion().GetSize();
    float *    p = image->GetBufferPointer();
    for (unsigned int j = 0; j < size[1]; ++j)
    {
      for (unsigned int i = 0; i < size[0]; ++i)
      {
        const bool border = i < 4 || j < 4 || i >= size[0] - 4 || j >= size[1] - 4;
        float &    v = p[j * size[0] + i];
        v = static_cast<float>(4000.0 * std::exp(-v) * (border ? 0.02 : 1.0));
      }
    }
    itk::WriteImage(image, dir + "/i" + g + ".mha");
  }
  r = Run("register --xray i0.mha --geometry g0.json --slab s0.nrrd --xray i90.mha --geometry g90.json --slab "
          "s90.nrrd --xray-type intensity --true-pose " +
          pose + " -o intensity.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto intensity = ReadText(dir + "/intensity.json");
  EXPECT_NE(intensity.find("\"radiograph_type\": \"intensity\""), std::string::npos) << intensity;
  EXPECT_NE(intensity.find("\"i0\": "), std::string::npos) << intensity;
  // 4 border pixels and the margin of 2 on each side: (64 - 12) x (48 - 12) pixels compared per view.
  for (std::size_t at = intensity.find("\"pixels_used\": "), views = 0; views < 2;
       at = intensity.find("\"pixels_used\": ", at + 1), ++views)
  {
    ASSERT_NE(at, std::string::npos) << intensity;
    EXPECT_EQ(std::stoi(intensity.substr(at + 15)), 52 * 36) << intensity;
  }
  // Measured: 1.9 % against the line integrals' 1.6 %.
  EXPECT_LT(std::abs(xi("intensity.json") - xi("two.json")), 1.0) << intensity;
}

TEST_F(CommandLine, SimilarityCurvesPeakAtTheExactPose)
{
  MakePhantomAndGeometry();
  const auto r = Run("similarity --ct ct.mha --geometry g.json --slabs 6x6x64x48 --steps 9 -o curves.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  // 10 curves x 2 methods x 2 metrics x 9 samples, and the header.
  const auto csv = ReadText(dir + "/curves.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 10 * 2 * 2 * 9);
  EXPECT_NE(r.out.find("rz, ray cast, MI: peak at t = 0.000, 0 other local extrema"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tx, light field 6x6x64x48, CC: peak at t = 0.000"), std::string::npos) << r.out;
}

// File names are data: plastimatch runs with an argument vector, so quotes, $(), backticks, spaces, a newline or
// a leading '-' in the CT's name run nothing and still reach plastimatch as the file.
TEST_F(CommandLine, EvaluateRunsPlastimatchWithoutAShell)
{
  if (!itk::PlastimatchProjector::IsAvailable())
  {
    GTEST_SKIP() << "plastimatch is not installed";
  }
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 64x48 -o s.nrrd").status, 0);
  const std::vector<std::string> names = { "q'$(touch PWNED1)'q.mha",
                                           "b`touch PWNED2`.mha",
                                           "s p $(touch PWNED3) ; touch PWNED4.mha",
                                           "new\nline.mha",
                                           "-lead.mha" };
  for (const auto & name : names)
  {
    std::filesystem::copy_file(dir + "/ct.mha", dir + "/" + name);
    const auto r = RunWords({ "evaluate",
                              "--ct=" + name,
                              "--geometry",
                              "g.json",
                              "--slab",
                              "s.nrrd",
                              "--poses",
                              "1",
                              "--methods",
                              "lf",
                              "--metrics",
                              "mi",
                              "--plastimatch",
                              "on",
                              "-o",
                              "table.md" });
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    const auto md = ReadText(dir + "/table.md");
    EXPECT_NE(md.find("| plastimatch | one | MI | light field |"), std::string::npos) << name << ": " << md;
    for (const char * made : { "PWNED1", "PWNED2", "PWNED3", "PWNED4" })
    {
      EXPECT_FALSE(Exists(dir + "/" + made)) << name << " ran a command: " << made;
    }
  }
}

TEST_F(CommandLine, GeometryPositionsAndTheCouchCorrection)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  auto r = Run("geometry --sad 1000 --sid 1500 --detector 32x24 --spacing 8 --ct ct.mha --patient-position FFS "
               "--couch 10 -o g.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto geometry = nlohmann::json::parse(ReadText(dir + "/g.json"));
  EXPECT_EQ(geometry["patient_position"], "FFS");
  EXPECT_EQ(geometry["couch_deg"], 10.0);
  ExpectRefused("geometry --ct ct.mha --patient-position SUPINE -o x.json",
                "--patient-position",
                "'SUPINE' is not a patient position");
  ExpectRefused("geometry --ct ct.mha --couch nan -o x.json", "--couch", "must be a number within [-360, 720]");
  ExpectRefused("geometry --ct ct.mha --couch 1e9 -o x.json", "--couch", "must be a number within [-360, 720]");

  // Two views (gantry 0 and 90), ray cast through the CT: every axis seen.
  ASSERT_EQ(Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 32x24 --spacing 8 --ct ct.mha "
                "--patient-position FFS --couch 10 -o g90.json")
              .status,
            0);
  ASSERT_EQ(
    Run("drr --ct ct.mha --geometry g.json --geometry g90.json --pose 2,-1,1.5,1,-2,2 -o pr.mha -o pr90.mha").status,
    0);
  const std::string views = "register --xray pr.mha --geometry g.json --xray pr90.mha --geometry g90.json --ct ct.mha ";
  r = Run(views + "--tolerance 3,2.5 -o result.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto            result = nlohmann::json::parse(ReadText(dir + "/result.json"));
  const auto            couch = result["couch"];
  std::array<double, 6> pose;
  for (int k = 0; k < 6; ++k)
  {
    pose[k] = result["pose"][k];
  }
  // The library's correction of the pose found, for the geometry's position (FFS: the patient's left is -X_t).
  const auto expected = itk::PatientPosition::CorrectionOf(pose, itk::PatientPosition::Position::FFS, 10.0, 3, 2.5);
  EXPECT_EQ(couch["patient_position"], "FFS");
  EXPECT_EQ(couch["couch_deg"], 10.0);
  EXPECT_NEAR(couch["lateral_mm"].get<double>(), expected.lateral, 1e-9);
  EXPECT_NEAR(couch["longitudinal_mm"].get<double>(), expected.longitudinal, 1e-9);
  EXPECT_NEAR(couch["vertical_mm"].get<double>(), expected.vertical, 1e-9);
  EXPECT_NEAR(couch["pitch_deg"].get<double>(), expected.pitch, 1e-9);
  EXPECT_NEAR(couch["roll_deg"].get<double>(), expected.roll, 1e-9);
  EXPECT_NEAR(couch["yaw_deg"].get<double>(), expected.yaw, 1e-9);
  EXPECT_EQ(couch["within_tolerance"], expected.withinTolerance);
  EXPECT_EQ(couch["tolerance_mm"], 3.0);
  EXPECT_EQ(couch["tolerance_deg"], 2.5);
  // Found about 2 mm to his left, feet first: the couch goes about 2 mm along +X_t, towards the patient's right.
  EXPECT_NEAR(expected.lateral, 2.0, 0.5);
  EXPECT_NE(r.out.find("couch (FFS): " + expected.Describe() + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(towards the patient's right)"), std::string::npos) << r.out;

  const std::string reg = views + "-o out.json ";
  ExpectRefused(reg + "--tolerance 0,1", "--tolerance", "the tolerance must be positive");
  ExpectRefused(reg + "--tolerance 2,-1", "--tolerance", "the tolerance must be positive");
  ExpectRefused(reg + "--tolerance 2", "--tolerance", "");
  ExpectRefused(reg + "--tolerance nan,1", "--tolerance", "");
}

// The bone in a box: two ray-cast views registered with --hu-min 200 and a --ct-box about the isocenter find the
// pose (status ok), each view comparing only the box's shadow (pixels_used = CTRegion::ShadowOnDetector's count,
// under the whole detector); a bone-only slab is recorded and refused for the whole CT.
TEST_F(CommandLine, RegisterTheBoneInACTBox)
{
  ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
  const std::string pose = "2,-1.5,1,1,-2,1.5";
  const std::string box = "-40,-40,-40,40,40,40";
  std::string       views;
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(Run("geometry --gantry " + n + " --detector 64x48 --spacing 4 --ct ct.mha -o g" + n + ".json").status, 0);
    ASSERT_EQ(Run("drr --ct ct.mha --geometry g" + n + ".json --pose " + pose + " -o x" + n + ".mha").status, 0);
    views += " --xray x" + n + ".mha --geometry g" + n + ".json";
  }
  auto r =
    Run("register" + views + " --ct ct.mha --hu-min 200 --ct-box " + box + " --true-pose " + pose + " -o bone.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(ReadText(dir + "/bone.json"));
  EXPECT_EQ(json.at("status"), "ok");
  EXPECT_LT(json.at("xi_percent").get<double>(), 2.0) << json.dump();
  EXPECT_EQ(json.at("metric"), "gc"); // no --metric with a region: RegistrationSettings::RegionDefaultMetricName
  itk::CTRegion region;
  region.HasBox = true;
  region.Box = { { -40, -40, -40, 40, 40, 40 } };
  for (int k = 0; k < 2; ++k)
  {
    const auto geometry = itk::RadiographReader::ReadGeometry(dir + (k == 0 ? "/g0.json" : "/g90.json"));
    const auto shadow = region.ShadowOnDetector(*geometry);
    const auto expected = std::count(shadow.begin(), shadow.end(), 1);
    EXPECT_EQ(json.at("views").at(k).at("pixels_used").get<long long>(), expected) << k;
    EXPECT_LT(expected, 64 * 48);
  }
  // A bone-only slab: its header records the window and the box; registering it without them is refused.
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g0.json --focal-size 4x4 --image-size 16x16 --hu-min 200 --ct-box " + box +
                " -o bone.nrrd")
              .status,
            0);
  EXPECT_NE(ReadText(dir + "/bone.nrrd").find("\"ct_region\":\"hu[200,inf] box[-40,-40,-40,40,40,40] shadow\""),
            std::string::npos);
  ExpectRefused("register --xray x0.mha --geometry g0.json --slab bone.nrrd --ct ct.mha -o whole.json",
                "bone.nrrd",
                "the light slab was computed with the HU window [200, inf] and the CT box");

  // The whole CT first, then the bone from its answer (ray casts: the light field at this resolution is too coarse
  // for the bone alone); RESULT.json and the terminal say the first registration; a whole CT's slab must be the whole
  // CT's.
  r = Run("register" + views + " --ct ct.mha --hu-min 200 --ct-box " + box +
          " --whole-ct-first mi+gc --metric gc --true-pose " + pose + " -o two.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto two = nlohmann::json::parse(ReadText(dir + "/two.json"));
  ASSERT_TRUE(two.contains("whole_ct_first")) << two.dump();
  EXPECT_EQ(two.at("whole_ct_first").at("metric"), "mi+gc");
  EXPECT_EQ(two.at("whole_ct_first").at("status"), "ok");
  EXPECT_EQ(two.at("metric"), "gc");
  EXPECT_LT(two.at("xi_percent").get<double>(), 2.0) << two.dump();
  EXPECT_GT(two.at("evaluations").get<long long>(), two.at("whole_ct_first").at("evaluations").get<long long>());
  EXPECT_NE(r.out.find("whole CT first (mi+gc): "), std::string::npos) << r.out;
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g0.json --focal-size 4x4 --image-size 16x16 -o whole.nrrd").status, 0);
  ExpectRefused("register --xray x0.mha --geometry g0.json --slab whole.nrrd --whole-slab bone.nrrd --ct-box " + box +
                  " --hu-min 200 --whole-ct-first mi+gc -o two.json",
                "bone.nrrd",
                "the light slab was computed with the HU window [200, inf] and the CT box");
}

// Markers: four gold seeds (1 mm x 3 mm, lfdrrDetectorSimulator.h: saturated in the planning CT, gold-like in the
// anatomy the radiographs are rendered from) in the phantom, two DRRs at a pose 14 mm away, found by the markers
// alone (no slab; auto-detected in the CT or listed), by markers then intensity within the range, and the refusals.
TEST_F(CommandLine, RegisterByMarkers)
{
  ASSERT_EQ(Run("phantom --size 128 --fov 128 -o body.mha").status, 0);
  const auto                   body = itk::ReadImage<lfdrr::CTImageType>(dir + "/body.mha");
  const double                 centres[4][3] = { { 12, -8, -10 }, { -13, 6, 8 }, { 6, 14, -14 }, { -8, -11, 15 } };
  std::vector<lfdrr::GoldSeed> seeds(4);
  std::ostringstream           csv;
  csv << "x,y,z\n";
  for (int k = 0; k < 4; ++k)
  {
    for (int d = 0; d < 3; ++d)
    {
      seeds[k].centre[d] = centres[k][d];
      seeds[k].axis[d] = d == k % 3 ? 1.0 : 0.3;
    }
    csv << centres[k][0] << "," << centres[k][1] << "," << centres[k][2] << "\n";
  }
  const auto seeded = lfdrr::SeedCT(body, seeds);
  itk::WriteImage(seeded.planning, dir + "/seeds.mha");
  itk::WriteImage(seeded.anatomy, dir + "/anatomy.mha");
  {
    std::ofstream(dir + "/seeds.csv") << csv.str();
  }
  const std::string far = "9,-8,7,2,-1.5,1";      // 14 mm at the isocenter, outside the default range
  const std::string near = "2,-1.5,1.5,1,-1,0.5"; // inside it
  std::string       views, nearViews;
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(
      Run("geometry --gantry " + n + " --detector 160x160 --spacing 0.8 --ct seeds.mha -o m" + n + ".json").status, 0);
    ASSERT_EQ(Run("drr --ct anatomy.mha --geometry m" + n + ".json --pose " + far + " -o f" + n + ".mha").status, 0);
    ASSERT_EQ(Run("drr --ct anatomy.mha --geometry m" + n + ".json --pose " + near + " -o n" + n + ".mha").status, 0);
    views += " --xray f" + n + ".mha --geometry m" + n + ".json";
    nearViews += " --xray n" + n + ".mha --geometry m" + n + ".json";
  }
  const auto expectPose = [](const nlohmann::json & json, double mm, double degrees) {
    const auto error = json.at("error_per_axis").get<std::vector<double>>();
    for (int a = 0; a < 6; ++a)
    {
      EXPECT_LT(std::abs(error[a]), a < 3 ? mm : degrees) << "axis " << a << ": " << json.dump();
    }
  };
  for (const std::string markers : { "auto", "seeds.csv" })
  {
    auto r = Run("register" + views + " --ct seeds.mha --markers " + markers + " --method markers --true-pose " + far +
                 " -o markers.json");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("markers: 4 CT markers, view 1: 4 found, 4 paired, view 2: 4 found, 4 paired; 6 degrees of "
                         "freedom"),
              std::string::npos)
      << r.out;
    const auto json = nlohmann::json::parse(ReadText(dir + "/markers.json"));
    EXPECT_EQ(json.at("method"), "markers");
    EXPECT_EQ(json.at("registration_method"), "markers");
    EXPECT_EQ(json.at("status"), "ok") << json.dump();
    EXPECT_EQ(json.at("degrees_of_freedom"), 6);
    ASSERT_EQ(json.at("markers").size(), 4u);
    for (const auto & m : json.at("markers"))
    {
      EXPECT_FALSE(m.at("moved").get<bool>());
      ASSERT_EQ(m.at("views").size(), 2u);
      EXPECT_FALSE(m.at("views").at(0).is_null());
      EXPECT_FALSE(m.at("views").at(1).is_null());
      EXPECT_LT(m.at("residual_mm").get<double>(), 0.6);
    }
    // The seeds are found to about half a pixel (0.3 mm at the isocenter), 25 mm apart: the pose to 0.3 mm and
    // 1.5 degrees, the isocenter to 0.3 mm.
    expectPose(json, 0.3, 1.5);
    EXPECT_LT(json.at("isocenter_error_mm").get<double>(), 0.3);
  }
  // Markers, then intensity (the default with --markers and the CT), within the range.
  auto both = Run("register" + nearViews + " --ct seeds.mha --markers seeds.csv --true-pose " + near + " -o both.json");
  ASSERT_EQ(both.status, 0) << both.err;
  const auto json = nlohmann::json::parse(ReadText(dir + "/both.json"));
  EXPECT_EQ(json.at("registration_method"), "markers+intensity");
  EXPECT_EQ(json.at("method"), "ray cast");
  EXPECT_LT(json.at("xi_percent").get<double>(), 2.0) << json.dump();
  EXPECT_EQ(json.at("markers").size(), 4u);
  // --method intensity ignores the markers.
  auto intensity =
    Run("register" + nearViews +
        " --ct seeds.mha --markers seeds.csv --method intensity --metric cc --max-iterations 1 -o i.json");
  const auto ignored = nlohmann::json::parse(ReadText(dir + "/i.json"));
  EXPECT_EQ(ignored.count("markers"), 0u);
  EXPECT_EQ(ignored.at("registration_method"), "intensity");

  // Refusals: one line, nothing written.
  {
    std::ofstream(dir + "/other.csv") << "500,500,500\n510,500,500\n";
  }
  ExpectRefused("register" + views + " --ct seeds.mha --markers other.csv --method markers -o r.json",
                "--markers: other.csv: marker 1 at",
                "lies outside the CT");
  ExpectRefused("register" + views + " --ct body.mha --markers auto --method markers -o r.json", "body.mha", "marker");
  ExpectRefused("register" + views + " --ct seeds.mha --method markers -o r.json", "--method markers", "--markers");
  ExpectRefused("register" + views + " --markers auto --slab s.nrrd --slab t.nrrd -o r.json", "--markers", "--ct");
  ExpectRefused("register" + views +
                  " --ct seeds.mha --markers auto --method markers --drr-out a.mha --drr-out b.mha "
                  "-o r.json",
                "--drr-out",
                "renders no DRR");
  // Radiographs with no seed on them (the body alone): fewer than two found.
  std::string plain;
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(Run("drr --ct body.mha --geometry m" + n + ".json -o b" + n + ".mha").status, 0);
    plain += " --xray b" + n + ".mha --geometry m" + n + ".json";
  }
  ExpectRefused(
    "register" + plain + " --ct seeds.mha --markers auto --method markers -o r.json", "markers", "fewer than two");
}

// The poses of the short motion the track tests register (superior-inferior and a drift).
const std::vector<std::string> CinePoses{ "0,0,0,0,0,0", "0.2,0,0.8,0,0,0", "0.4,0,1.5,0,0,0", "0.6,0,0.8,0,0,0" };

// The cine of CinePoses in folders v0 and v90 (f0.mha, ...), AP and lateral, with their geometries g0.json,
// g90.json and slabs s0.nrrd, s90.nrrd, in the test's folder.
void
MakeCine(const std::string & dir, const std::function<lfdrr_test::Result(const std::string &)> & run)
{
  ASSERT_EQ(run("phantom --size 48 -o ct.mha").status, 0);
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(run("geometry --gantry " + n + " --detector 64x48 --spacing 4 --ct ct.mha -o g" + n + ".json").status, 0);
    ASSERT_EQ(
      run("slab --ct ct.mha --geometry g" + n + ".json --focal-size 8x8 --image-size 64x48 -o s" + n + ".nrrd").status,
      0);
    std::filesystem::create_directories(dir + "/v" + n);
    for (std::size_t k = 0; k < CinePoses.size(); ++k)
    {
      ASSERT_EQ(run("drr --ct ct.mha --geometry g" + n + ".json --pose " + CinePoses[k] + " -o v" + n + "/f" +
                    std::to_string(k) + ".mha")
                  .status,
                0);
    }
  }
}

// lfdrr track: two folders of frames of a short motion (superior-inferior and a drift), tracked from the last pose;
// the CSV's rows; folders that do not pair refused; a bad frame in the middle ends the track, the rows before kept.
TEST_F(CommandLine, TrackACine)
{
  MakeCine(dir, [this](const std::string & args) { return Run(args); });
  const auto &      poses = CinePoses;
  const std::string views = "track --xray v0 --geometry g0.json --slab s0.nrrd --xray v90 --geometry g90.json --slab "
                            "s90.nrrd --threads 2";
  auto              r = Run(views + " -o track.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("tracked 4 frames in "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" frames/s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("latency per frame: median "), std::string::npos) << r.out;
  std::istringstream csv(ReadText(dir + "/track.csv"));
  std::string        line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("frame,tx,ty,tz,rx,ry,rz,seconds,status,couch_lateral_mm,", 0), 0u) << line;
  for (std::size_t k = 0; k < poses.size(); ++k)
  {
    ASSERT_TRUE(std::getline(csv, line));
    std::vector<std::string> cells;
    std::stringstream        row(line);
    for (std::string cell; std::getline(row, cell, ',');)
    {
      cells.push_back(cell);
    }
    ASSERT_EQ(cells.size(), 16u) << line;
    EXPECT_EQ(cells[0], std::to_string(k));
    EXPECT_EQ(cells[8], "ok") << line;
    std::vector<double> truth;
    std::stringstream   given(poses[k]);
    for (std::string value; std::getline(given, value, ',');)
    {
      truth.push_back(std::stod(value));
    }
    // Measured on this coarse phantom (8.3 mm voxels, 4 mm pixels): within 0.16 mm on tx and tz.
    EXPECT_NEAR(std::stod(cells[1]), truth[0], 0.3) << line;
    EXPECT_NEAR(std::stod(cells[3]), truth[2], 0.3) << line;
  }
  EXPECT_FALSE(std::getline(csv, line));

  // Folders that do not pair, or hold nothing: refused before any frame, nothing written.
  std::filesystem::create_directories(dir + "/empty");
  std::filesystem::create_directories(dir + "/three");
  for (int k = 0; k < 3; ++k)
  {
    std::filesystem::copy_file(dir + "/v90/f" + std::to_string(k) + ".mha",
                               dir + "/three/f" + std::to_string(k) + ".mha");
  }
  const std::string first = "track --xray v0 --geometry g0.json --slab s0.nrrd --geometry g90.json --slab s90.nrrd";
  ExpectRefused(first + " --xray three -o t.csv", "three: 3 frames, but v0 has 4", "one frame per frame set");
  ExpectRefused(first + " --xray empty -o t.csv", "empty", "no frames in the folder (view 2)");
  // The per-view options are register's: one per view or none.
  ExpectRefused(first + " --xray v90 --roi 0,0,40,30 -o t.csv", "--roi", "given 1 times for 2 --xray");
  ExpectRefused(first + " --xray v90 --weight 1 -o t.csv", "--weight", "given 1 times for 2 --xray");

  // A file that is not an image as the third frame of view 2: the two frames before it tracked and written.
  std::filesystem::create_directories(dir + "/bad");
  for (int k = 0; k < 4; ++k)
  {
    const std::string name = dir + "/bad/f" + std::to_string(k) + ".mha";
    if (k == 2)
    {
      std::ofstream(name) << "not an image";
    }
    else
    {
      std::filesystem::copy_file(dir + "/v90/f" + std::to_string(k) + ".mha", name);
    }
  }
  r = Run(first + " --xray bad -o bad.csv");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("lfdrr track: error: frame 3 of view 2 (bad/f2.mha): "), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const auto kept = ReadText(dir + "/bad.csv");
  EXPECT_EQ(std::count(kept.begin(), kept.end(), '\n'), 3) << "the header and frames 1 and 2: " << kept;
  // A frame of another size than the detector's: named the same way.
  std::filesystem::remove(dir + "/bad/f2.mha");
  auto small = itk::Image<float, 2>::New();
  small->SetRegions(itk::Image<float, 2>::SizeType{ { 32, 24 } });
  small->Allocate(true);
  itk::WriteImage(small, dir + "/bad/f2.mha");
  r = Run(first + " --xray bad -o bad.csv");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("lfdrr track: error: frame 3 of view 2 (bad/f2.mha): "), std::string::npos) << r.err;
}

// The CSV's rows without the seconds column (the registration's time), for comparing two runs' answers.
std::vector<std::string>
RowsWithoutSeconds(const std::string & csv)
{
  std::vector<std::string> rows;
  std::istringstream       in(csv);
  for (std::string line; std::getline(in, line);)
  {
    std::vector<std::string> cells;
    std::stringstream        row(line);
    for (std::string cell; std::getline(row, cell, ',');)
    {
      cells.push_back(cell);
    }
    std::string kept;
    for (std::size_t k = 0; k < cells.size(); ++k)
    {
      kept += k == 7 ? std::string(",") : (k ? "," : "") + cells[k];
    }
    rows.push_back(kept);
  }
  return rows;
}

// lfdrr track --stream: the frame sets named on standard input (a tab between a line's paths, a path with a space,
// an empty line and a CRLF line), each row printed as it is tracked: the same rows as the folders give (the same
// registrations), the CSV written at the end; a bad frame or a line of one path for two views ends the stream with
// one line naming it, the rows before it printed and written.
TEST_F(CommandLine, TrackAStream)
{
  MakeCine(dir, [this](const std::string & args) { return Run(args); });
  const std::string views = "--geometry g0.json --slab s0.nrrd --geometry g90.json --slab s90.nrrd --threads 2";
  auto              folders = Run("track --xray v0 --xray v90 " + views + " -o folders.csv");
  ASSERT_EQ(folders.status, 0) << folders.err;
  std::filesystem::create_directories(dir + "/with space");
  std::filesystem::copy_file(dir + "/v0/f0.mha", dir + "/with space/f 0.mha");
  const auto stream = [this](const std::string & text) {
    std::ofstream(dir + "/stream.txt", std::ios::binary) << text;
    lfdrr_test::RunOptions input;
    input.stdinPath = "stream.txt";
    return input;
  };
  auto r = Run("track --stream " + views + " -o stream.csv",
               stream("with space/f 0.mha\tv90/f0.mha\n\nv0/f1.mha\tv90/f1.mha\r\nv0/f2.mha\tv90/f2.mha\n"
                      "v0/f3.mha\tv90/f3.mha"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, ReadText(dir + "/stream.csv")) << "standard output holds the CSV alone";
  EXPECT_EQ(RowsWithoutSeconds(r.out), RowsWithoutSeconds(ReadText(dir + "/folders.csv"))) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << "the header and 4 rows: " << r.out;
  // Without -o: the rows on standard output, no file.
  const auto before = Listing(dir);
  r = Run("track --stream " + views, stream("v0/f0.mha\tv90/f0.mha\n"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto expected = RowsWithoutSeconds(ReadText(dir + "/folders.csv"));
  EXPECT_EQ(RowsWithoutSeconds(r.out), std::vector<std::string>(expected.begin(), expected.begin() + 2)) << r.out;
  EXPECT_EQ(Listing(dir), before);

  // A frame that is not an image as view 2's third: one line naming it, exit 1, the two rows before kept.
  std::ofstream(dir + "/bad.mha") << "not an image";
  r = Run("track --stream " + views + " -o bad.csv",
          stream("v0/f0.mha\tv90/f0.mha\nv0/f1.mha\tv90/f1.mha\nv0/f2.mha\tbad.mha\nv0/f3.mha\tv90/f3.mha\n"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err.rfind("lfdrr track: error: frame 3 of view 2 (bad.mha): ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << "the header and frames 1 and 2: " << r.out;
  EXPECT_EQ(ReadText(dir + "/bad.csv"), r.out);
  // One path for two views (spaces are no separator): named by its frame set and line.
  r = Run("track --stream " + views + " -o bad.csv", stream("v0/f0.mha\tv90/f0.mha\n\nv0/f1.mha v90/f1.mha\n"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err,
            "lfdrr track: error: frame set 2 (line 3 of the stream): 1 path for 2 views: give one frame path per "
            "view, in the views' order, separated by tabs\n");
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;

  // --xray with --stream, or no --geometry: refused before any frame, nothing written.
  ExpectRefused("track --stream --xray v0 " + views + " -o t.csv", "--xray", "not with --stream");
  ExpectRefused("track --stream --ct ct.mha -o t.csv", "--geometry", "one per view is required with --stream");
  ExpectRefused("track --xray v0 --xray v90 " + views, "--output", "required (or --stream");
}

// `lfdrr register --markers auto --method markers` on the real chest (1.5 mm): four saturated gold seeds inserted
// about the centre (40000 HU through the scanner's 0.5 mm blur, clipped at 3071 HU, as
// MarkerRegistrationData.ChestMarkersAutoDetectedOthersRefused has them), rendered at 200000 HU in the radiographs'
// anatomy; two ray-cast views at a pose 14 mm away: the four found among the chest's own 111 components and paired
// in both views (with some of the chest's bone also detected on the radiographs), the pose to 0.3 mm and 1.5
// degrees, the isocenter to 0.3 mm (as CommandLine.RegisterByMarkers: the seeds lie within 40 mm, a 0.3 mm residual
// turns them by up to a degree). The chest without seeds is refused in one line (no marker).
TEST_F(CommandLine, RegisterTheChestByAutoDetectedSeeds)
{
  LFDRR_REQUIRE_DATA(chest, "chest_ct_1p5mm.nii.gz");
  const auto ct = itk::CTVolumeReader::Read(chest);
  const auto seeds = lfdrr::PlaceSeeds(itk::CTVolumeReader::Center(ct), 4, 20.0, 15.0, 2028);
  auto       planning = lfdrr::SeedCT(ct, {}).planning; // copies
  auto       anatomy = lfdrr::SeedCT(ct, {}).anatomy;
  lfdrr::ImplantSeeds(planning, seeds, 40000.0, lfdrr::GoldScannerMaximumHU, lfdrr::GoldScannerBlurMm);
  lfdrr::ImplantSeeds(anatomy, seeds, lfdrr::GoldRadiographHU);
  itk::WriteImage(planning, dir + "/chest_seeds.mha");
  itk::WriteImage(anatomy, dir + "/anatomy.mha");
  const std::string pose = "9,-8,7,2,-1.5,1"; // 14 mm at the isocenter
  std::string       views;
  for (const char * g : { "0", "90" })
  {
    const std::string n = g;
    ASSERT_EQ(
      Run("geometry --gantry " + n + " --detector 256x256 --spacing 1 --ct chest_seeds.mha -o c" + n + ".json").status,
      0);
    ASSERT_EQ(Run("drr --ct anatomy.mha --geometry c" + n + ".json --pose " + pose + " -o c" + n + ".mha").status, 0);
    views += " --xray c" + n + ".mha --geometry c" + n + ".json";
  }
  auto r = Run("register" + views + " --ct chest_seeds.mha --markers auto --method markers --true-pose " + pose +
               " -o chest.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("markers: 4 CT markers, view 1: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" found, 4 paired, view 2: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" found, 4 paired; 6 degrees of freedom"), std::string::npos) << r.out;
  const auto json = nlohmann::json::parse(ReadText(dir + "/chest.json"));
  EXPECT_EQ(json.at("status"), "ok") << json.dump();
  ASSERT_EQ(json.at("markers").size(), 4u);
  const auto error = json.at("error_per_axis").get<std::vector<double>>();
  for (int a = 0; a < 6; ++a)
  {
    EXPECT_LT(std::abs(error[a]), a < 3 ? 0.3 : 1.5) << "axis " << a << ": " << json.dump();
  }
  EXPECT_LT(json.at("isocenter_error_mm").get<double>(), 0.3);
  std::cout << "chest by auto-detected seeds: error per axis";
  for (const double e : error)
  {
    std::cout << " " << e;
  }
  std::cout << ", isocenter " << json.at("isocenter_error_mm") << " mm" << std::endl;
  // The chest's own components alone: none is a marker.
  ExpectRefused(
    "register" + views + " --ct " + chest + " --markers auto --method markers -o none.json", "--markers", "no marker");
  // A lead-length limit below the seeds' measured 5-6 mm refuses them too.
  ExpectRefused("register" + views +
                  " --ct chest_seeds.mha --markers auto --method markers --marker-max-length 4 "
                  "-o none.json",
                "--markers",
                "longer than 4 mm");
}
