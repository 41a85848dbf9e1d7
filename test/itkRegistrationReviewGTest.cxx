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
// The review sheet's computations (RegistrationReview) against hand-computed values and ITK's own classes.
#include "itkRegistrationReview.h"
#include "lfdrrTestUtilities.h"

#include "itkCheckerBoardImageFilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

namespace
{
using Review = itk::RegistrationReview;
using ImageType = Review::ImageType;

ImageType::Pointer
MakeImage(unsigned int nx, unsigned int ny, const std::function<float(unsigned int, unsigned int)> & value)
{
  auto                image = ImageType::New();
  ImageType::SizeType size;
  size[0] = nx;
  size[1] = ny;
  image->SetRegions(size);
  image->Allocate();
  for (unsigned int j = 0; j < ny; ++j)
  {
    for (unsigned int i = 0; i < nx; ++i)
    {
      image->GetBufferPointer()[j * nx + i] = value(i, j);
    }
  }
  return image;
}

itk::ProjectionGeometry::Pointer
Conventional(double sad, double sid, double gantry, unsigned int n = 256, double spacing = 0.8)
{
  itk::ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  return itk::ProjectionGeometry::FromConventional(
    sad, sid, gantry, iso, { { n, n } }, itk::ProjectionGeometry::SpacingType(spacing));
}
} // namespace

// Zero mean, unit standard deviation over the pixels used, the same map applied to the others: by hand, row 0 is
// 1, 2, 3, 4 (mean 2.5, sd sqrt(1.25)) and row 1, left out, 100.
TEST(RegistrationReview, NormaliseOverThePixelsUsed)
{
  const auto            image = MakeImage(4, 2, [](unsigned int i, unsigned int j) { return j ? 100.0f : i + 1.0f; });
  const Review::UseType use = { 1, 1, 1, 1, 0, 0, 0, 0 };
  const auto            n = Review::Normalise(image, use);
  const double          sd = std::sqrt(1.25);
  for (unsigned int i = 0; i < 4; ++i)
  {
    EXPECT_NEAR(n->GetBufferPointer()[i], (i + 1.0 - 2.5) / sd, 1e-6) << i;
    EXPECT_NEAR(n->GetBufferPointer()[4 + i], (100.0 - 2.5) / sd, 1e-4) << i;
  }
  // Every pixel used (an empty use): mean 0, sd 1 over all eight.
  const auto all = Review::Normalise(image, {});
  double     sum = 0.0, squares = 0.0;
  for (unsigned int k = 0; k < 8; ++k)
  {
    sum += all->GetBufferPointer()[k];
    squares += all->GetBufferPointer()[k] * all->GetBufferPointer()[k];
  }
  EXPECT_NEAR(sum / 8.0, 0.0, 1e-6);
  EXPECT_NEAR(squares / 8.0, 1.0, 1e-6);
  // A constant image is 0 where used; a use of the wrong size or of no pixel is refused.
  const auto flat = Review::Normalise(MakeImage(4, 2, [](unsigned int, unsigned int) { return 7.0f; }), {});
  EXPECT_EQ(flat->GetBufferPointer()[3], 0.0f);
  EXPECT_NE(lfdrr_test::Refusal([&] {
              Review::Normalise(image, { 1, 1 });
            }).find("mask has 2 pixels"),
            std::string::npos);
  EXPECT_NE(lfdrr_test::Refusal([&] { Review::Normalise(image, Review::UseType(8, 0)); }).find("no pixel"),
            std::string::npos);
}

