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
// Detector images on synthetic data: RadiographToLineIntegralImageFilter against -ln(I / I0) (given and
// estimated I0, zero and negative counts, refusals) and CollimatorMaskImageFilter on a synthetic body with the
// edges a collimator must not be confused with (air beside it, the end of the CT, a bright rim, a spine), with
// and without collimated bands, noise and blur.
#include "itkCollimatorMaskImageFilter.h"
#include "itkRadiographToLineIntegralImageFilter.h"
#include "lfdrrTestUtilities.h"

#include <random>
#include <sstream>

using namespace lfdrr_test;

namespace
{
using LineIntegralType = itk::RadiographToLineIntegralImageFilter<DRRType>;
using MaskFilterType = itk::CollimatorMaskImageFilter<DRRType>;
using BordersType = MaskFilterType::BordersType;

DRRType::Pointer
MakeImage(unsigned int nu, unsigned int nv)
{
  auto image = DRRType::New();
  image->SetRegions(DRRType::SizeType{ { nu, nv } });
  image->Allocate();
  image->FillBuffer(0.0f);
  return image;
}

float &
At(DRRType * image, unsigned int i, unsigned int j)
{
  return image->GetBufferPointer()[i + j * image->GetBufferedRegion().GetSize(0)];
}

DRRType::Pointer
ToLineIntegrals(const DRRType * counts, double i0 = 0.0)
{
  auto filter = LineIntegralType::New();
  filter->SetInput(counts);
  filter->SetI0(i0);
  filter->Update();
  return filter->GetOutput();
}

// The borders found in a line-integral image (margin 2).
BordersType
Borders(const DRRType * p, unsigned int margin = 2)
{
  auto filter = MaskFilterType::New();
  filter->SetInput(p);
  filter->SetMargin(margin);
  filter->Update();
  return filter->GetBorders();
}

// A 256 x 256 line-integral image with the edges of anatomy: a body (elliptic chord, 3 at most) with air
// beside it on the left and right, a bright shell (a skull-like rim, high with air outside), a spine bar,
// two lungs, rib stripes, and the end of the CT at the top (p = 0 in the first 12 rows).
DRRType::Pointer
Body()
{
  auto image = MakeImage(256, 256);
  auto chord = [](double x, double y, double a, double b) {
    const double r = (x * x) / (a * a) + (y * y) / (b * b);
    return r < 1.0 ? 2.0 * b * std::sqrt(1.0 - r) : 0.0;
  };
  for (unsigned int j = 12; j < 256; ++j)
  {
    for (unsigned int i = 0; i < 256; ++i)
    {
      const double x = i - 135.0, y = j - 150.0;
      double       p = 0.012 * chord(x, y, 110, 190);                               // soft tissue
      p += 0.05 * (chord(x, y, 110, 190) - chord(x, y, 104, 184));                  // the rim
      p += std::abs(x) < 10 ? 1.5 : 0.0;                                            // spine
      p -= 0.006 * (chord(x - 50, y - 10, 30, 70) + chord(x + 50, y - 10, 30, 70)); // lungs
      p += chord(x, y, 110, 190) > 0 ? 0.1 * (1 + std::sin(j * 0.35)) : 0.0;        // ribs
      At(image, i, j) = static_cast<float>(std::max(0.0, p));
    }
  }
  return image;
}

// The detector's counts of line integrals p: photons exp(-p) times `transmission` in bands of the given widths
// (left, right, top, bottom), Poisson noise (seeded), then a Gaussian blur of `sigma` pixels (separable,
// truncated at 4 sigma, clamped at the image edges).
DRRType::Pointer
Detect(const DRRType * p, const BordersType & bands, double transmission, double photons, double sigma,
       unsigned int seed)
{
  return CollimatedCounts(p, bands, transmission, photons, sigma, seed);
}

void
ExpectBorders(const BordersType & found, const BordersType & bands, unsigned int margin, const std::string & what)
{
  const char * side[4] = { "left", "right", "top", "bottom" };
  for (int s = 0; s < 4; ++s)
  {
    if (bands[s] == 0)
    {
      EXPECT_EQ(found[s], 0u) << what << ", " << side[s];
    }
    else
    {
      EXPECT_NEAR(static_cast<double>(found[s]), bands[s] + margin, 2.0) << what << ", " << side[s];
    }
  }
}

std::string
Describe(const BordersType & b)
{
  std::ostringstream s;
  s << b[0] << " " << b[1] << " " << b[2] << " " << b[3];
  return s.str();
}
} // namespace

