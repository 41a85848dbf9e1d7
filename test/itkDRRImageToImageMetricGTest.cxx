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
// DRRImageToImageMetric: gradient correlation against its definition (an image with itself, an affine copy,
// an unrelated image, a case worked by hand), fixed-image masks (a half mask gives the measures of the cropped
// half, an empty one is refused, an all-ones one changes no bit), and the unmasked values bit for bit those of
// the arithmetic before masks.
#include "itkDRRImageToImageMetric.h"
#include "itkGradientCorrelationMeasure.h"
#include "itkPatchGradientCorrelationMeasure.h"
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkCTVolumeReader.h"
#include "itkExactRayCastInterpolateImageFunction.h"
#include "itkImageMaskSpatialObject.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"
#include "lfdrrTestUtilities.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

using namespace lfdrr_test;

namespace
{
using MetricType = itk::DRRImageToImageMetric<VolumeType, VolumeType>;
using SimilarityEnum = MetricType::SimilarityEnum;
using MaskImageType = itk::Image<unsigned char, 3>;
using MaskType = itk::ImageMaskSpatialObject<3>;
using itk::ProjectionGeometry;

constexpr unsigned int Width = 64;  // columns i
constexpr unsigned int Height = 48; // rows j: not square, so that i and j cannot be swapped unnoticed

struct Setup
{
  VolumeType::Pointer                                 ct;
  ProjectionGeometry::Pointer                         geometry;
  VolumeType::Pointer                                 fixed;
  itk::RadiographRegistration::TransformType::Pointer transform;
  MetricType::ParametersType                          start;
  MetricType::ParametersType                          moved;
};

// The phantom, a 64 x 48 detector of 4 mm pixels, and the radiograph: its DRR at a pose 3 mm, 2 degrees away
// from the start, on the detector plane as RadiographRegistration lays it out.
const Setup &
Shared()
{
  static const Setup setup = [] {
    Setup s;
    auto  phantom = itk::AnthropomorphicPhantomImageSource<VolumeType>::New();
    phantom->SetSize(64);
    phantom->Update();
    s.ct = phantom->GetOutput();
    s.geometry = ProjectionGeometry::FromConventional(
      1000, 1500, 0, itk::CTVolumeReader::Center(s.ct), { { Width, Height } }, ProjectionGeometry::SpacingType(4.0));
    auto render = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
    render->SetInput(s.ct);
    render->SetGeometry(s.geometry);
    render->SetTransform(s.geometry->MakePoseTransform({ { 3, 0, -2, 0, 0, 2 } }));
    render->ConvertHUToAttenuationOn();
    render->Update();
    s.fixed = VolumeType::New();
    s.fixed->SetRegions(VolumeType::SizeType{ { Width, Height, 1 } });
    VolumeType::SpacingType spacing;
    spacing[0] = spacing[1] = 4.0;
    spacing[2] = 1.0;
    s.fixed->SetSpacing(spacing);
    s.fixed->SetOrigin(s.geometry->GetDetectorOrigin());
    VolumeType::DirectionType direction;
    for (int r = 0; r < 3; ++r)
    {
      direction[r][0] = s.geometry->GetDetectorU()[r];
      direction[r][1] = s.geometry->GetDetectorV()[r];
      direction[r][2] = s.geometry->GetDetectorNormal()[r];
    }
    s.fixed->SetDirection(direction);
    s.fixed->Allocate();
    std::copy(render->GetOutput()->GetBufferPointer(),
              render->GetOutput()->GetBufferPointer() + Width * Height,
              s.fixed->GetBufferPointer());
    s.transform = itk::RadiographRegistration::TransformType::New();
    s.transform->SetComputeZYX(true);
    s.transform->SetCenter(s.geometry->GetIsocenter());
    s.start = s.geometry->MakeRegistrationParameters({ { 0, 0, 0, 0, 0, 0 } });
    s.moved = s.geometry->MakeRegistrationParameters({ { 2, 1, -1, 1, -1, 1 } });
    return s;
  }();
  return setup;
}

// A mask on the fixed image's grid: `inside(i, j)` pixels set.
template <typename TInside>
MaskType::Pointer
MakeMask(TInside inside)
{
  const auto & s = Shared();
  auto         image = MaskImageType::New();
  image->CopyInformation(s.fixed);
  image->SetRegions(s.fixed->GetLargestPossibleRegion());
  image->Allocate();
  for (unsigned int j = 0; j < Height; ++j)
  {
    for (unsigned int i = 0; i < Width; ++i)
    {
      image->GetBufferPointer()[i + j * Width] = inside(i, j) ? 1 : 0;
    }
  }
  auto mask = MaskType::New();
  mask->SetImage(image);
  mask->Update();
  return mask;
}

// A metric of the measure registered as `name`, set up at the start pose and initialised.
MetricType::Pointer
MakeMetric(const std::string & name, const itk::SpatialObject<3> * mask, bool renderUsedPixelsOnly = true)
{
  const auto & s = Shared();
  auto         metric = MetricType::New();
  metric->SetGeometry(s.geometry);
  metric->SetSimilarityName(name);
  metric->SetFixedImage(s.fixed);
  metric->SetMovingImage(s.ct);
  s.transform->SetParameters(s.start);
  metric->SetTransform(s.transform);
  auto rayCaster = itk::ExactRayCastInterpolateImageFunction<VolumeType, double>::New();
  rayCaster->SetConvertHUToAttenuation(true);
  rayCaster->SetFocalPoint(s.geometry->GetSourcePoint());
  metric->SetInterpolator(rayCaster);
  if (mask)
  {
    metric->SetFixedImageMask(mask);
  }
  metric->SetNumberOfThreads(2);
  metric->SetRenderUsedPixelsOnly(renderUsedPixelsOnly);
  metric->Initialize();
  return metric;
}

MetricType::Pointer
MakeMetric(SimilarityEnum similarity, const itk::SpatialObject<3> * mask, bool renderUsedPixelsOnly = true)
{
  return MakeMetric(itk::DRRImageToImageMetricEnums::ToShortName(similarity), mask, renderUsedPixelsOnly);
}

std::vector<float>
Copy(const float * p, std::size_t n)
{
  return std::vector<float>(p, p + n);
}

// The columns [0, columns) of a Width-wide image, row after row.
std::vector<float>
Crop(const float * p, unsigned int columns)
{
  std::vector<float> crop;
  for (unsigned int j = 0; j < Height; ++j)
  {
    crop.insert(crop.end(), p + j * Width, p + j * Width + columns);
  }
  return crop;
}

// -CC and -MI exactly as DRRImageToImageMetric::Compare computed them before masks existed (copied from the
// commit before): the unmasked metric must give these bits.
double
ReferenceCC(const float * a, const float * b, std::size_t n)
{
  double ma = 0, mb = 0;
  for (std::size_t k = 0; k < n; ++k)
  {
    ma += a[k];
    mb += b[k];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < n; ++k)
  {
    const double x = a[k] - ma, y = b[k] - mb;
    sab += x * y;
    saa += x * x;
    sbb += y * y;
  }
  return saa > 0 && sbb > 0 ? -sab / std::sqrt(saa * sbb) : 0.0;
}

double
ReferenceMI(const float * a, const float * b, std::size_t n, double bLow, double bHigh, unsigned int bins)
{
  const auto          range = std::minmax_element(a, a + n);
  const double        aLow = *range.first;
  const double        aScale = (bins - 1) / std::max(1e-12, static_cast<double>(*range.second) - aLow);
  const double        bScale = (bins - 1) / std::max(1e-12, bHigh - bLow);
  std::vector<double> joint(bins * bins, 0.0);
  auto                place = [bins](double x, unsigned int & index, double & weight) {
    x = std::min(std::max(x, 0.0), bins - 1.0);
    index = std::min(static_cast<unsigned int>(x), bins - 2);
    weight = x - index;
  };
  for (std::size_t k = 0; k < n; ++k)
  {
    unsigned int ia, ib;
    double       wa, wb;
    place((a[k] - aLow) * aScale, ia, wa);
    place((b[k] - bLow) * bScale, ib, wb);
    double * row = &joint[ia * bins + ib];
    row[0] += (1 - wa) * (1 - wb);
    row[1] += (1 - wa) * wb;
    row[bins] += wa * (1 - wb);
    row[bins + 1] += wa * wb;
  }
  std::vector<double> pa(bins, 0.0), pb(bins, 0.0);
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      joint[i * bins + j] /= n;
      pa[i] += joint[i * bins + j];
      pb[j] += joint[i * bins + j];
    }
  }
  double mi = 0.0;
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      const double p = joint[i * bins + j];
      if (p > 0.0)
      {
        mi += p * std::log(p / (pa[i] * pb[j]));
      }
    }
  }
  return -mi;
}