// The difference of an image and itself, or of an image and any positive affine copy of it, is zero; pixels left
// out are exactly 0; a sign flip gives twice the normalised image.
TEST(RegistrationReview, DifferenceOfTheSameImageIsZero)
{
  const auto image =
    MakeImage(16, 12, [](unsigned int i, unsigned int j) { return std::sin(0.3f * i) + 0.1f * j * j; });
  const auto copy = MakeImage(
    16, 12, [&](unsigned int i, unsigned int j) { return 3.0f * image->GetBufferPointer()[j * 16 + i] + 5.0f; });
  Review::UseType use(16 * 12, 1);
  use[5] = use[100] = 0;
  for (const auto * other : { image.GetPointer(), copy.GetPointer() })
  {
    const auto d = Review::Difference(image, other, use);
    for (std::size_t k = 0; k < use.size(); ++k)
    {
      EXPECT_NEAR(d->GetBufferPointer()[k], 0.0f, 1e-5) << k;
    }
  }
  image->GetBufferPointer()[5] = 1e6f; // left out: changes neither the normalisation nor the difference
  const auto negative =
    MakeImage(16, 12, [&](unsigned int i, unsigned int j) { return -image->GetBufferPointer()[j * 16 + i]; });
  const auto d = Review::Difference(image, negative, use);
  const auto n = Review::Normalise(image, use);
  EXPECT_EQ(d->GetBufferPointer()[5], 0.0f);
  for (std::size_t k = 0; k < use.size(); ++k)
  {
    if (use[k])
    {
      EXPECT_NEAR(d->GetBufferPointer()[k], 2.0f * n->GetBufferPointer()[k], 1e-5) << k;
    }
  }
  EXPECT_NE(lfdrr_test::Refusal([&] {
              Review::Difference(image, MakeImage(4, 4, [](auto, auto) { return 0.0f; }), {});
            }).find("differ in size"),
            std::string::npos);
}

// Squares of the given size: the same pixels as ITK's CheckerBoardImageFilter where the size divides the image, and
// by hand where it does not.
TEST(RegistrationReview, CheckerboardSquaresAreExact)
{
  const auto a = MakeImage(40, 24, [](unsigned int i, unsigned int j) { return 1.0f + i + 100.0f * j; });
  const auto b = MakeImage(40, 24, [](unsigned int i, unsigned int j) { return -1.0f - i - 100.0f * j; });
  const auto mine = Review::Checkerboard(a, b, 8);
  auto       itkBoard = itk::CheckerBoardImageFilter<ImageType>::New();
  itkBoard->SetInput1(a);
  itkBoard->SetInput2(b);
  itk::CheckerBoardImageFilter<ImageType>::PatternArrayType pattern;
  pattern[0] = 5;
  pattern[1] = 3;
  itkBoard->SetCheckerPattern(pattern);
  itkBoard->Update();
  for (std::size_t k = 0; k < 40 * 24; ++k)
  {
    ASSERT_EQ(mine->GetBufferPointer()[k], itkBoard->GetOutput()->GetBufferPointer()[k]) << k;
  }
  // 7-pixel squares on 40 x 24, by hand: square (i / 7, j / 7), a where the sum is even; the last column of squares
  // (35-39, 35 / 7 = 5) and the last row (21-23, 21 / 7 = 3) are cut short.
  const auto board = Review::Checkerboard(a, b, 7);
  auto       fromA = [&](unsigned int i, unsigned int j) { return board->GetBufferPointer()[j * 40 + i] > 0.0f; };
  EXPECT_TRUE(fromA(0, 0));
  EXPECT_TRUE(fromA(6, 6));
  EXPECT_FALSE(fromA(7, 0));
  EXPECT_FALSE(fromA(0, 7));
  EXPECT_TRUE(fromA(7, 7));
  EXPECT_FALSE(fromA(39, 0));
  EXPECT_FALSE(fromA(39, 20)); // square (5, 2)
  EXPECT_TRUE(fromA(39, 21));  // square (5, 3)
  EXPECT_FALSE(fromA(34, 21)); // square (4, 3)
  EXPECT_NE(lfdrr_test::Refusal([&] { Review::Checkerboard(a, b, 0); }).find("at least 1 pixel"), std::string::npos);
  EXPECT_EQ(Review::DefaultCheckerboardSquare(*Conventional(1000, 1500, 0, 256)), 32u);
  EXPECT_EQ(Review::DefaultCheckerboardSquare(*Conventional(1000, 1500, 0, 48)), 6u);
  EXPECT_EQ(Review::DefaultCheckerboardSquare(*Conventional(1000, 1500, 0, 16)), 4u);
}

