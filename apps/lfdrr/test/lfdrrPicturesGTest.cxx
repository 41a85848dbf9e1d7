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
// The VTK pictures of lfdrr (show-geometry, similarity --plot, evaluate --plot, register --review), made on the
// built-in phantom under xvfb-run (software GL) and read back with ITK: each must show what it says, in the expected
// regions and colours, and bad input must be refused with one line.
#include "lfdrrCommandLineTest.h"

#include "itkImageFileReader.h"
#include "itkRGBPixel.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>

namespace
{
using RGBImageType = itk::Image<itk::RGBPixel<unsigned char>, 2>;

RGBImageType::Pointer
ReadPNG(const std::string & path)
{
  return itk::ReadImage<RGBImageType>(path);
}

// The picture's colours, as lfdrrShowGeometryCommand.cxx and lfdrrVTK.cxx (PlotColor) define them.
struct Color
{
  double r, g, b;
};
constexpr Color Focal{ 0.9 * 255, 0.1 * 255, 0.1 * 255 };
constexpr Color Virtual{ 0.1 * 255, 0.8 * 255, 0.2 * 255 };
constexpr Color Effective{ 0.2 * 255, 0.4 * 255, 255 };
constexpr Color Detector{ 255, 0.85 * 255, 0 };
constexpr Color Ray{ 0, 0.9 * 255, 0.9 * 255 };
constexpr Color Series0{ 31, 119, 180 };
constexpr Color Series1{ 255, 127, 14 };

// Pixels in [x0, x1) x [y0, y1) (fractions of the width and height, y from the top) for which `test` holds.
template <typename TTest>
std::size_t
Count(const RGBImageType * image, double x0, double x1, double y0, double y1, TTest test)
{
  const auto  size = image->GetLargestPossibleRegion().GetSize();
  std::size_t n = 0;
  for (auto y = static_cast<itk::IndexValueType>(y0 * size[1]); y < static_cast<itk::IndexValueType>(y1 * size[1]); ++y)
  {
    for (auto x = static_cast<itk::IndexValueType>(x0 * size[0]); x < static_cast<itk::IndexValueType>(x1 * size[0]);
         ++x)
    {
      n += test(image->GetPixel({ { x, y } }));
    }
  }
  return n;
}

auto
Near(const Color & c, double tolerance = 30.0)
{
  return [c, tolerance](const itk::RGBPixel<unsigned char> & p) {
    return std::abs(p[0] - c.r) <= tolerance && std::abs(p[1] - c.g) <= tolerance && std::abs(p[2] - c.b) <= tolerance;
  };
}

// The lit ivory bone surface: bright and warm (blue well below red), unlike the grey DRR and CT box, the cyan
// rays, the plane colours and the dark background.
bool
IsBone(const itk::RGBPixel<unsigned char> & p)
{
  return p[0] > 90 && p[1] > 80 && p[2] > 40 && p[2] < 0.9 * p[0] && p[0] + 40 >= p[1];
}

// The DRR's grey levels on the detector.
bool
IsGrey(const itk::RGBPixel<unsigned char> & p)
{
  return p[0] > 60 && std::abs(p[0] - p[1]) <= 2 && std::abs(p[0] - p[2]) <= 2;
}

// Mean x (fraction of the width) of the bone pixels above the legend.
double
BoneCentroidX(const RGBImageType * image)
{
  const auto size = image->GetLargestPossibleRegion().GetSize();
  double     sum = 0.0, n = 0.0;
  for (itk::IndexValueType y = 0; y < static_cast<itk::IndexValueType>(0.85 * size[1]); ++y)
  {
    for (itk::IndexValueType x = 0; x < static_cast<itk::IndexValueType>(size[0]); ++x)
    {
      if (IsBone(image->GetPixel({ { x, y } })))
      {
        sum += x;
        n += 1.0;
      }
    }
  }
  return n > 0 ? sum / n / size[0] : -1.0;
}

// The command-line fixture, running lfdrr under a virtual X server unless a display is given (`display`
// set: that DISPLAY, without xvfb-run).
class Pictures : public lfdrr_test::CommandLine
{
protected:
  static lfdrr_test::RunOptions
  Display(const char * display)
  {
    lfdrr_test::RunOptions options;
    const char *           current = std::getenv("DISPLAY");
    if (display != nullptr)
    {
      options.environment = { { "DISPLAY", display } };
    }
    else if (current == nullptr || *current == '\0')
    {
      options.launcher = { LFDRR_XVFB_RUN, "-a", "-s", "-screen 0 1280x1024x24" };
    }
    return options;
  }