// The DRR bins the metric takes: the range over `columns` first columns of the start DRR, widened by 10 %.
std::pair<double, double>
Bins(const std::vector<float> & first, unsigned int columns)
{
  const auto   crop = Crop(first.data(), columns);
  const auto   range = std::minmax_element(crop.begin(), crop.end());
  const double width = std::max(1e-12, static_cast<double>(*range.second - *range.first));
  return { *range.first - 0.1 * width, *range.second + 0.1 * width };
}

const SimilarityEnum AllSimilarities[] = { SimilarityEnum::CorrelationCoefficient,
                                           SimilarityEnum::MutualInformation,
                                           SimilarityEnum::GradientCorrelation };
} // namespace

TEST(DRRImageToImageMetric, GradientCorrelationNames)
{
  using Enums = itk::DRRImageToImageMetricEnums;
  EXPECT_EQ(Enums::ToShortName(SimilarityEnum::GradientCorrelation), "gc");
  EXPECT_EQ(Enums::FromShortName("gc"), SimilarityEnum::GradientCorrelation);
  EXPECT_EQ(Enums::FromShortName("cc"), SimilarityEnum::CorrelationCoefficient);
  EXPECT_EQ(Enums::FromShortName("mi"), SimilarityEnum::MutualInformation);
  try
  {
    Enums::FromShortName("gd");
    FAIL() << "'gd' accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_STREQ(e.GetDescription(), "the similarity metric must be 'mi', 'cc' or 'gc', not 'gd'");
  }
  std::ostringstream printed;
  printed << SimilarityEnum::GradientCorrelation;
  EXPECT_EQ(printed.str(), "itk::DRRImageToImageMetricEnums::Similarity::GradientCorrelation");
  auto metric = MetricType::New();
  metric->SetSimilarity(SimilarityEnum::GradientCorrelation);
  EXPECT_EQ(metric->GetSupremum(), 1.0);
  metric->SetSimilarity(SimilarityEnum::MutualInformation);
  EXPECT_EQ(metric->GetSupremum(), 0.0);
}