// A vertical step between columns 15 and 16 (0 left, 1 right): Canny's edge is one column at the step, in every
// row, and nowhere else; a flat image has none.
TEST(RegistrationReview, EdgesOfAStepLieAtTheStep)
{
  for (const float high : { 1.0f, 250.0f })
  {
    const auto step = MakeImage(48, 32, [high](unsigned int i, unsigned int) { return i >= 16 ? high : 0.0f; });
    step->SetSpacing(itk::Vector<double, 2>(7.0)); // the edges are found in pixels, whatever the spacing
    const auto             edges = Review::Edges(step);
    std::size_t            elsewhere = 0;
    std::set<unsigned int> columns;
    for (unsigned int j = 0; j < 32; ++j)
    {
      unsigned int inRow = 0;
      for (unsigned int i = 0; i < 48; ++i)
      {
        if (edges->GetBufferPointer()[j * 48 + i])
        {
          ++inRow;
          columns.insert(i);
          elsewhere += (i != 15 && i != 16);
        }
      }
      EXPECT_EQ(inRow, 1u) << "row " << j << ", step height " << high;
    }
    EXPECT_EQ(elsewhere, 0u) << high;
    EXPECT_EQ(columns.size(), 1u) << high;
  }
  const auto flat = Review::Edges(MakeImage(16, 16, [](unsigned int, unsigned int) { return 3.0f; }));
  EXPECT_EQ(std::count(flat->GetBufferPointer(), flat->GetBufferPointer() + 256, 1), 0);
}

// The letters at the borders, from u (right), -u (left), v (bottom), -v (top) in LPS.
TEST(RegistrationReview, OrientationLettersFromTheDetectorAxes)
{
  auto expect = [](const itk::ProjectionGeometry & g,
                   const char *                    left,
                   const char *                    right,
                   const char *                    top,
                   const char *                    bottom,
                   const char *                    what) {
    const auto o = Review::OrientationOf(g);
    EXPECT_EQ(o.left, left) << what;
    EXPECT_EQ(o.right, right) << what;
    EXPECT_EQ(o.top, top) << what;
    EXPECT_EQ(o.bottom, bottom) << what;
  };
  // AP (u = (1, 0, 0), v = (0, 0, -1)): as a radiograph is read, the patient's right on the viewer's left.
  expect(*Conventional(1000, 1500, 0), "R", "L", "H", "F", "AP");
  // Gantry 90 (source on the patient's left, u = (0, 1, 0)): posterior on the right.
  expect(*Conventional(1000, 1500, 90), "A", "P", "H", "F", "left lateral");
  expect(*Conventional(1000, 1500, 270), "P", "A", "H", "F", "right lateral");
  expect(*Conventional(1000, 1500, 180), "L", "R", "H", "F", "PA");
  // Oblique: two letters from 0.25 on (sin 20 degrees = 0.34), the dominant one at 10 degrees (0.17).
  expect(*Conventional(1000, 1500, 45), "RA", "LP", "H", "F", "45 degrees");
  expect(*Conventional(1000, 1500, 20), "RA", "LP", "H", "F", "20 degrees");
  expect(*Conventional(1000, 1500, 10), "R", "L", "H", "F", "10 degrees");
  expect(*Conventional(1000, 1500, 70), "AR", "PL", "H", "F", "70 degrees");
  // The detector flipped (u = (-1, 0, 0), v = (0, 0, 1), the same plane): every letter swaps sides.
  auto       flipped = Conventional(1000, 1500, 0);
  const auto u = flipped->GetDetectorU(), v = flipped->GetDetectorV();
  const auto far = flipped->GetPixelCenter(255, 255);
  flipped->SetDetectorU(-u);
  flipped->SetDetectorV(-v);
  flipped->SetDetectorOrigin(far);
  flipped->Validate();
  expect(*flipped, "L", "R", "F", "H", "flipped");
  // Near the long axis, the components across it under 0.25 (of the length): one letter.
  itk::ProjectionGeometry::VectorType d;
  d[0] = 0.1;
  d[1] = -0.2;
  d[2] = 0.9;
  EXPECT_EQ(Review::DirectionLetters(d), "H");
  d[1] = -0.3;
  EXPECT_EQ(Review::DirectionLetters(d), "HA");
  EXPECT_NE(lfdrr_test::Refusal([] {
              Review::DirectionLetters(itk::ProjectionGeometry::VectorType(0.0));
            }).find("no orientation letters"),
            std::string::npos);
}