TEST(RadiographToLineIntegralImageFilter, GivenI0)
{
  // I = 1000 exp(-p) in float: -ln(I / 1000) is p to the float rounding of I and of p (1e-6 for p <= 5).
  auto counts = MakeImage(40, 30);
  for (unsigned int j = 0; j < 30; ++j)
  {
    for (unsigned int i = 0; i < 40; ++i)
    {
      At(counts, i, j) = static_cast<float>(1000.0 * std::exp(-(0.05 * i + 0.1 * j)));
    }
  }
  auto filter = LineIntegralType::New();
  filter->SetInput(counts);
  filter->SetI0(1000.0);
  filter->Update();
  EXPECT_EQ(filter->GetUsedI0(), 1000.0);
  EXPECT_EQ(filter->GetEstimatedI0(), 0.0);
  double worst = 0;
  for (unsigned int j = 0; j < 30; ++j)
  {
    for (unsigned int i = 0; i < 40; ++i)
    {
      worst = std::max(worst, std::abs(At(filter->GetOutput(), i, j) - (0.05 * i + 0.1 * j)));
    }
  }
  EXPECT_LT(worst, 1e-6);
  // An I0 off by a factor c only adds ln c to every pixel.
  const auto scaled = ToLineIntegrals(counts, 1000.0 * 3.0);
  for (unsigned int k = 0; k < 40 * 30; ++k)
  {
    EXPECT_NEAR(scaled->GetBufferPointer()[k] - filter->GetOutput()->GetBufferPointer()[k], std::log(3.0), 1e-6);
  }
  std::ostringstream printed;
  filter->Print(printed);
  EXPECT_NE(printed.str().find("UsedI0: 1000"), std::string::npos);
}

TEST(RadiographToLineIntegralImageFilter, EstimatedI0)
{
  // 30 % of the pixels see air at exactly 1000 counts, the rest are attenuated, 4 hot pixels (0.1 %) read
  // 10^6: the 99.5th percentile is 1000 exactly, and air reads p = 0 exactly.
  auto counts = MakeImage(64, 64);
  for (unsigned int j = 0; j < 64; ++j)
  {
    for (unsigned int i = 0; i < 64; ++i)
    {
      At(counts, i, j) = i < 20 ? 1000.0f : static_cast<float>(1000.0 * std::exp(-0.5 - 0.03 * (i + j)));
    }
  }
  for (unsigned int k = 0; k < 4; ++k)
  {
    At(counts, 30 + k, 40) = 1e6f;
  }
  auto filter = LineIntegralType::New();
  filter->SetInput(counts);
  filter->Update();
  EXPECT_EQ(filter->GetEstimatedI0(), 1000.0);
  EXPECT_EQ(filter->GetUsedI0(), 1000.0);
  EXPECT_EQ(At(filter->GetOutput(), 5, 5), 0.0f);
  EXPECT_NEAR(At(filter->GetOutput(), 40, 10), 0.5 + 0.03 * 50, 1e-6);

  // Poisson counts of mean 4000 on 40 % of the pixels: the estimate is the 98.75th percentile of the air's
  // counts, 4000 + 2.24 sigma (sigma = 63): within 5 % of 4000.
  std::mt19937 rng(3);
  for (unsigned int j = 0; j < 64; ++j)
  {
    for (unsigned int i = 0; i < 64; ++i)
    {
      const double mean = i < 26 ? 4000.0 : 4000.0 * std::exp(-1.0 - 0.02 * j);
      At(counts, i, j) = static_cast<float>(std::poisson_distribution<int>(mean)(rng));
    }
  }
  counts->Modified();
  filter->Update();
  std::cout << "I0 estimated from Poisson counts of mean 4000: " << filter->GetEstimatedI0() << std::endl;
  EXPECT_NEAR(filter->GetEstimatedI0(), 4000.0, 200.0);
  EXPECT_GT(filter->GetEstimatedI0(), 4000.0); // a high percentile of the air, above its mean
}

