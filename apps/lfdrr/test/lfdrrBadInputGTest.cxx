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
// The bad-input matrix of docs/RELIABILITY.md: every lfdrr subcommand against bad files (CT, radiograph,
// geometry, slab), bad poses, absurd sizes and thread counts. Each row is its own ctest case and checks a
// non-zero exit, one line naming the file or option and the problem, and no file left behind.
#include "lfdrrCommandLineTest.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <sys/stat.h>
#include <array>
#include <unistd.h>

namespace
{
struct Row
{
  std::string name;    // the ctest case name: <subcommand>_<input>_<problem>
  std::string args;    // run in a folder holding ct.mha, g.json and the bad files the arguments name
  std::string subject; // the file or option the message must name
  std::string problem; // and what it must say
};

void
PrintTo(const Row & row, std::ostream * os)
{
  *os << row.args;
}

const char * kHeader3D = "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 1 1\n";
const char * kHeader2D = "ObjectType = Image\nNDims = 2\nDimSize = 32 24\nElementSpacing = 8 8\n";
// A good geometry for the phantom (a 400 mm cube about the origin) to make the bad ones from.
const char * kGeometry = "{\"source\":[0,-1000,0],\"isocenter\":[0,0,0],\"detector\":{\"origin\":[-124,500,92],"
                         "\"u\":[1,0,0],\"v\":[0,0,-1],\"spacing\":[8,8],\"size\":[32,24]}}";

std::string
Replaced(std::string text, const std::string & what, const std::string & with)
{
  const auto at = text.find(what);
  return at == std::string::npos ? text : text.replace(at, what.size(), with);
}

// The bad CT files: name in the folder -> the problem the message must state.
const std::vector<std::pair<std::string, std::string>> kBadVolumes = {
  { "missing.mha", "no such file" },
  { "unreadable.mha", "cannot read" },
  { "empty.mha", "empty" },
  { "truncated.mha", "truncated" },
  { "text.mha", "not an image" },
  { "flat.mha", "3-D CT is needed" },
  { "vector.mha", "unsupported pixel type" },
  { "nan.mha", "NaN or infinite" },
  { "zero.mha", "spacing must be positive" },
  { "negative.mha", "spacing must be positive" },
  { "skew.mha", "not orthonormal" },
};

// The bad geometry files.
const std::vector<std::pair<std::string, std::string>> kBadGeometries = {
  { "missing.json", "cannot open" },
  { "unreadable.json", "cannot open" },
  { "empty.json", "invalid JSON" },
  { "syntax.json", "invalid JSON" },
  { "nokey.json", "'isocenter' is missing" },
  { "wrongtype.json", "'source' must be an array of 3 numbers" },
  { "overflow.json", "out of range" },
  { "huge.json", "beyond 1e6 mm" },
  { "inside.json", "inside the CT" },
  { "outside.json", "mm outside" },
  { "through.json", "passes through the source" },
  { "zerosize.json", "from 1 to" },
  { "bigdetector.json", "from 1 to" },
  { "skewuv.json", "orthonormal" },
};

std::vector<Row>
Matrix()
{
  std::vector<Row> rows;
  auto             stem = [](const std::string & file) { return file.substr(0, file.find('.')); };
  // Each subcommand that reads a CT, with the rest of its command line.
  const std::vector<std::pair<std::string, std::string>> ctCommands = {
    { "geometry", "geometry --sad 1000 --sid 1500 --detector 8x8 --spacing 1 -o out.json --ct " },
    { "drr", "drr --geometry g.json -o out.mha --ct " },
    { "slab", "slab --geometry g.json --focal-size 4x4 --image-size 8x8 -o out.nrrd --ct " },
    { "register", "register --xray pr.mha --geometry g.json -o out.json --ct " },
    { "evaluate", "evaluate --geometry g.json --poses 1 --plastimatch off -o out.md --ct " },
    { "similarity", "similarity --geometry g.json --slabs 4x4x8x8 --steps 3 -o out.csv --ct " },
  };
  for (const auto & [command, line] : ctCommands)
  {
    for (const auto & [file, problem] : kBadVolumes)
    {
      rows.push_back({ command + "_ct_" + stem(file), line + file, file, problem });
    }
  }
  // Each subcommand that reads a geometry file.
  const std::vector<std::pair<std::string, std::string>> geometryCommands = {
    { "drr", "drr --ct ct.mha -o out.mha --geometry " },
    { "slab", "slab --ct ct.mha --focal-size 4x4 --image-size 8x8 -o out.nrrd --geometry " },
    { "register", "register --xray pr.mha --ct ct.mha -o out.json --geometry " },
    { "evaluate", "evaluate --ct ct.mha --poses 1 --plastimatch off -o out.md --geometry " },
    { "similarity", "similarity --ct ct.mha --slabs 4x4x8x8 --steps 3 -o out.csv --geometry " },
  };
  for (const auto & [command, line] : geometryCommands)
  {
    for (const auto & [file, problem] : kBadGeometries)
    {
      // The source inside the CT is found where the CT meets the geometry, and is reported with the source.
      // So is an isocenter outside the CT (200 mm beyond it along the beam).
      const std::string subject = file == "inside.json" ? "source" : file == "outside.json" ? "isocenter" : file;
      rows.push_back({ command + "_geometry_" + stem(file), line + file, subject, problem });
    }
  }
  // Radiographs.
  const std::string reg = "register --geometry g.json --ct ct.mha -o out.json --xray ";
  for (const auto & [file, problem] :
       std::vector<std::pair<std::string, std::string>>{ { "missing.mha", "no such radiograph" },
                                                         { "unreadable.mha", "cannot read" },
                                                         { "empty.mha", "empty" },
                                                         { "text.mha", "not an image" },
                                                         { "xtruncated.mha", "truncated" },
                                                         { "ct.mha", "must be 2-D" },
                                                         { "xvector.mha", "unsupported pixel type" },
                                                         { "xnan.mha", "NaN or infinite" },
                                                         { "xsmall.mha", "but the geometry's detector is 32x24" } })
  {
    rows.push_back({ "register_xray_" + stem(file), reg + file, file, problem });
  }
  // Light slabs: bad files, and good ones used with another geometry.
  const std::vector<std::pair<std::string, std::string>> slabCommands = {
    { "drr", "drr --geometry g.json -o out.mha --slab " },
    { "register", "register --xray pr.mha --geometry g.json -o out.json --slab " },
    { "evaluate", "evaluate --ct ct.mha --geometry g.json --poses 1 --plastimatch off -o out.md --slab " },
  };
  for (const auto & [command, line] : slabCommands)
  {
    for (const auto & [file, problem] :
         std::vector<std::pair<std::string, std::string>>{ { "missing.nrrd", "no such light slab" },
                                                           { "sempty.nrrd", "not a light slab" },
                                                           { "ct.mha", "not a light slab" },
                                                           { "s3d.nrrd", "4-D float image" },
                                                           { "struncated.nrrd", "truncated" },
                                                           { "snan.nrrd", "not finite" },
                                                           { "sbadheader.nrrd", "but its geometry says" } })
    {
      rows.push_back({ command + "_slab_" + stem(file), line + file, file, problem });
    }
    rows.push_back({ command + "_slab_othergeometry",
                     Replaced(line, "g.json", "other.json") + "s.nrrd",
                     "s.nrrd",
                     "another geometry" });
  }
  // Light slabs used with another CT of the same geometry (the slab records its CT's fingerprint).
  rows.push_back({ "evaluate_slab_otherct",
                   "evaluate --ct ct2.mha --geometry g.json --poses 1 --plastimatch off -o out.md --slab s.nrrd",
                   "s.nrrd",
                   "computed from another CT (of the same size, other voxels), not from ct2.mha" });
  rows.push_back(
    { "register_slab_otherct",
      "register --xray pr.mha --geometry g.json --ct ct3.mha --slab s.nrrd --range 4,4,4,4,4,4 -o out.json",
      "s.nrrd",
      "computed from another CT (48x48x48 voxels), not from ct3.mha (40x40x40)" });

  // Poses and ranges.
  const std::string drr = "drr --ct ct.mha --geometry g.json -o out.mha ";
  const std::string lf = "drr --slab s.nrrd --geometry g.json -o out.mha ";
  const std::string regSlab = "register --xray pr.mha --geometry g.json --slab s.nrrd -o out.json ";
  rows.push_back({ "drr_pose_count", drr + "--pose 1,2,3", "--pose", "expected 6" });
  rows.push_back({ "drr_pose_word", drr + "--pose 1,2,3,a,5,6", "--pose", "not a list of finite numbers" });
  rows.push_back({ "drr_pose_nan", drr + "--pose 1,2,3,nan,5,6", "--pose", "finite" });
  rows.push_back({ "drr_pose_inf", drr + "--pose 1,2,inf,0,5,6", "--pose", "finite" });
  rows.push_back({ "drr_pose_overflow", drr + "--pose 1,2,1e999,0,5,6", "--pose", "finite" });
  rows.push_back({ "drr_pose_empty", drr + "--pose ''", "--pose", "not a list of finite numbers" });
  rows.push_back({ "drr_pose_sourceinside", drr + "--pose 0,-900,0,0,0,0", "source", "inside the CT" });
  rows.push_back({ "drr_pose_outsideslab", lf + "--pose 0,0,0,0,0,4.5", "--pose", "outside the light slab" });
  rows.push_back({ "register_init_count", regSlab + "--init 1,2", "--init", "expected 6" });
  rows.push_back({ "register_init_word", regSlab + "--init 0,0,0,x,0,0", "--init", "not a list of finite numbers" });
  rows.push_back({ "register_init_outsiderange", regSlab + "--init 0,0,0,0,0,7", "--init", "outside" });
  rows.push_back(
    { "register_range_exceedsslab", regSlab + "--range 6,5,5,5,5,5", "--range", "exceeds the light slab" });
  rows.push_back({ "register_range_zero", regSlab + "--range 0,5,5,5,5,5", "--range", "above 0" });
  rows.push_back({ "register_truepose_word", regSlab + "--true-pose 1,2,3,4,5,z", "--true-pose", "finite numbers" });
  rows.push_back({ "register_isocenter_count", regSlab + "--isocenter 1,2", "--isocenter", "expected 3" });
  rows.push_back({ "register_isocenter_nan", regSlab + "--isocenter 1,nan,2", "--isocenter", "finite" });
  // Several views: repeated options pair by order.
  const std::string two = "register --xray pr.mha --geometry g.json --xray pr90.mha --geometry g90.json -o out.json ";
  rows.push_back({ "register_geometry_count",
                   "register --xray pr.mha --xray pr90.mha --geometry g.json --ct ct.mha -o out.json",
                   "--geometry",
                   "given 1 times for 2 --xray" });
  rows.push_back({ "register_slab_count", two + "--slab s.nrrd", "--slab", "given 1 times for 2 --xray" });
  rows.push_back({ "register_mask_count", two + "--ct ct.mha --mask mone.mha", "--mask", "given 1 times for 2" });
  rows.push_back({ "register_weight_count", two + "--ct ct.mha --weight 1", "--weight", "given 1 times for 2" });
  rows.push_back({ "register_weight_zero", regSlab + "--weight 0", "--weight", "not in range" });
  rows.push_back({ "register_views_samegeometry",
                   "register --xray pr.mha --geometry g.json --xray pr.mha --geometry g.json --ct ct.mha -o out.json",
                   "views 1 and 2",
                   "the same geometry" });
  rows.push_back({ "register_views_isocenter",
                   "register --xray pr.mha --geometry g.json --xray pr90.mha --geometry giso.json --ct ct.mha -o "
                   "out.json",
                   "isocenters of views 1 and 2",
                   "one pose needs one centre" });
  rows.push_back({ "register_views_nine",
                   "register --ct ct.mha -o out.json" +
                     [] {
                       std::string nine;
                       for (int k = 0; k < 9; ++k)
                       {
                         nine += " --xray pr.mha --geometry g.json";
                       }
                       return nine;
                     }(),
                   "--xray",
                   "at most 8 views" });
  rows.push_back({ "register_mask_size",
                   regSlab + "--range 4,4,4,4,4,4 --mask xsmall.mha",
                   "xsmall.mha",
                   "16x16 pixels but the radiograph is 32x24" });
  rows.push_back({ "register_mask_empty", regSlab + "--mask mzero.mha", "mzero.mha", "the mask is empty" });
  rows.push_back({ "register_mask_onepixel",
                   regSlab + "--range 4,4,4,4,4,4 --mask mpixel.mha",
                   "pr.mha",
                   "leave 1 pixels; at least 64" });
  rows.push_back({ "register_xray_allzero",
                   "register --xray xzero.mha --geometry g.json --slab s.nrrd --range 4,4,4,4,4,4 -o out.json",
                   "xzero.mha",
                   "a constant image holds no pose" });
  rows.push_back({ "register_mask_missing", regSlab + "--mask nosuch.mha", "nosuch.mha", "no such" });
  rows.push_back({ "register_mask_3d", regSlab + "--mask ct.mha", "ct.mha", "must be 2-D" });
  rows.push_back({ "register_xraytype_word", regSlab + "--xray-type counts", "--xray-type", "counts" });
  rows.push_back({ "register_i0_negative", regSlab + "--xray-type intensity --i0 -5", "--i0", "not in range" });
  rows.push_back({ "register_i0_lineintegral", regSlab + "--i0 4000", "--i0", "only with --xray-type intensity" });
  rows.push_back({ "register_intensity_nopositive",
                   "register --xray mzero.mha --geometry g.json --slab s.nrrd "
                   "--xray-type intensity --range 4,4,4,4,4,4 -o out.json",
                   "mzero.mha",
                   "positive" });
  rows.push_back({ "register_metric_word", regSlab + "--metric gd", "--metric", "gd" });
  rows.push_back({ "register_pyramid_order", regSlab + "--pyramid 2,4,1", "--pyramid", "must fall" });
  rows.push_back(
    { "register_pyramid_word", regSlab + "--pyramid 4,two,1", "--pyramid", "'two' is not a shrink factor" });
  rows.push_back({ "register_pyramid_end", regSlab + "--pyramid 4,2", "--pyramid", "end in 1" });
  rows.push_back({ "evaluate_startmtre_order",
                   "evaluate --ct ct.mha --geometry g.json --poses 1 --plastimatch off --starts 2 --start-mtre 5:2 "
                   "-o out.md",
                   "--start-mtre",
                   "0 <= A < B" });
  rows.push_back({ "evaluate_startmtre_word",
                   "evaluate --ct ct.mha --geometry g.json --poses 1 --plastimatch off --starts 2 --start-mtre 0-20 "
                   "-o out.md",
                   "--start-mtre",
                   "" });
  rows.push_back({ "evaluate_slab_count",
                   "evaluate --ct ct.mha --geometry g.json --geometry g90.json --slab s.nrrd --poses 1 --plastimatch "
                   "off -o out.md",
                   "--slab",
                   "given 1 times for 2 --geometry" });
  rows.push_back({ "evaluate_metric_word",
                   "evaluate --ct ct.mha --geometry g.json --poses 1 --plastimatch off --metrics mi,xx -o out.md",
                   "--metrics",
                   "'xx' is not one of the choices" });
  rows.push_back(
    { "slab_range_count", "slab --ct ct.mha --geometry g.json --range 1,2,3 -o out.nrrd", "--range", "expected 6" });
  rows.push_back({ "slab_range_negative",
                   "slab --ct ct.mha --geometry g.json --range 1,2,3,4,5,-1 -o out.nrrd",
                   "--range",
                   "above 0 and at most 90" });
  rows.push_back({ "slab_range_huge",
                   "slab --ct ct.mha --geometry g.json --range 1,2,3,4,5,1e9 -o out.nrrd",
                   "--range",
                   "above 0 and at most 90" });
  rows.push_back({ "evaluate_range_word",
                   "evaluate --ct ct.mha --geometry g.json --range 5,5,5,5,5,five -o out.md",
                   "--range",
                   "finite numbers" });
  rows.push_back({ "similarity_range_nan",
                   "similarity --ct ct.mha --geometry g.json --range 5,5,5,5,5,nan -o out.csv",
                   "--range",
                   "finite numbers" });
  // Absurd sizes: refused before allocating.
  const std::string geom = "geometry --sad 1000 --sid 1500 --isocenter 0,0,0 ";
  rows.push_back(
    { "geometry_detector_million", geom + "--detector 1000000x1000000 -o out.json", "--detector", "from 1 to" });
  rows.push_back({ "geometry_detector_zero", geom + "--detector 0x10 -o out.json", "--detector", "from 1 to" });
  rows.push_back({ "geometry_detector_word", geom + "--detector 10 -o out.json", "--detector", "NUxNV" });
  rows.push_back({ "geometry_spacing_zero", geom + "--spacing 0 -o out.json", "--spacing", "positive" });
  rows.push_back({ "geometry_spacing_negative", geom + "--spacing -1,2 -o out.json", "--spacing", "positive" });
  rows.push_back(
    { "geometry_sad_nan", "geometry --sad nan --sid 1500 --isocenter 0,0,0 -o out.json", "SAD", "positive" });
  rows.push_back({ "geometry_sid_huge",
                   "geometry --sad 1000 --sid 1e308 --isocenter 0,0,0 -o out.json",
                   "geometry",
                   "beyond 1e6 mm" });
  rows.push_back({ "slab_size_largerthanmemory",
                   "slab --ct ct.mha --geometry g.json --focal-size 4096x4096 --image-size 4096x4096 -o out.nrrd",
                   "light slab needs",
                   "MiB are available" });
  rows.push_back({ "slab_size_overflow",
                   "slab --ct ct.mha --geometry g.json --focal-size 4097x4 --image-size 8x8 -o out.nrrd",
                   "--focal-size",
                   "from 1 to 4096" });
  rows.push_back({ "slab_size_one",
                   "slab --ct ct.mha --geometry g.json --focal-size 1x4 --image-size 8x8 -o out.nrrd",
                   "--focal-size",
                   "at least 2" });
  rows.push_back({ "slab_size_word",
                   "slab --ct ct.mha --geometry g.json --image-size 8xeight -o out.nrrd",
                   "--image-size",
                   "whole numbers" });
  rows.push_back({ "similarity_slabs_largerthanmemory",
                   "similarity --ct ct.mha --geometry g.json --slabs 4096x4096x4096x4096 --steps 3 -o out.csv",
                   "light slab needs",
                   "MiB are available" });
  rows.push_back({ "similarity_slabs_word",
                   "similarity --ct ct.mha --geometry g.json --slabs 4x4x8 --steps 3 -o out.csv",
                   "--slabs",
                   "NUxNV" });
  rows.push_back({ "phantom_size_zero", "phantom --size 0 -o out.mha", "--size", "" });
  rows.push_back({ "phantom_size_negative", "phantom --size -8 -o out.mha", "--size", "" });
  rows.push_back({ "phantom_size_million", "phantom --size 1000000 -o out.mha", "--size", "" });
  rows.push_back({ "phantom_fov_zero", "phantom --fov 0 -o out.mha", "--fov", "" });
  rows.push_back({ "phantom_fov_nan", "phantom --fov nan -o out.mha", "--fov", "not in range" });
  rows.push_back({ "drr_muwater_nan", drr + "--mu-water nan", "--mu-water", "not in range" });
  rows.push_back({ "slab_muwater_nan",
                   "slab --ct ct.mha --geometry g.json --mu-water nan -o out.nrrd",
                   "--mu-water",
                   "not in range" });
  rows.push_back(
    { "register_steptolerance_nan", regSlab + "--step-tolerance nan", "--step-tolerance", "not in range" });
  rows.push_back({ "evaluate_noise_nan",
                   "evaluate --ct ct.mha --geometry g.json --poses 1 --plastimatch off --noise nan -o out.md",
                   "--noise",
                   "not in range" });
  // Numbers beyond what they can mean, refused where they enter rather than wrapped or replaced.
  for (const std::string gantry : { "1e20", "-400", "nan" })
  {
    rows.push_back({ "geometry_gantry_" + std::string(gantry == "-400"  ? "negative"
                                                      : gantry == "nan" ? "nan"
                                                                        : "huge"),
                     "geometry --sad 1000 --sid 1500 --detector 8x8 --spacing 1 --isocenter 0,0,0 -o out.json "
                     "--gantry " +
                       gantry,
                     "gantry angle",
                     gantry == "nan" ? "finite" : "within [-360, 720]" });
  }
  for (const std::string plane : { "1e308", "nan", "-5" })
  {
    rows.push_back({ "slab_virtualplane_" + std::string(plane == "-5"    ? "negative"
                                                        : plane == "nan" ? "nan"
                                                                         : "huge"),
                     "slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 16x16 -o out.nrrd "
                     "--virtual-plane " +
                       plane,
                     "virtual image plane distance",
                     "must be above 0" });
  }
  rows.push_back({ "phantom_output_nofolder", "phantom -o nofolder/out.mha", "--output", "does not exist" });
  rows.push_back({ "phantom_output_extension", "phantom -o out.png", "--output", "must end in one of" });
  // Thread counts.
  const std::vector<std::pair<std::string, std::string>> threadCommands = {
    { "drr", drr },
    { "slab", "slab --ct ct.mha --geometry g.json -o out.nrrd " },
    { "register", regSlab },
    { "evaluate", "evaluate --ct ct.mha --geometry g.json --slab s.nrrd -o out.md " },
    { "similarity", "similarity --ct ct.mha --geometry g.json -o out.csv " },
  };
  for (const auto & [command, line] : threadCommands)
  {
    for (const auto & [label, count] : std::vector<std::pair<std::string, std::string>>{
           { "zero", "0" }, { "negative", "-3" }, { "huge", "100000" }, { "overflow", "99999999999" } })
    {
      const std::string problem = label == "overflow" ? "" : "from 1 to 1024";
      rows.push_back({ command + "_threads_" + label, line + "--threads " + count, "--threads", problem });
    }
  }
  // The CT region (HU window, CT box) and the region drawn on the radiograph (--roi).
  const std::vector<std::pair<std::string, std::string>> regionCommands = {
    { "drr", drr },
    { "slab", "slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 8x8 -o out.nrrd " },
    { "register", "register --xray pr.mha --geometry g.json -o out.json --ct ct.mha " },
  };
  for (const auto & [command, line] : regionCommands)
  {
    for (const auto & [label, args, subject, problem] : std::vector<std::array<std::string, 4>>{
           { "humin_above", "--hu-min 300 --hu-max 200", "--hu-min 300 / --hu-max 200", "the HU window is empty" },
           { "humin_equal", "--hu-min 200 --hu-max 200", "--hu-min 200", "the HU window is empty" },
           { "humin_nan", "--hu-min nan", "--hu-min", "not a number" },
           { "humax_nan", "--hu-max nan", "--hu-max", "not a number" },
           { "ctbox_outside", "--ct-box 500,500,500,600,600,600", "--ct-box", "the box lies outside the CT" },
           { "ctbox_zero", "--ct-box 0,0,0,0,10,10", "--ct-box", "zero size along x" },
           { "ctbox_inverted", "--ct-box 0,0,10,10,10,0", "--ct-box", "minimum above its maximum along z" },
           { "ctbox_count", "--ct-box 1,2,3", "--ct-box", "expected six numbers" },
           { "ctbox_nan", "--ct-box 0,0,0,10,10,nan", "--ct-box", "not a finite number" },
           { "boxmode_word", "--ct-box 0,0,0,10,10,10 --box-mode outside", "--box-mode", "expected inside or shadow" },
           { "taper_shadow", "--ct-box 0,0,0,10,10,10 --box-taper 2", "--box-taper", "needs a --ct-box with" },
           { "taper_negative", "--ct-box 0,0,0,10,10,10 --box-mode inside --box-taper -1", "--box-taper", "not -1" },
           { "taper_wide",
             "--ct-box 0,0,0,10,10,10 --box-mode inside --box-taper 6",
             "--box-taper",
             "more than half the box's side along x" },
         })
    {
      rows.push_back({ command + "_" + label, line + args, subject, problem });
    }
  }
  const std::string regCT = "register --xray pr.mha --geometry g.json -o out.json --ct ct.mha ";
  rows.push_back({ "register_roi_outside", regCT + "--roi 0,0,100,10", "--roi", "lies outside the 32x24 detector" });
  rows.push_back({ "register_roi_polygonoutside", regCT + "--roi '0,0;40,0;0,10'", "--roi", "lies outside" });
  rows.push_back({ "register_roi_words", regCT + "--roi 1,2,3", "--roi", "expected a rectangle x0,y0,x1,y1" });
  rows.push_back({ "register_roi_count", regCT + "--roi 0,0,10,10 --roi 0,0,5,5", "--roi", "given 2 times" });
  rows.push_back({ "register_roi_empty", regCT + "--roi 0.2,0.2,0.8,0.8", "pr.mha", "leave 0 pixels" });
  rows.push_back({ "register_slab_otherregion",
                   regSlab + "--range 4,4,4,4,4,4 --hu-min 200",
                   "s.nrrd",
                   "computed with no HU window" });
  rows.push_back({ "register_restartrounds_zero", regSlab + "--restart-rounds 0", "--restart-rounds", "" });
  rows.push_back({ "register_restartrounds_huge", regSlab + "--restart-rounds 11", "--restart-rounds", "" });
  rows.push_back({ "register_restartsteps_zero", regSlab + "--restart-steps 0", "--restart-steps", "" });
  rows.push_back({ "register_restartsteps_huge", regSlab + "--restart-steps 5", "--restart-steps", "" });
  rows.push_back({ "register_wholefirst_noregion",
                   regSlab + "--range 4,4,4,4,4,4 --whole-ct-first mi+gc",
                   "--whole-ct-first",
                   "a first registration of the whole CT needs a region" });
  rows.push_back(
    { "register_wholefirst_metric", regCT + "--hu-min 100 --whole-ct-first mi+xx", "--whole-ct-first", "" });
  rows.push_back({ "register_wholefirst_noslab",
                   regSlab + "--range 4,4,4,4,4,4 --hu-min 200 --whole-ct-first mi+gc",
                   "--whole-slab",
                   "needs each view's slab of the whole CT" });
  rows.push_back({ "register_wholeslab_nofirst",
                   regSlab + "--range 4,4,4,4,4,4 --whole-slab s.nrrd",
                   "--whole-ct-first",
                   "serves only a first registration of the whole CT" });
  rows.push_back({ "register_wholeslab_count",
                   regSlab + "--range 4,4,4,4,4,4 --whole-slab s.nrrd --whole-slab s.nrrd",
                   "--whole-slab",
                   "given 2 times" });
  rows.push_back(
    { "drr_slab_otherregion", "drr --slab s.nrrd --geometry g.json -o out.mha --hu-min 200", "s.nrrd", "no CT box" });
  return rows;
}

class BadInput
  : public lfdrr_test::CommandLine
  , public ::testing::WithParamInterface<Row>
{
protected:
  // Makes the good inputs (phantom, geometry) and, lazily, the files the row's arguments name.
  void
  MakeInputs(const std::string & args)
  {
    MakePhantomAndGeometry();
    const std::map<std::string, std::function<void()>> makers = {
      { "unreadable.mha",
        [&] {
          WriteMHA("unreadable.mha", kHeader3D, std::vector<float>(64));
          ::chmod((dir + "/unreadable.mha").c_str(), 0);
        } },
      { "empty.mha", [&] { std::ofstream(dir + "/empty.mha"); } },
      { "truncated.mha", [&] { WriteMHA("truncated.mha", kHeader3D, std::vector<float>(20)); } },
      { "text.mha", [&] { std::ofstream(dir + "/text.mha") << "this is not an image\n"; } },
      { "flat.mha",
        [&] {
          WriteMHA(
            "flat.mha", "ObjectType = Image\nNDims = 2\nDimSize = 4 4\nElementSpacing = 1 1\n", std::vector<float>(16));
        } },
      { "vector.mha",
        [&] {
          WriteMHA("vector.mha", std::string(kHeader3D) + "ElementNumberOfChannels = 3\n", std::vector<float>(192));
        } },
      { "nan.mha",
        [&] {
          std::vector<float> v(64, 0.0f);
          v[10] = std::nanf("");
          v[20] = INFINITY;
          WriteMHA("nan.mha", kHeader3D, v);
        } },
      { "zero.mha",
        [&] {
          WriteMHA("zero.mha",
                   "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 0 1\n",
                   std::vector<float>(64));
        } },
      { "negative.mha",
        [&] {
          WriteMHA("negative.mha",
                   "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 1 -2\n",
                   std::vector<float>(64));
        } },
      { "skew.mha",
        [&] {
          WriteMHA(
            "skew.mha", std::string(kHeader3D) + "TransformMatrix = 1 0 0 0.5 1 0 0 0 1\n", std::vector<float>(64));
        } },
      { "xtruncated.mha", [&] { WriteMHA("xtruncated.mha", kHeader2D, std::vector<float>(100)); } },
      { "xvector.mha",
        [&] {
          WriteMHA(
            "xvector.mha", std::string(kHeader2D) + "ElementNumberOfChannels = 2\n", std::vector<float>(2 * 32 * 24));
        } },
      { "xnan.mha",
        [&] {
          std::vector<float> v(32 * 24, 1.0f);
          v[7] = -INFINITY;
          WriteMHA("xnan.mha", kHeader2D, v);
        } },
      { "xsmall.mha",
        [&] {
          WriteMHA("xsmall.mha",
                   "ObjectType = Image\nNDims = 2\nDimSize = 16 16\nElementSpacing = 8 8\n",
                   std::vector<float>(256, 1.0f));
        } },
      { "pr.mha", [&] { ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0); } },
      { "g90.json",
        [&] {
          ASSERT_EQ(
            Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 32x24 --spacing 8 --ct ct.mha -o g90.json")
              .status,
            0);
        } },
      { "giso.json",
        [&] {
          ASSERT_EQ(Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 32x24 --spacing 8 --isocenter 5,0,0 -o "
                        "giso.json")
                      .status,
                    0);
        } },
      { "pr90.mha",
        [&] {
          ASSERT_EQ(
            Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 32x24 --spacing 8 --ct ct.mha -o .g90.json")
              .status,
            0);
          ASSERT_EQ(Run("drr --ct ct.mha --geometry .g90.json --pose 1,0,0,0,0,0 -o pr90.mha").status, 0);
        } },
      { "mone.mha", [&] { WriteMHA("mone.mha", kHeader2D, std::vector<float>(32 * 24, 1.0f)); } },
      { "mzero.mha", [&] { WriteMHA("mzero.mha", kHeader2D, std::vector<float>(32 * 24, 0.0f)); } },
      { "mpixel.mha",
        [&] {
          std::vector<float> v(32 * 24, 0.0f);
          v[12 * 32 + 16] = 1.0f;
          WriteMHA("mpixel.mha", kHeader2D, v);
        } },
      { "xzero.mha", [&] { WriteMHA("xzero.mha", kHeader2D, std::vector<float>(32 * 24, 0.0f)); } },
      { "ct2.mha", [&] { ASSERT_EQ(Run("phantom --size 48 --fov 380 -o ct2.mha").status, 0); } },
      { "ct3.mha", [&] { ASSERT_EQ(Run("phantom --size 40 -o ct3.mha").status, 0); } },
      { "unreadable.json",
        [&] {
          std::ofstream(dir + "/unreadable.json") << kGeometry;
          ::chmod((dir + "/unreadable.json").c_str(), 0);
        } },
      { "empty.json", [&] { std::ofstream(dir + "/empty.json"); } },
      { "syntax.json", [&] { std::ofstream(dir + "/syntax.json") << "{ \"source\": [0, 0, "; } },
      { "nokey.json",
        [&] { std::ofstream(dir + "/nokey.json") << Replaced(kGeometry, "\"isocenter\"", "\"isocentre\""); } },
      { "wrongtype.json",
        [&] { std::ofstream(dir + "/wrongtype.json") << Replaced(kGeometry, "[0,-1000,0]", "\"0,-1000,0\""); } },
      { "overflow.json",
        [&] { std::ofstream(dir + "/overflow.json") << Replaced(kGeometry, "[0,-1000,0]", "[0,-1e999,0]"); } },
      { "huge.json",
        [&] { std::ofstream(dir + "/huge.json") << Replaced(kGeometry, "[0,-1000,0]", "[1e308,-1e308,1e308]"); } },
      { "inside.json",
        [&] { std::ofstream(dir + "/inside.json") << Replaced(kGeometry, "[0,-1000,0]", "[0,-100,0]"); } },
      { "outside.json",
        [&] {
          std::ofstream(dir + "/outside.json")
            << Replaced(kGeometry, "\"isocenter\":[0,0,0]", "\"isocenter\":[0,400,0]");
        } },
      { "through.json",
        [&] { std::ofstream(dir + "/through.json") << Replaced(kGeometry, "[-124,500,92]", "[-124,-1000,92]"); } },
      { "zerosize.json", [&] { std::ofstream(dir + "/zerosize.json") << Replaced(kGeometry, "[32,24]", "[0,24]"); } },
      { "bigdetector.json",
        [&] { std::ofstream(dir + "/bigdetector.json") << Replaced(kGeometry, "[32,24]", "[1000000,1000000]"); } },
      { "skewuv.json",
        [&] { std::ofstream(dir + "/skewuv.json") << Replaced(kGeometry, "\"v\":[0,0,-1]", "\"v\":[0.6,0,-0.8]"); } },
      { "other.json",
        [&] {
          ASSERT_EQ(Run("geometry --sad 900 --sid 1500 --detector 32x24 --spacing 8 --ct ct.mha -o other.json").status,
                    0);
        } },
      { "s.nrrd", [&] { MakeSlab("s.nrrd"); } },
      { "sempty.nrrd", [&] { std::ofstream(dir + "/sempty.nrrd"); } },
      { "s3d.nrrd", [&] { ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o s3d.nrrd").status, 0); } },
      { "struncated.nrrd",
        [&] {
          MakeSlab(".good.nrrd");
          const std::string text = lfdrr_test::ReadText(dir + "/.good.nrrd");
          std::ofstream(dir + "/struncated.nrrd", std::ios::binary) << text.substr(0, text.size() - 100);
          std::remove((dir + "/.good.nrrd").c_str());
        } },
      { "snan.nrrd",
        [&] {
          MakeSlab(".good.nrrd");
          std::string  text = lfdrr_test::ReadText(dir + "/.good.nrrd");
          const float  nan = std::nanf("");
          const size_t at = text.find("\n\n") + 2 + 4 * 17;
          std::memcpy(&text[at], &nan, sizeof(nan));
          std::ofstream(dir + "/snan.nrrd", std::ios::binary) << text;
          std::remove((dir + "/.good.nrrd").c_str());
        } },
      { "sbadheader.nrrd",
        [&] {
          // The header's slab geometry says 5 focal samples per side where the data hold 4.
          MakeSlab(".good.nrrd");
          const std::string text = lfdrr_test::ReadText(dir + "/.good.nrrd");
          std::ofstream(dir + "/sbadheader.nrrd", std::ios::binary)
            << Replaced(text, "\"size\":[4,4,", "\"size\":[5,4,");
          std::remove((dir + "/.good.nrrd").c_str());
        } },
    };
    for (const auto & [file, make] : makers)
    {
      if (args.find(file) != std::string::npos)
      {
        make();
      }
    }
    ASSERT_TRUE(lfdrr_test::Exists(dir + "/ct.mha"));
  }

  void
  MakeSlab(const std::string & name)
  {
    ASSERT_EQ(
      Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 20x20 --range 4,4,4,4,4,4 -o " + name)
        .status,
      0);
  }
};

TEST_P(BadInput, IsRefused)
{
  const Row & row = GetParam();
  MakeInputs(row.args);
  // Permissions do not stop root: run the unreadable rows as nobody, in a folder nobody may write.
  lfdrr_test::RunOptions options;
  if (row.args.find("unreadable") != std::string::npos && ::geteuid() == 0)
  {
    ::chmod(dir.c_str(), 0777);
    options.asUser = 65534;
    if (lfdrr_test::RunProgram({ "test", "-x", LFDRR_EXECUTABLE, "-a", "-r", dir + "/ct.mha" }, options) != 0)
    {
      GTEST_SKIP() << "running as root, and nobody cannot reach lfdrr or this folder to be refused a file";
    }
  }
  ExpectRefused(row.args, row.subject, row.problem, options);
}

INSTANTIATE_TEST_SUITE_P(Matrix, BadInput, ::testing::ValuesIn(Matrix()),
                         [](const ::testing::TestParamInfo<Row> & info) { return info.param.name; });
} // namespace