TEST(DRRImageToImageMetric, GradientCorrelationOfImages)
{
  const auto & s = Shared();
  auto         metric = MetricType::New();
  metric->SetSimilarity(SimilarityEnum::GradientCorrelation);
  const std::size_t n = Width * Height;
  const float *     image = s.fixed->GetBufferPointer();
  auto gc = [&](const std::vector<float> & a, const std::vector<float> & b, unsigned int w, unsigned int h) {
    return -metric->Compare(a.data(), b.data(), w, h, 0.0, 1.0);
  };
  const auto radiograph = Copy(image, n);
  // Itself: 1 to rounding (1e-12).
  EXPECT_NEAR(gc(radiograph, radiograph, Width, Height), 1.0, 1e-12);
  // a I + b with a > 0: the same derivatives up to the factor a and the float rounding of a I + b, whose
  // relative error (6e-8) leaves 1 - GC below 1e-9.
  std::vector<float> affine(n), offset(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    affine[k] = 2.5f * radiograph[k] + 7.0f;
    offset[k] = radiograph[k] + 3.0f;
  }
  EXPECT_NEAR(gc(radiograph, affine, Width, Height), 1.0, 1e-9);
  // A constant offset changes nothing but the float rounding of I + 3 (2.4e-7 in the smooth regions, whose
  // derivatives are small): GC moves by less than 1e-6.
  const auto drr = Copy(MakeMetric(SimilarityEnum::GradientCorrelation, nullptr)->GetLastDRR()->GetBufferPointer(), n);
  std::vector<float> drrOffset(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    drrOffset[k] = drr[k] + 3.0f;
  }
  const double reference = gc(radiograph, drr, Width, Height);
  EXPECT_GT(reference, 0.3); // the phantom 3 mm and 2 degrees away still shares its edges
  EXPECT_LT(reference, 0.999);
  EXPECT_NEAR(gc(radiograph, drrOffset, Width, Height), reference, 1e-6);
  EXPECT_NEAR(gc(offset, drr, Width, Height), reference, 1e-6);
  // Seeded white noise: unrelated, so near 0 (|GC| < 0.1; about 3000 pixels give a spread near 0.02).
  std::mt19937                          rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float>                    noise(n);
  for (auto & v : noise)
  {
    v = unit(rng);
  }
  const double unrelated = gc(radiograph, noise, Width, Height);
  std::cout << "GC: radiograph and DRR " << reference << ", radiograph and noise " << unrelated << std::endl;
  EXPECT_LT(std::abs(unrelated), 0.1);
  // The pixel-array form takes the rows from the geometry: the same value; without a geometry it refuses.
  EXPECT_THROW(metric->Compare(radiograph.data(), drr.data(), n, 0.0, 1.0), itk::ExceptionObject);
  metric->SetGeometry(s.geometry);
  EXPECT_EQ(-metric->Compare(radiograph.data(), drr.data(), n, 0.0, 1.0), reference);
  EXPECT_THROW(metric->Compare(radiograph.data(), drr.data(), n - 1, 0.0, 1.0), itk::ExceptionObject);
  EXPECT_THROW(metric->Compare(radiograph.data(), drr.data(), 2, 8, 0.0, 1.0), itk::ExceptionObject);
}

TEST(DRRImageToImageMetric, GradientCorrelationByHand)
{
  // On 6 x 6 pixels, f = i^2 + j^2 and g = i^2 + j^3. Over the 4 x 4 interior the Sobel derivatives are
  // df/di = dg/di = 16 i (NCC 1), df/dj = 16 j and dg/dj = 4((j+1)^3 - (j-1)^3) = 24 j^2 + 8, whose NCC is
  // the correlation of j and j^2 over j = 1..4: 25 / sqrt(5 x 129). And g' = i^2 - j^2 gives NCC -1 along j.
  std::vector<float> f(36), g(36), h(36);
  for (int j = 0; j < 6; ++j)
  {
    for (int i = 0; i < 6; ++i)
    {
      f[i + 6 * j] = static_cast<float>(i * i + j * j);
      g[i + 6 * j] = static_cast<float>(i * i + j * j * j);
      h[i + 6 * j] = static_cast<float>(i * i - j * j);
    }
  }
  auto metric = MetricType::New();
  metric->SetSimilarity(SimilarityEnum::GradientCorrelation);
  EXPECT_NEAR(metric->Compare(f.data(), g.data(), 6, 6, 0, 1), -0.5 * (1.0 + 25.0 / std::sqrt(645.0)), 1e-14);
  EXPECT_NEAR(metric->Compare(f.data(), h.data(), 6, 6, 0, 1), 0.0, 1e-14);
  // A derivative without variance (f along j against a ramp in i only) counts as 0: GC = (1 + 0) / 2.
  std::vector<float> ramp(36);
  for (int k = 0; k < 36; ++k)
  {
    ramp[k] = static_cast<float>((k % 6) * (k % 6));
  }
  EXPECT_NEAR(metric->Compare(f.data(), ramp.data(), 6, 6, 0, 1), -0.5, 1e-14);
}

TEST(DRRImageToImageMetric, GradientCorrelationWithHolesAgainstItsDefinition)
{
  // A mask with seeded holes (runs of every length, rows cut anywhere): the pixels are those whose whole 3 x 3
  // neighbourhood is used, checked one by one, and GC is the mean of the two axes' NCC of the Sobel derivatives,
  // summed here pixel by pixel in one long double pass: the measure's row runs in SIMD lanes agree to 1e-12.
  const std::size_t                     w = 53, h = 37;
  std::mt19937                          rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float>                    a(w * h), b(w * h);
  std::vector<unsigned char>            used(w * h);
  for (std::size_t k = 0; k < w * h; ++k)
  {
    const double x = static_cast<double>(k % w), y = static_cast<double>(k / w);
    a[k] = static_cast<float>(std::sin(0.3 * x) * std::cos(0.2 * y) + 0.1 * unit(rng));
    b[k] = static_cast<float>(std::sin(0.3 * x + 0.2) * std::cos(0.2 * y - 0.1) + 0.1 * unit(rng));
    used[k] = unit(rng) > 0.04f;
  }
  std::vector<std::size_t> expected;
  for (std::size_t j = 1; j + 1 < h; ++j)
    for (std::size_t i = 1; i + 1 < w; ++i)
    {
      bool inside = true;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          inside = inside && used[(i + di) + (j + dj) * w];
      if (inside)
        expected.push_back(i + j * w);
    }
  EXPECT_EQ(itk::GradientCorrelationMeasure::FindPixels(w, h, used.data()), expected);
  ASSERT_GT(expected.size(), 500u);
  long double sa[2] = {}, sb[2] = {}, sab[2] = {}, saa[2] = {}, sbb[2] = {};
  for (const std::size_t p : expected)
  {
    double x[2], y[2];
    itk::GradientCorrelationMeasure::Sobel(a.data() + p, static_cast<std::ptrdiff_t>(w), x[0], x[1]);
    itk::GradientCorrelationMeasure::Sobel(b.data() + p, static_cast<std::ptrdiff_t>(w), y[0], y[1]);
    for (int d = 0; d < 2; ++d)
    {
      sa[d] += x[d];
      sb[d] += y[d];
      sab[d] += x[d] * y[d];
      saa[d] += x[d] * x[d];
      sbb[d] += y[d] * y[d];
    }
  }
  const long double n = expected.size();
  long double       reference = 0;
  for (int d = 0; d < 2; ++d)
  {
    reference += (sab[d] - sa[d] * sb[d] / n) / std::sqrt((saa[d] - sa[d] * sa[d] / n) * (sbb[d] - sb[d] * sb[d] / n));
  }
  auto gc = itk::GradientCorrelationMeasure::New();
  gc->SetRadiograph(a.data(), w, h, used.data());
  EXPECT_EQ(gc->GetNumberOfComparedPixels(), expected.size());
  EXPECT_NEAR(gc->Evaluate(b.data(), 0, 1), -0.5 * static_cast<double>(reference), 1e-12);
  EXPECT_GT(-gc->Evaluate(b.data(), 0, 1), 0.5); // the shifted pattern still correlates

  // And to the bit, whichever clone this processor runs (AVX-512, AVX2 or the baseline): the radiograph's sums
  // pixel after pixel, the DRR's in eight lanes (pixel k of a row's run in lane k % 8) added from lane 0 to 7.
  // This file is compiled for the baseline, which has no fused multiply-add to contract into.
  itk::GradientCorrelationMeasure::GradientSums sums;
  double                                        lanes[6][8] = {};
  for (std::size_t m = 0, k = 0; m < expected.size(); ++m)
  {
    k = m > 0 && expected[m] == expected[m - 1] + 1 ? k + 1 : 0;
    double x[2], y[2];
    itk::GradientCorrelationMeasure::Sobel(a.data() + expected[m], static_cast<std::ptrdiff_t>(w), x[0], x[1]);
    itk::GradientCorrelationMeasure::Sobel(b.data() + expected[m], static_cast<std::ptrdiff_t>(w), y[0], y[1]);
    sums.Add(x, x);
    for (int d = 0; d < 2; ++d)
    {
      lanes[d][k % 8] += y[d];
      lanes[2 + d][k % 8] += x[d] * y[d];
      lanes[4 + d][k % 8] += y[d] * y[d];
    }
  }
  for (int d = 0; d < 2; ++d)
  {
    sums.sb[d] = sums.sab[d] = sums.sbb[d] = 0.0;
    for (int l = 0; l < 8; ++l)
    {
      sums.sb[d] += lanes[d][l];
      sums.sab[d] += lanes[2 + d][l];
      sums.sbb[d] += lanes[4 + d][l];
    }
  }
  EXPECT_EQ(gc->Evaluate(b.data(), 0, 1), -sums.Correlation(static_cast<double>(expected.size())));
}