TEST(RadiographToLineIntegralImageFilter, ZeroAndNegativeCountsAreFinite)
{
  // The smallest positive count is 2: the floor is 1, so 0 and -3 read -ln(1 / I0).
  auto counts = MakeImage(8, 8);
  counts->FillBuffer(100.0f);
  At(counts, 1, 1) = 2.0f;
  At(counts, 2, 2) = 0.0f;
  At(counts, 3, 3) = -3.0f;
  auto filter = LineIntegralType::New();
  filter->SetInput(counts);
  filter->SetI0(200.0);
  filter->Update();
  EXPECT_EQ(filter->GetFloor(), 1.0);
  const DRRType * p = filter->GetOutput();
  for (unsigned int k = 0; k < 64; ++k)
  {
    EXPECT_TRUE(std::isfinite(p->GetBufferPointer()[k])) << k;
  }
  EXPECT_NEAR(At(const_cast<DRRType *>(p), 2, 2), std::log(200.0), 1e-6);
  EXPECT_NEAR(At(const_cast<DRRType *>(p), 3, 3), std::log(200.0), 1e-6);
  EXPECT_NEAR(At(const_cast<DRRType *>(p), 1, 1), std::log(100.0), 1e-6);
  EXPECT_NEAR(At(const_cast<DRRType *>(p), 0, 0), std::log(2.0), 1e-6);
}