  lfdrr_test::Result
  Run(const std::string & args, const char * display = nullptr) const
  {
    return CommandLine::Run(args, Display(display));
  }

  void
  MakePhantomAndGeometry() const
  {
    ASSERT_EQ(Run("phantom --size 64 -o ct.mha").status, 0);
    ASSERT_EQ(
      Run("geometry --sad 1000 --sid 1500 --gantry 0 --detector 48x48 --spacing 6 --ct ct.mha -o g.json").status, 0);
  }

  void
  ExpectRefused(const std::string & args, const std::string & subject, const std::string & problem,
                const char * display = nullptr) const
  {
    CommandLine::ExpectRefused(args, subject, problem, Display(display));
  }
};
} // namespace

TEST_F(Pictures, SceneShowsBonePlanesDetectorAndRays)
{
  MakePhantomAndGeometry();
  const auto r = Run("show-geometry --ct ct.mha --geometry g.json --size 600x400 -o scene.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto image = ReadPNG(dir + "/scene.png");
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[0], 600u);
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[1], 400u);
  // The isocenter is in the middle of the picture: the phantom's bones fill much of the central box.
  const std::size_t centre = Count(image, 0.45, 0.55, 0.4, 0.6, IsBone);
  EXPECT_GT(centre, 0.2 * 60 * 80) << "bone pixels in the centre";
  // Each outline's colour, above the legend (white text at the bottom left).
  for (const auto & [name, color] : { std::make_pair("focal", Focal),
                                      std::make_pair("virtual", Virtual),
                                      std::make_pair("effective", Effective),
                                      std::make_pair("detector", Detector),
                                      std::make_pair("ray", Ray) })
  {
    EXPECT_GT(Count(image, 0.0, 1.0, 0.0, 0.85, Near(color)), 40u) << name;
  }
  // The DRR's grey levels on the detector, right of the centre (the detector is beyond the CT, seen from its side;
  // without the DRR it would show the dark background through the blue effective plane).
  EXPECT_GT(Count(image, 0.55, 1.0, 0.0, 0.85, IsGrey), 300u);
  // The background dominates the corners: nothing drawn beyond the scene.
  EXPECT_LT(Count(image, 0.0, 0.05, 0.0, 0.05, IsBone), 10u);
}

TEST_F(Pictures, SceneFollowsThePoseAndTheThreshold)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("show-geometry --ct ct.mha --geometry g.json --size 600x400 -o nominal.png").status, 0);
  // ty moves the CT along the beam, towards the detector: to the right in the picture.
  ASSERT_EQ(Run("show-geometry --ct ct.mha --geometry g.json --size 600x400 --pose 0,150,0,0,0,0 -o moved.png").status,
            0);
  const double nominal = BoneCentroidX(ReadPNG(dir + "/nominal.png"));
  const double moved = BoneCentroidX(ReadPNG(dir + "/moved.png"));
  ASSERT_GT(nominal, 0.0);
  ASSERT_GT(moved, 0.0);
  EXPECT_GT(moved - nominal, 0.04) << nominal << " -> " << moved;
  // Above every voxel: no surface, a warning, and the centre left without bone.
  const auto r = Run("show-geometry --ct ct.mha --geometry g.json --size 600x400 --threshold 5000 -o none.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("no voxel reaches 5000 HU"), std::string::npos) << r.err;
  EXPECT_LT(Count(ReadPNG(dir + "/none.png"), 0.45, 0.55, 0.4, 0.6, IsBone), 0.02 * 60 * 80);
}

TEST_F(Pictures, SceneDrawsAComputedSlab)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 16x16 -o s.nrrd").status, 0);
  const auto r = Run("show-geometry --ct ct.mha --geometry g.json --slab s.nrrd --size 500x400 -o scene.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto image = ReadPNG(dir + "/scene.png");
  for (const auto & color : { Focal, Virtual, Effective })
  {
    EXPECT_GT(Count(image, 0.0, 1.0, 0.0, 0.85, Near(color)), 40u);
  }
}