TEST(DRRImageToImageMetric, HalfMaskIsTheCroppedHalf)
{
  // The mask keeps the columns i < 32: CC and MI over those pixels, GC over those whose 3 x 3 neighbourhood
  // stays inside (i = 1..30, j = 1..46), the MI bins over those pixels of both images: the measures of the
  // cropped 32 x 48 images, which run over the same pixels in the same order (to 1e-12).
  const auto & s = Shared();
  const auto   half = MakeMask([](unsigned int i, unsigned int) { return i < Width / 2; });
  for (const auto similarity : AllSimilarities)
  {
    const auto metric = MakeMetric(similarity, half);
    EXPECT_EQ(metric->GetNumberOfUsedPixels(), Width / 2 * Height);
    EXPECT_EQ(metric->GetNumberOfGradientPixels(), (Width / 2 - 2) * (Height - 2));
    const auto   bins = Bins(Copy(metric->GetLastDRR()->GetBufferPointer(), Width * Height), Width / 2);
    const double value = metric->GetValue(s.moved);
    const auto   radiograph = Crop(s.fixed->GetBufferPointer(), Width / 2);
    const auto   drr = Crop(metric->GetLastDRR()->GetBufferPointer(), Width / 2);
    const double cropped = metric->Compare(radiograph.data(), drr.data(), Width / 2, Height, bins.first, bins.second);
    std::cout << similarity << ": masked " << value << ", cropped " << cropped << std::endl;
    EXPECT_NEAR(value, cropped, 1e-12) << similarity;
    // And it is not the whole image's value.
    const auto whole = MakeMetric(similarity, nullptr);
    EXPECT_GT(std::abs(whole->GetValue(s.moved) - value), 1e-4) << similarity;
  }
}

TEST(DRRImageToImageMetric, EmptyMaskIsRefused)
{
  const auto none = MakeMask([](unsigned int, unsigned int) { return false; });
  try
  {
    MakeMetric(SimilarityEnum::CorrelationCoefficient, none);
    FAIL() << "an empty mask was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_STREQ(e.GetDescription(), "the mask leaves no pixel of the radiograph");
  }
  // A single column leaves pixels for CC but no 3 x 3 neighbourhood for GC.
  const auto column = MakeMask([](unsigned int i, unsigned int) { return i == 10; });
  EXPECT_EQ(MakeMetric(SimilarityEnum::CorrelationCoefficient, column)->GetNumberOfUsedPixels(), Height);
  EXPECT_THROW(MakeMetric(SimilarityEnum::GradientCorrelation, column), itk::ExceptionObject);
}

TEST(DRRImageToImageMetric, NoMaskChangesNoBit)
{
  // Without a mask: the arithmetic before masks, bit for bit; an all-ones mask: the same bits again.
  const auto & s = Shared();
  const auto   all = MakeMask([](unsigned int, unsigned int) { return true; });
  for (const auto similarity : AllSimilarities)
  {
    const auto plain = MakeMetric(similarity, nullptr);
    const auto masked = MakeMetric(similarity, all);
    EXPECT_EQ(plain->GetNumberOfUsedPixels(), Width * Height);
    EXPECT_EQ(masked->GetNumberOfUsedPixels(), Width * Height);
    const auto   bins = Bins(Copy(plain->GetLastDRR()->GetBufferPointer(), Width * Height), Width);
    const double value = plain->GetValue(s.moved);
    EXPECT_EQ(value, masked->GetValue(s.moved)) << similarity;
    const float * a = s.fixed->GetBufferPointer();
    const float * b = plain->GetLastDRR()->GetBufferPointer();
    if (similarity == SimilarityEnum::CorrelationCoefficient)
    {
      EXPECT_EQ(value, ReferenceCC(a, b, Width * Height));
    }
    else if (similarity == SimilarityEnum::MutualInformation)
    {
      EXPECT_EQ(value, ReferenceMI(a, b, Width * Height, bins.first, bins.second, plain->GetNumberOfHistogramBins()));
    }
    EXPECT_EQ(value, plain->Compare(a, b, Width * Height, bins.first, bins.second)) << similarity;
    EXPECT_LT(value, 0.0);
    if (similarity != SimilarityEnum::MutualInformation)
    {
      EXPECT_GE(value, -1.0 - 1e-12); // -CC, -GC >= -1
    }
  }
  std::ostringstream printed;
  MakeMetric(SimilarityEnum::GradientCorrelation, all)->Print(printed);
  EXPECT_NE(printed.str().find("NumberOfUsedPixels: 3072"), std::string::npos);
  EXPECT_NE(printed.str().find("NumberOfGradientPixels: 2852"), std::string::npos);
}