TEST(RadiographToLineIntegralImageFilter, Refusals)
{
  auto message = [](const DRRType * counts, double i0) -> std::string {
    try
    {
      ToLineIntegrals(counts, i0);
    }
    catch (const itk::ExceptionObject & e)
    {
      return e.GetDescription();
    }
    return "";
  };
  auto counts = MakeImage(8, 8);
  counts->FillBuffer(-1.0f);
  At(counts, 4, 4) = 0.0f;
  EXPECT_EQ(message(counts, 0.0), "the radiograph has no positive pixel: no line integral can be computed");
  counts->FillBuffer(10.0f);
  At(counts, 2, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(message(counts, 0.0), "the radiograph has a non-finite pixel at [2, 3]");
  At(counts, 2, 3) = std::numeric_limits<float>::infinity();
  EXPECT_EQ(message(counts, 0.0), "the radiograph has a non-finite pixel at [2, 3]");
  At(counts, 2, 3) = 10.0f;
  EXPECT_EQ(message(counts, 0.0), "");
  EXPECT_EQ(message(counts, -5.0),
            "the unattenuated intensity I0 must be positive and finite (or 0 to estimate it), not -5");
  EXPECT_NE(message(counts, std::numeric_limits<double>::infinity()), "");
  EXPECT_NE(message(counts, std::numeric_limits<double>::quiet_NaN()), "");
}

TEST(CollimatorMaskImageFilter, NoCollimationNoBorder)
{
  // The clean body, and its detector image with noise and blur but no blade: no border anywhere.
  const auto body = Body();
  EXPECT_EQ(Describe(Borders(body)), "0 0 0 0");
  auto lenient = MaskFilterType::New(); // the rim's and the spine's steps exceed 0.5: the other rules reject them
  lenient->SetInput(body);
  lenient->SetMinimumStep(0.0);
  lenient->Update();
  EXPECT_EQ(Describe(lenient->GetBorders()), "0 0 0 0");
  for (unsigned int seed = 1; seed <= 3; ++seed)
  {
    const auto p = ToLineIntegrals(Detect(body, { { 0, 0, 0, 0 } }, 1.0, 4000, 0.6, seed));
    EXPECT_EQ(Describe(Borders(p)), "0 0 0 0") << "seed " << seed;
  }
  // The mask is all ones then.
  auto filter = MaskFilterType::New();
  filter->SetInput(body);
  filter->Update();
  const auto * mask = filter->GetOutput();
  EXPECT_EQ(mask->GetLargestPossibleRegion(), body->GetLargestPossibleRegion());
  for (unsigned int k = 0; k < 256 * 256; ++k)
  {
    ASSERT_EQ(mask->GetBufferPointer()[k], 1) << k;
  }
}

TEST(CollimatorMaskImageFilter, BandsFoundWithinTwoPixels)
{
  // Blades passing 2 % of the beam, 4000 photons, Poisson noise, 0.6 px blur: each border within 2 pixels of
  // the band plus the margin, 0 where there is no band; the mask 0 exactly in the borders found.
  const auto                     body = Body();
  const std::vector<BordersType> cases = {
    { { 15, 15, 15, 15 } }, { { 10, 0, 20, 15 } }, { { 0, 25, 0, 8 } }, { { 40, 3, 0, 30 } }
  };
  unsigned int seed = 10;
  for (const auto & bands : cases)
  {
    const auto p = ToLineIntegrals(Detect(body, bands, 0.02, 4000, 0.6, ++seed));
    auto       filter = MaskFilterType::New();
    filter->SetInput(p);
    filter->Update();
    const auto found = filter->GetBorders();
    std::cout << "bands " << Describe(bands) << ": borders " << Describe(found) << std::endl;
    ExpectBorders(found, bands, 2, "bands " + Describe(bands));
    const auto * mask = filter->GetOutput();
    for (unsigned int j = 0; j < 256; ++j)
    {
      for (unsigned int i = 0; i < 256; ++i)
      {
        const bool open = i >= found[0] && i < 256 - found[1] && j >= found[2] && j < 256 - found[3];
        ASSERT_EQ(mask->GetBufferPointer()[i + 256 * j], open ? 1 : 0) << i << ", " << j;
      }
    }
  }
}

TEST(CollimatorMaskImageFilter, MarginAndRefusals)
{
  const auto        body = Body();
  const BordersType bands{ { 12, 18, 0, 14 } };
  const auto        p = ToLineIntegrals(Detect(body, bands, 0.02, 4000, 0.6, 5));
  const auto        two = Borders(p, 2);
  const auto        five = Borders(p, 5);
  for (int s = 0; s < 4; ++s)
  {
    EXPECT_EQ(five[s], bands[s] ? two[s] + 3 : 0u) << s;
  }
  // A blade passing 70 % (a step of 0.36 < MinimumStep 0.5) is not taken for one.
  EXPECT_EQ(Describe(Borders(ToLineIntegrals(Detect(body, bands, 0.7, 4000, 0.6, 5)))), "0 0 0 0");
  // Blades over 30 % of each side leave 16 % open: refused. (On a plain slab: on the body the open field would
  // hold no air, and the estimated I0 would make the blades' shadow over air as bright as the field.)
  auto slab = MakeImage(256, 256);
  for (unsigned int j = 0; j < 256; ++j)
  {
    for (unsigned int i = 0; i < 256; ++i)
    {
      At(slab, i, j) = static_cast<float>(0.5 + 0.2 * std::sin(i / 7.0) * std::cos(j / 9.0));
    }
  }
  try
  {
    Borders(ToLineIntegrals(Detect(slab, { { 77, 77, 77, 77 } }, 0.02, 4000, 0.6, 6)));
    FAIL() << "a field of 16 % accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("leave less than 25 % of the 256x256 image open"), std::string::npos)
      << e.GetDescription();
  }
  auto bad = MakeImage(64, 64);
  At(bad, 3, 4) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(Borders(bad), itk::ExceptionObject);
  auto               filter = MaskFilterType::New();
  std::ostringstream printed;
  filter->Print(printed);
  EXPECT_NE(printed.str().find("Margin: 2"), std::string::npos);
}