TEST_F(Pictures, SimilarityPlotHasACurvePerMethod)
{
  MakePhantomAndGeometry();
  const auto r = Run("similarity --ct ct.mha --geometry g.json --slabs 6x6x32x32 --steps 7 -o c.csv --plot c.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto image = ReadPNG(dir + "/c.png");
  // 10 curves x 2 metrics in 5 columns of 300 and 4 rows of 260 pixels.
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[0], 1500u);
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[1], 1040u);
  const auto white = [](const itk::RGBPixel<unsigned char> & p) { return p[0] > 245 && p[1] > 245 && p[2] > 245; };
  EXPECT_GT(Count(image, 0, 1, 0, 1, white), 0.6 * 1500 * 1040);
  // The ray-cast and the light-field lines, in each quarter of the grid (both metrics, left and right).
  for (const auto & [x0, y0] :
       { std::make_pair(0.0, 0.0), std::make_pair(0.5, 0.0), std::make_pair(0.0, 0.5), std::make_pair(0.5, 0.5) })
  {
    EXPECT_GT(Count(image, x0, x0 + 0.5, y0, y0 + 0.5, Near(Series0, 40)), 100u) << x0 << "," << y0;
    EXPECT_GT(Count(image, x0, x0 + 0.5, y0, y0 + 0.5, Near(Series1, 40)), 100u) << x0 << "," << y0;
  }
}

TEST_F(Pictures, EvaluatePlotHasPointsAndBars)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 48x48 -o s.nrrd").status, 0);
  const auto r = Run("evaluate --ct ct.mha --geometry g.json --slab s.nrrd --poses 2 --methods lf --metrics mi,cc "
                     "--plastimatch off -o t.md --plot e.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto image = ReadPNG(dir + "/e.png");
  // Left: xi per case, a point series per group; right: the median times as bars of the same colours.
  for (const auto & color : { Series0, Series1 })
  {
    EXPECT_GT(Count(image, 0.0, 0.5, 0.0, 1.0, Near(color, 40)), 30u);
    EXPECT_GT(Count(image, 0.5, 1.0, 0.0, 1.0, Near(color, 40)), 200u);
  }
}

// The capture range protocol's plot: the success rate against the initial mTRE, a line per group, two panels.
TEST_F(Pictures, EvaluateCaptureRangePlot)
{
  MakePhantomAndGeometry();
  const std::string range = " --range 8,8,8,6,6,6";
  ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 8x8 --image-size 48x48 -o s.nrrd" + range).status, 0);
  const auto r = Run("evaluate --ct ct.mha --geometry g.json --slab s.nrrd --poses 2 --starts 4 --start-mtre 0:4 "
                     "--methods lf --metrics mi --plastimatch off -o t.md --plot c.png" +
                     range);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto image = ReadPNG(dir + "/c.png");
  // Left: success < 2 mm, right: < 1 mm; the one group's line in the first series' colour in each, nothing in
  // the second's.
  EXPECT_GT(Count(image, 0.0, 0.5, 0.0, 1.0, Near(Series0, 40)), 30u);
  EXPECT_GT(Count(image, 0.5, 1.0, 0.0, 1.0, Near(Series0, 40)), 30u);
  EXPECT_EQ(Count(image, 0.0, 1.0, 0.0, 1.0, Near(Series1, 40)), 0u);
}

TEST_F(Pictures, BadInputIsRefusedWithOneLine)
{
  MakePhantomAndGeometry();
  ExpectRefused("show-geometry --ct missing.mha --geometry g.json -o s.png", "missing.mha", "");
  {
    std::ofstream(dir + "/syntax.json") << "{ \"source\": [0, 0, ";
  }
  ExpectRefused("show-geometry --ct ct.mha --geometry syntax.json -o s.png", "syntax.json", "invalid JSON");
  ExpectRefused("show-geometry --ct ct.mha --geometry g.json -o s.jpg", "--output", ".png");
  ExpectRefused("show-geometry --ct ct.mha --geometry g.json --pose 1,2 -o s.png", "--pose", "expected 6");
  ExpectRefused("similarity --ct ct.mha --geometry g.json -o c.csv --plot c.tif", "--plot", ".png");
  // Without an X display: one line saying so, rather than VTK aborting.
  ExpectRefused("show-geometry --ct ct.mha --geometry g.json -o s.png", "display", "xvfb-run", "");
  ExpectRefused(
    "show-geometry --ct ct.mha --geometry g.json -o s.png", ":12345", "cannot open the X display", ":12345");
  ExpectRefused("similarity --ct ct.mha --geometry g.json -o c.csv --plot c.png", "display", "xvfb-run", "");
}