TEST(DRRImageToImageMetric, OnlyTheUsedPixelsAreRenderedAndTheValuesKeepTheirBits)
{
  // A mask with a hole, off the detector's edges: the DRRs are rendered over its bounding box only, and every
  // measure's values are those of whole DRRs to the bit. The same mask on a grid twice as fine (not the
  // radiograph's, so read through IsInsideInWorldSpace at each pixel's point) uses the same pixels.
  const auto & s = Shared();
  auto         inside = [](unsigned int i, unsigned int j) {
    return i >= 5 && i < 50 && j >= 7 && j < 41 && !(i >= 20 && i < 25 && j >= 15 && j < 20);
  };
  const auto mask = MakeMask(inside);
  auto       fineImage = MaskImageType::New();
  auto       spacing = s.fixed->GetSpacing();
  spacing[0] /= 2;
  spacing[1] /= 2;
  fineImage->SetSpacing(spacing);
  fineImage->SetOrigin(s.fixed->GetOrigin());
  fineImage->SetDirection(s.fixed->GetDirection());
  fineImage->SetRegions(MaskImageType::SizeType{ { 2 * Width, 2 * Height, 1 } });
  fineImage->Allocate();
  for (unsigned int j = 0; j < 2 * Height; ++j)
  {
    for (unsigned int i = 0; i < 2 * Width; ++i)
    {
      fineImage->GetBufferPointer()[i + j * 2 * Width] = inside(i / 2, j / 2) ? 1 : 0;
    }
  }
  auto fine = MaskType::New();
  fine->SetImage(fineImage);
  fine->Update();
  for (const auto similarity : AllSimilarities)
  {
    const auto windowed = MakeMetric(similarity, mask);
    const auto whole = MakeMetric(similarity, mask, false);
    const auto generic = MakeMetric(similarity, fine);
    EXPECT_EQ(windowed->GetUsedWindow(), itk::ImageRegion<2>({ { 5, 7 } }, { { 45, 34 } }));
    EXPECT_EQ(generic->GetUsedWindow(), windowed->GetUsedWindow());
    EXPECT_EQ(windowed->GetNumberOfUsedPixels(), 45u * 34u - 25u);
    EXPECT_EQ(generic->GetNumberOfUsedPixels(), windowed->GetNumberOfUsedPixels());
    EXPECT_EQ(generic->GetNumberOfGradientPixels(), windowed->GetNumberOfGradientPixels());
    EXPECT_EQ(windowed->GetDRRRangeLow(), whole->GetDRRRangeLow());
    EXPECT_EQ(windowed->GetDRRRangeHigh(), whole->GetDRRRangeHigh());
    const double value = windowed->GetValue(s.moved);
    EXPECT_EQ(value, whole->GetValue(s.moved)) << similarity;
    EXPECT_EQ(value, generic->GetValue(s.moved)) << similarity;
    int differ = 0, notZero = 0, wholeZero = 0;
    for (unsigned int j = 0; j < Height; ++j)
    {
      for (unsigned int i = 0; i < Width; ++i)
      {
        const float a = windowed->GetLastDRR()->GetPixel({ { i, j } });
        const float b = whole->GetLastDRR()->GetPixel({ { i, j } });
        if (windowed->GetUsedWindow().IsInside(itk::Index<2>{ { i, j } }))
        {
          differ += std::memcmp(&a, &b, sizeof(float)) != 0;
        }
        else
        {
          notZero += a != 0.0f;
          wholeZero += b == 0.0f;
        }
      }
    }
    EXPECT_EQ(differ, 0) << similarity;
    EXPECT_EQ(notZero, 0) << similarity;
    EXPECT_LT(wholeZero, 10) << "the whole DRR is rendered where asked";
    // Turned off after Initialize(): the next DRR is whole, the value the same.
    windowed->RenderUsedPixelsOnlyOff();
    EXPECT_EQ(windowed->GetValue(s.moved), value);
    EXPECT_EQ(0,
              std::memcmp(windowed->GetLastDRR()->GetBufferPointer(),
                          whole->GetLastDRR()->GetBufferPointer(),
                          Width * Height * sizeof(float)));
  }
}

namespace
{
// A similarity measure the library does not have, as a user would add one: this class and the one line that
// registers it below: the mean squared difference of the used pixels (smaller is better, as the measures are
// minimised); it has no supremum, so a wall far above any value.
class MeanSquaredDifferenceMeasure : public itk::SimilarityMeasure
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MeanSquaredDifferenceMeasure);
  using Self = MeanSquaredDifferenceMeasure;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(MeanSquaredDifferenceMeasure, SimilarityMeasure);

  double
  Evaluate(const float * b, double, double) const override
  {
    double sum = 0.0;
    for (std::size_t k = 0; k < m_Width * m_Height; ++k)
    {
      if (!m_Used || m_Used[k])
      {
        sum += (double{ m_Radiograph[k] } - b[k]) * (double{ m_Radiograph[k] } - b[k]);
      }
    }
    return sum / m_NumberOfUsedPixels;
  }
  double
  GetSupremum() const override
  {
    return 1e300;
  }

protected:
  MeanSquaredDifferenceMeasure() = default;
  ~MeanSquaredDifferenceMeasure() override = default;
};