// 10 mm at the isocenter, by hand: the magnification SID / SAD over the spacing along u.
TEST(RegistrationReview, ScaleBarAtTheIsocenter)
{
  // 1500 / 1000 = 1.5: 10 mm at the isocenter is 15 mm on the detector, 18.75 pixels of 0.8 mm.
  EXPECT_NEAR(Review::ScaleBarPixels(*Conventional(1000, 1500, 0, 256, 0.8)), 18.75, 1e-9);
  // Gantry 90, SAD 800, SID 1200, 0.4 mm columns (0.5 mm rows): 10 * 1.5 / 0.4 = 37.5; 25 mm: 93.75.
  itk::ProjectionGeometry::PointType iso;
  iso[0] = 10.0;
  iso[1] = -20.0;
  iso[2] = 30.0;
  itk::ProjectionGeometry::SpacingType spacing;
  spacing[0] = 0.4;
  spacing[1] = 0.5;
  const auto lateral = itk::ProjectionGeometry::FromConventional(800, 1200, 90, iso, { { 300, 200 } }, spacing);
  EXPECT_NEAR(Review::ScaleBarPixels(*lateral), 37.5, 1e-9);
  EXPECT_NEAR(Review::ScaleBarPixels(*lateral, 25.0), 93.75, 1e-9);
  // The isocenter moved across the beam stays in the plane at SAD: the same bar.
  auto shifted = Conventional(1000, 1500, 0, 256, 0.8);
  auto p = shifted->GetIsocenter();
  p[0] += 40.0;
  shifted->SetIsocenter(p);
  EXPECT_NEAR(Review::ScaleBarPixels(*shifted), 18.75, 1e-9);
  // The gantry angle back from the geometry.
  for (double gantry : { 0.0, 45.0, 90.0, 180.0, 270.0, 359.0 })
  {
    EXPECT_NEAR(Review::GantryAngle(*Conventional(1000, 1500, gantry)), gantry, 1e-9) << gantry;
  }
  EXPECT_NEAR(Review::GantryAngle(*Conventional(1000, 1500, -90)), 270.0, 1e-9);
}