// register --review: a row of six panels per view at the documented size, the checkerboard's squares taken from the
// radiograph's panel and the registered DRR's, the edges in their colour on the edges' panel only, a registered
// difference mostly white (the centre of its diverging scale).
TEST_F(Pictures, RegisterWritesTheReviewSheet)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(
    Run("geometry --sad 1000 --sid 1500 --gantry 90 --detector 48x48 --spacing 6 --ct ct.mha -o lat.json").status, 0);
  const std::string pose = " --pose 2,0,-3,0,0,1.5";
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json --geometry lat.json" + pose + " -o ap.mha -o lat.mha").status, 0);
  const auto r = Run("register --xray ap.mha --geometry g.json --xray lat.mha --geometry lat.json --ct ct.mha "
                     "-o r.json --review sheet.png --review-square 8");
  ASSERT_TRUE(r.status == 0 || r.status == 4) << r.err; // 4: a weak answer, still written
  // Lines under the rows: the pose, the status, a line per reason, the couch.
  const auto        result = nlohmann::json::parse(lfdrr_test::ReadText(dir + "/r.json"));
  const std::size_t lines = 3 + result["status_reasons"].size();
  const auto        image = ReadPNG(dir + "/sheet.png");
  const auto        size = image->GetLargestPossibleRegion().GetSize();
  // 6 panels of 256 and 7 gaps of 12; 12 + 2 rows of (26 + 20 + 256 + 12) + 18 per line + 12.
  EXPECT_EQ(size[0], 6u * 256u + 7u * 12u);
  EXPECT_EQ(size[1], 12u + 2u * (26u + 20u + 256u + 12u) + 18u * lines + 12u);
  // Panel p of row k starts at x = 12 + p * 268, y = 12 + k * 314 + 46; a detector pixel is 256 / 48 panel pixels.
  auto at = [&](int row, int panel, double i, double j) {
    const itk::IndexValueType x = 12 + panel * 268 + static_cast<itk::IndexValueType>((i + 0.5) * 256.0 / 48.0);
    const itk::IndexValueType y = 12 + row * 314 + 46 + static_cast<itk::IndexValueType>((j + 0.5) * 256.0 / 48.0);
    return image->GetPixel({ { x, y } });
  };
  for (int row = 0; row < 2; ++row)
  {
    // Inside 8-pixel squares (away from their edges and the letters): (1, 1) and (3, 1) are the radiograph's, (2, 1)
    // and (1, 2) the registered DRR's.
    for (const auto & [i, j] : { std::make_pair(11.0, 11.0), std::make_pair(27.0, 13.0) })
    {
      EXPECT_EQ(at(row, 5, i, j), at(row, 0, i, j)) << row << ": " << i << "," << j;
    }
    for (const auto & [i, j] : { std::make_pair(19.0, 11.0), std::make_pair(11.0, 20.0) })
    {
      EXPECT_EQ(at(row, 5, i, j), at(row, 2, i, j)) << row << ": " << i << "," << j;
    }
    // Grey panels are grey; the difference of a registered pair is near its white centre.
    std::size_t coloured = 0, white = 0, edges = 0, edgesElsewhere = 0;
    for (double j = 4; j < 44; j += 1.0)
    {
      for (double i = 4; i < 44; i += 1.0)
      {
        for (int panel : { 0, 1, 2, 5 })
        {
          const auto p = at(row, panel, i, j);
          coloured += !(p[0] == p[1] && p[1] == p[2]);
          edgesElsewhere += Near({ 40, 255, 40 }, 10)(p);
        }
        const auto d = at(row, 3, i, j);
        white += d[0] > 200 && d[1] > 200 && d[2] > 200;
        edges += Near({ 40, 255, 40 }, 10)(at(row, 4, i, j));
      }
    }
    EXPECT_LT(coloured, 40u) << row; // the letters' and the scale bar's pixels only
    EXPECT_EQ(edgesElsewhere, 0u) << row;
    EXPECT_GT(white, 0.8 * 40 * 40) << row;
    EXPECT_GT(edges, 40u) << row;
  }
}

// A --review that cannot be written is refused before the registration runs, naming the option, and nothing is
// written (not even RESULT.json).
TEST_F(Pictures, BadReviewPathIsRefused)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o x.mha").status, 0);
  const std::string args = "register --xray x.mha --geometry g.json --ct ct.mha -o r.json ";
  ExpectRefused(args + "--review missing/sheet.png", "--review", "missing");
  ExpectRefused(args + "--review sheet.jpg", "--review", ".png");
  ExpectRefused(args + "--review-square 8", "--review-square", "only with --review");
  ExpectRefused(args + "--review sheet.png --review-square 0", "--review-square", "");
  ExpectRefused(args + "--review sheet.png", "display", "xvfb-run", "");
}