const bool MeanSquaredDifferenceRegistered =
  itk::SimilarityMeasure::RegisterMeasure("msd", "mean squared difference", [] {
    return itk::SimilarityMeasure::Pointer(MeanSquaredDifferenceMeasure::New());
  });
} // namespace

TEST(SimilarityMeasure, TheBuiltInMeasuresAreRegisteredByTheirNames)
{
  const auto names = itk::SimilarityMeasure::GetRegisteredNames();
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 3), (std::vector<std::string>{ "cc", "mi", "gc" }));
  EXPECT_STREQ(itk::SimilarityMeasure::Create("cc")->GetNameOfClass(), "CorrelationCoefficientMeasure");
  EXPECT_STREQ(itk::SimilarityMeasure::Create("mi")->GetNameOfClass(), "MutualInformationMeasure");
  EXPECT_STREQ(itk::SimilarityMeasure::Create("gc")->GetNameOfClass(), "GradientCorrelationMeasure");
  EXPECT_EQ(itk::SimilarityMeasure::GetDescription("gc"), "gradient correlation");
  try
  {
    itk::SimilarityMeasure::Create("ssd");
    ADD_FAILURE() << "an unknown name was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_NE(message.find("'ssd'"), std::string::npos) << message;
    EXPECT_NE(message.find("'cc', 'mi', 'gc'"), std::string::npos) << message; // and 'msd', this test's
  }
  // A name registered twice keeps the first.
  EXPECT_FALSE(itk::SimilarityMeasure::RegisterMeasure(
    "cc", "another", [] { return itk::SimilarityMeasure::Pointer(MeanSquaredDifferenceMeasure::New()); }));
  EXPECT_STREQ(itk::SimilarityMeasure::Create("cc")->GetNameOfClass(), "CorrelationCoefficientMeasure");
}

// MI bins the radiograph once (SetRadiograph): its values equal, to the bit, those of the measure binning it at
// each evaluation (the bins changed after SetRadiograph), and those of the partial-volume histogram written out here
// (Maes et al. 1997: bilinear weights on both axes, the radiograph over its own range), with and without a mask.
TEST(SimilarityMeasure, MutualInformationBinsTheRadiographOnce)
{
  constexpr std::size_t                 width = 37, height = 23, n = width * height;
  std::mt19937                          random(11);
  std::uniform_real_distribution<float> value(-1.0f, 3.0f);
  std::vector<float>                    a(n), b(n);
  std::vector<unsigned char>            used(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    a[k] = value(random);
    b[k] = 0.7f * a[k] + 0.5f * value(random); // related, not equal
    used[k] = (k % 7) != 3;
  }
  const auto direct = [&](const unsigned char * mask, unsigned int bins, double bLow, double bHigh) {
    float lo = 1e30f, hi = -1e30f;
    for (std::size_t k = 0; k < n; ++k)
    {
      if (!mask || mask[k])
      {
        lo = std::min(lo, a[k]);
        hi = std::max(hi, a[k]);
      }
    }
    std::vector<double> joint(bins * bins, 0.0), pa(bins, 0.0), pb(bins, 0.0);
    double              count = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      if (mask && !mask[k])
      {
        continue;
      }
      const double x = std::clamp((a[k] - double(lo)) * (bins - 1) / (double(hi) - lo), 0.0, bins - 1.0);
      const double y = std::clamp((b[k] - bLow) * (bins - 1) / (bHigh - bLow), 0.0, bins - 1.0);
      const auto   i = std::min(static_cast<unsigned int>(x), bins - 2),
                 j = std::min(static_cast<unsigned int>(y), bins - 2);
      for (unsigned int di = 0; di < 2; ++di)
      {
        for (unsigned int dj = 0; dj < 2; ++dj)
        {
          joint[(i + di) * bins + j + dj] += (di ? x - i : 1 - (x - i)) * (dj ? y - j : 1 - (y - j));
        }
      }
      ++count;
    }
    double mi = 0.0;
    for (auto & p : joint)
    {
      p /= count;
    }
    for (unsigned int i = 0; i < bins; ++i)
    {
      for (unsigned int j = 0; j < bins; ++j)
      {
        pa[i] += joint[i * bins + j];
        pb[j] += joint[i * bins + j];
      }
    }
    for (unsigned int i = 0; i < bins; ++i)
    {
      for (unsigned int j = 0; j < bins; ++j)
      {
        const double p = joint[i * bins + j];
        mi += p > 0.0 ? p * std::log(p / (pa[i] * pb[j])) : 0.0;
      }
    }
    return -mi;
  };
  const unsigned char * usedPixels = used.data();
  for (const unsigned char * mask : { static_cast<const unsigned char *>(nullptr), usedPixels })
  {
    for (const unsigned int bins : { 32u, 12u })
    {
      auto once = itk::SimilarityMeasure::Create("mi");
      once->SetNumberOfHistogramBins(bins);
      once->SetRadiograph(a.data(), width, height, mask);
      auto each = itk::SimilarityMeasure::Create("mi");
      each->SetNumberOfHistogramBins(bins + 1); // binned for other bins: bins the radiograph at each evaluation
      each->SetRadiograph(a.data(), width, height, mask);
      each->SetNumberOfHistogramBins(bins);
      for (const auto & [bLow, bHigh] : std::vector<std::pair<double, double>>{ { -1.5, 3.5 }, { 0.0, 1.0 } })
      {
        const double value = once->Evaluate(b.data(), bLow, bHigh);
        EXPECT_EQ(value, each->Evaluate(b.data(), bLow, bHigh)) << bins << " bins, mask " << (mask != nullptr);
        EXPECT_NEAR(value, direct(mask, bins, bLow, bHigh), 1e-12) << bins << " bins, mask " << (mask != nullptr);
        EXPECT_LT(value, -0.05) << "related images share information";
      }
    }
  }
}