// A markers registration's marks on a panel: rings about the detections, crosses about the projections, the moved
// marker's flagged; the detector points mapped through the panel's scale (a 40 x 20 detector on a 160 x 80 panel:
// 4 panel pixels a detector pixel, detector (i, j) at panel (4 i + 1.5, 4 j + 1.5)).
TEST(RegistrationReview, MarksOnAScaledPanel)
{
  using Review = itk::RegistrationReview;
  itk::MarkerRegistration::Result result;
  result.markers.resize(3);
  // Marker 0: found and predicted in both views; marker 1 moved, found in view 0 only; marker 2 seen in view 1 only.
  result.markers[0].found = { itk::MarkerRegistration::PixelType{ { 10.0, 5.0 } }, std::nullopt };
  result.markers[0].predicted = { itk::MarkerRegistration::PixelType{ { 10.0, 5.0 } },
                                  itk::MarkerRegistration::PixelType{ { 3.0, 3.0 } } };
  result.markers[1].found = { itk::MarkerRegistration::PixelType{ { 25.0, 12.5 } }, std::nullopt };
  result.markers[1].predicted = { itk::MarkerRegistration::PixelType{ { 30.0, 10.0 } }, std::nullopt };
  result.markers[1].moved = true;
  result.markers[2].found = { std::nullopt, std::nullopt };
  result.markers[2].predicted = { std::nullopt, itk::MarkerRegistration::PixelType{ { 1.0, 1.0 } } };
  const auto marks = Review::Marks(result, 0);
  ASSERT_EQ(marks.size(), 2u); // marker 2 has nothing on view 0
  EXPECT_FALSE(marks[0].moved);
  EXPECT_TRUE(marks[1].moved);
  EXPECT_EQ(Review::Marks(result, 1).size(), 2u);

  const auto                                                    pixels = Review::MarkPixels(marks, 40, 20, 160, 80);
  std::map<std::pair<int, int>, std::vector<Review::MarkPixel>> at;
  for (const auto & p : pixels)
  {
    ASSERT_TRUE(p.x >= 0 && p.x < 160 && p.y >= 0 && p.y < 80);
    at[{ p.x, p.y }].push_back(p);
  }
  auto has = [&](int x, int y, bool found, bool moved) {
    for (const auto & p : at[{ x, y }])
    {
      if (p.found == found && p.moved == moved)
      {
        return true;
      }
    }
    return false;
  };
  // Marker 0 at detector (10, 5): panel (41.5, 21.5); every ring pixel within half a pixel of the circle of radius
  // MarkRadius about it.
  const double r = Review::MarkRadius;
  std::size_t  ring0 = 0;
  for (const auto & p : pixels)
  {
    if (p.found && !p.moved)
    {
      const double d = std::hypot(p.x - 41.5, p.y - 21.5);
      EXPECT_NEAR(d, r, 0.5 + 1e-9) << p.x << "," << p.y;
      ++ring0;
    }
  }
  EXPECT_GT(ring0, static_cast<std::size_t>(4 * r)); // a closed ring: at least 2 pi r pixels' worth, less rounding
  EXPECT_FALSE(has(41, 21, true, false));            // no ring pixel at the centre
  // Its cross: the pixel nearest (41.5, 21.5) (lround: 42, 22) and its diagonals to MarkRadius.
  for (int d = -Review::MarkRadius; d <= Review::MarkRadius; ++d)
  {
    EXPECT_TRUE(has(42 + d, 22 + d, false, false)) << d;
    EXPECT_TRUE(has(42 + d, 22 - d, false, false)) << d;
  }
  EXPECT_FALSE(has(42 + 1, 22, false, false)); // a cross (x), not a plus
  // Marker 1 (moved): ring about (101.5, 51.5), cross at (122, 42), both flagged moved.
  for (const auto & p : pixels)
  {
    if (p.moved)
    {
      const double d =
        p.found ? std::hypot(p.x - 101.5, p.y - 51.5) : std::max(std::abs(p.x - 122), std::abs(p.y - 42));
      EXPECT_LE(p.found ? std::abs(d - r) : d, p.found ? 0.5 + 1e-9 : r) << p.x << "," << p.y;
    }
  }
  EXPECT_TRUE(has(122, 42, false, true));
  EXPECT_TRUE(has(122 + 5, 42 - 5, false, true));
  // The same marks on the detector's own grid: panel = detector.
  const auto unscaled = Review::MarkPixels(marks, 40, 20, 40, 20);
  bool       centre = false;
  for (const auto & p : unscaled)
  {
    centre = centre || (!p.found && !p.moved && p.x == 10 && p.y == 5);
  }
  EXPECT_TRUE(centre);
  // No marks, no pixels; a panel of no pixel is refused.
  EXPECT_TRUE(Review::MarkPixels({}, 40, 20, 160, 80).empty());
  EXPECT_THROW(Review::MarkPixels(marks, 0, 20, 160, 80), itk::ExceptionObject);
}