TEST(SimilarityMeasure, AMeasureAddedByOneClassAndOneLineIsTheMetricsByName)
{
  ASSERT_TRUE(MeanSquaredDifferenceRegistered);
  EXPECT_TRUE(itk::SimilarityMeasure::IsRegistered("msd"));
  const auto & s = Shared();
  const auto   half = MakeMask([](unsigned int i, unsigned int) { return i < Width / 2; });
  for (const MaskType * mask : { static_cast<const MaskType *>(nullptr), static_cast<const MaskType *>(half) })
  {
    const auto metric = MakeMetric("msd", mask);
    EXPECT_EQ(metric->GetSimilarityName(), "msd");
    EXPECT_EQ(metric->GetSupremum(), 1e300);
    const double value = metric->GetValue(s.moved);
    // The oracle: the mean squared difference computed here, over the pixels the mask keeps.
    const float * a = s.fixed->GetBufferPointer();
    const float * b = metric->GetLastDRR()->GetBufferPointer();
    double        sum = 0.0;
    std::size_t   count = 0;
    for (unsigned int j = 0; j < Height; ++j)
    {
      for (unsigned int i = 0; i < (mask ? Width / 2 : Width); ++i)
      {
        const double d = double{ a[i + j * Width] } - b[i + j * Width];
        sum += d * d;
        ++count;
      }
    }
    EXPECT_GT(value, 0.0);
    EXPECT_NEAR(value, sum / count, 1e-12 * sum / count);
    // The exact pose gives 0: the radiograph is the ray-cast DRR of the pose (3, 0, -2, 0, 0, 2).
    EXPECT_NEAR(metric->GetValue(s.geometry->MakeRegistrationParameters({ { 3, 0, -2, 0, 0, 2 } })), 0.0, 1e-9);
  }
  // The metric refuses a name nobody registered, naming it.
  auto metric = MetricType::New();
  EXPECT_THROW(metric->SetSimilarityName("nothing"), itk::ExceptionObject);
  EXPECT_EQ(metric->GetSimilarityName(), "mi");
}

TEST(SimilarityMeasure, ARegistrationTakesTheAddedMeasureByItsName)
{
  // The measure added above, chosen by name in a registration's settings as "cc" or "mi" are: the ray-cast
  // registration of a ray-cast radiograph of the pose (3, 0, -2, 0, 0, 2) finds it.
  const auto & s = Shared();
  auto         render = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  render->SetInput(s.ct);
  render->SetGeometry(s.geometry);
  const itk::ProjectionGeometry::PoseType truth{ { 3, 0, -2, 0, 0, 2 } };
  render->SetPose(truth);
  render->ConvertHUToAttenuationOn();
  render->Update();
  auto                              registration = itk::RadiographRegistration::New();
  itk::RadiographRegistration::View view;
  view.radiograph = render->GetOutput();
  view.geometry = s.geometry;
  registration->AddView(view);
  registration->SetCT(s.ct);
  auto settings = registration->GetSettings();
  settings.similarity = "msd";
  settings.collimator = false;
  settings.numberOfThreads = 2;
  registration->SetSettings(settings);
  registration->Update();
  EXPECT_EQ(registration->GetMetricName(), "msd");
  EXPECT_NE(registration->GetResultAsJSON().find("\"metric\": \"msd\""), std::string::npos)
    << registration->GetResultAsJSON();
  // Within 0.5 mm and 0.5 degrees on every axis (the depth, along the beam, is the loosest).
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NEAR(registration->GetPose()[k], truth[k], 0.5) << "axis " << k;
  }
  // A name nobody registered is refused by the settings, naming the field.
  settings.similarity = "nothing";
  try
  {
    registration->SetSettings(settings);
    ADD_FAILURE() << "an unknown measure was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()).rfind("similarity: ", 0), 0u) << e.GetDescription();
  }
}

namespace
{
// A seeded image of smooth blobs (Gaussians of 2 to 4 pixels at random places), w x h pixels; shift moves it by
// (dx, 0) pixels: the same blobs, drawn dx pixels to the right.
std::vector<float>
Blobs(std::uint64_t seed, std::size_t w, std::size_t h, double dx, double amplitude)
{
  std::mt19937_64                        random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<float>                     image(w * h, 0.0f);
  for (int k = 0; k < 60; ++k)
  {
    const double cx = unit(random) * w, cy = unit(random) * h, sigma = 2.0 + 2.0 * unit(random);
    const double a = amplitude * (0.5 + unit(random));
    for (std::size_t j = 0; j < h; ++j)
    {
      for (std::size_t i = 0; i < w; ++i)
      {
        const double x = i - cx - dx, y = j - cy;
        image[i + j * w] += static_cast<float>(a * std::exp(-(x * x + y * y) / (2 * sigma * sigma)));
      }
    }
  }
  return image;
}

itk::PatchGradientCorrelationMeasure::Pointer
MakePatchGC(unsigned int patch, double sigma, double trim)
{
  auto m = itk::PatchGradientCorrelationMeasure::New();
  m->SetPatchSize(patch);
  m->SetSigma(sigma);
  m->SetTrimFraction(trim);
  return m;
}
} // namespace

TEST(PatchGradientCorrelation, OnePatchUnsmoothedUntrimmedIsGradientCorrelation)
{
  // The oracle: GradientCorrelationMeasure on the same pixels. One patch covering the image, no smoothing and no
  // trimming make the same sums (to rounding: 1e-12), with and without a mask.
  const std::size_t          w = 40, h = 30;
  const auto                 a = Blobs(1, w, h, 0.0, 1.0), b = Blobs(2, w, h, 0.0, 1.0);
  std::vector<unsigned char> mask(w * h, 0);
  for (std::size_t j = 3; j < 25; ++j)
    for (std::size_t i = 5; i < 37; ++i)
      mask[i + j * w] = 1;
  for (const unsigned char * used :
       { static_cast<const unsigned char *>(nullptr), static_cast<const unsigned char *>(mask.data()) })
  {
    auto gc = itk::GradientCorrelationMeasure::New();
    gc->SetRadiograph(a.data(), w, h, used);
    auto pgc = MakePatchGC(40, 0.0, 0.0); // one patch: the box is 40 x 30 at most, a quarter of 40² is 400
    pgc->SetRadiograph(a.data(), w, h, used);
    ASSERT_EQ(pgc->GetNumberOfPatches(), 1u);
    EXPECT_EQ(pgc->GetNumberOfComparedPixels(), gc->GetNumberOfComparedPixels());
    EXPECT_NEAR(pgc->Evaluate(b.data(), 0, 1), gc->Evaluate(b.data(), 0, 1), 1e-12);
    EXPECT_NEAR(pgc->Evaluate(a.data(), 0, 1), -1.0, 1e-12);
  }
  EXPECT_STREQ(itk::SimilarityMeasure::Create("pgc")->GetNameOfClass(), "PatchGradientCorrelationMeasure");
}

TEST(PatchGradientCorrelation, PatchesWhereSomethingMovedAreOutvoted)
{
  // The radiograph: a "bone" B everywhere and, over a band of an eighth of the image, a stronger "organ" C that
  // moved 3 pixels to the right. The DRRs at shifts s move both (the CT holds both where they were planned):
  // B(x - s) + C(x - s). Over all pixels GC follows the organ (its best shift is not 0); the patches' trimmed
  // mean follows the bone: its best shift is 0, where every patch outside the band correlates to 1.
  const std::size_t w = 96, h = 96, band = 12; // rows 0..11: in the first row of patches (6 of 36)
  auto              radiograph = Blobs(3, w, h, 0.0, 1.0);
  const auto        organMoved = Blobs(4, w, h, 3.0, 6.0);
  for (std::size_t k = 0; k < band * w; ++k)
    radiograph[k] += organMoved[k];
  auto gc = itk::GradientCorrelationMeasure::New();
  gc->SetRadiograph(radiograph.data(), w, h, nullptr);
  auto pgc = MakePatchGC(16, 1.0, 0.25);
  pgc->SetRadiograph(radiograph.data(), w, h, nullptr);
  EXPECT_EQ(pgc->GetNumberOfPatches(), 36u);
  int    bestGC = 99, bestPGC = 99;
  double valueGC = 1, valuePGC = 1;
  for (int s = -5; s <= 5; ++s)
  {
    auto       drr = Blobs(3, w, h, s, 1.0);
    const auto organ = Blobs(4, w, h, s, 6.0);
    for (std::size_t k = 0; k < band * w; ++k)
      drr[k] += organ[k];
    const double g = gc->Evaluate(drr.data(), 0, 1), p = pgc->Evaluate(drr.data(), 0, 1);
    if (g < valueGC)
    {
      valueGC = g;
      bestGC = s;
    }
    if (p < valuePGC)
    {
      valuePGC = p;
      bestPGC = s;
    }
  }
  EXPECT_NE(bestGC, 0) << "the organ does not pull GC: the test cannot tell the two apart";
  EXPECT_EQ(bestPGC, 0);
  // At shift 0 the patches outside the band are the radiograph's own: 1 to rounding; the trimmed mean too.
  auto       drr = Blobs(3, w, h, 0.0, 1.0);
  const auto organ = Blobs(4, w, h, 0.0, 6.0);
  for (std::size_t k = 0; k < band * w; ++k)
    drr[k] += organ[k];
  const auto patches = pgc->EvaluatePatches(drr.data());
  ASSERT_EQ(patches.size(), 36u);
  for (std::size_t p = 6; p < 36; ++p) // patch rows 1 to 5: below the band and its smoothing
    EXPECT_NEAR(patches[p], 1.0, 1e-6) << "patch " << p;
  EXPECT_NEAR(valuePGC, -1.0, 1e-6);
}

TEST(PatchGradientCorrelation, PixelsNotUsedChangeNothingAndTooFewAreOnePatch)
{
  // The smoothing is restricted to the pixels used: what lies outside the mask (a collimated border) does not
  // leak in; the value is the same to the bit whatever the pixels outside hold.
  const std::size_t          w = 64, h = 48;
  const auto                 a = Blobs(5, w, h, 0.0, 1.0), b = Blobs(5, w, h, 1.0, 1.0);
  std::vector<unsigned char> mask(w * h, 0);
  for (std::size_t j = 6; j < 42; ++j)
    for (std::size_t i = 8; i < 56; ++i)
      mask[i + j * w] = 1;
  auto pgc = MakePatchGC(16, 1.5, 0.25);
  pgc->SetRadiograph(a.data(), w, h, mask.data());
  const double value = pgc->Evaluate(b.data(), 0, 1);
  EXPECT_LT(value, -0.5);
  EXPECT_GT(value, -0.999);
  auto aBorder = a, bBorder = b;
  for (std::size_t k = 0; k < w * h; ++k)
  {
    if (!mask[k])
    {
      aBorder[k] = 1000.0f + k;
      bBorder[k] = -500.0f;
    }
  }
  auto other = MakePatchGC(16, 1.5, 0.25);
  other->SetRadiograph(aBorder.data(), w, h, mask.data());
  EXPECT_EQ(other->Evaluate(bBorder.data(), 0, 1), value);
  // A mask of 6 x 6 pixels leaves 16 pixels whose 3 x 3 neighbourhood is used, fewer than a quarter of a 16 x 16
  // patch (64): they are one patch, the gradient correlation of the smoothed images (the oracle: the measure with
  // one patch covering the image and no trimming, 1e-12).
  std::vector<unsigned char> small(w * h, 0);
  for (std::size_t j = 10; j < 16; ++j)
    for (std::size_t i = 10; i < 16; ++i)
      small[i + j * w] = 1;
  auto few = MakePatchGC(16, 1.0, 0.25);
  few->SetRadiograph(a.data(), w, h, small.data());
  EXPECT_EQ(few->GetNumberOfPatches(), 1u);
  EXPECT_EQ(few->GetNumberOfComparedPixels(), 16u);
  auto whole = MakePatchGC(64, 1.0, 0.0);
  whole->SetRadiograph(a.data(), w, h, small.data());
  EXPECT_NEAR(few->Evaluate(b.data(), 0, 1), whole->Evaluate(b.data(), 0, 1), 1e-12);
  // No pixel with its 3 x 3 neighbourhood used: refused, as GC refuses.
  std::vector<unsigned char> line(w * h, 0);
  for (std::size_t i = 0; i < w; ++i)
    line[i + 20 * w] = 1;
  auto refused = MakePatchGC(16, 1.0, 0.25);
  EXPECT_THROW(refused->SetRadiograph(a.data(), w, h, line.data()), itk::ExceptionObject);
}
