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
// PenalisedImageToImageMetric: equal to the wrapped metric inside the box, continuous across it, growing
// with the distance outside and above every inside value beyond the transition shell; and Powell in
// ImageRegistrationMethod finding a shift inside the box, or the box's edge when the true shift lies beyond.
#include "itkPenalisedImageToImageMetric.h"
#include "itkImageRegistrationMethod.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkNormalizedCorrelationImageToImageMetric.h"
#include "itkPowellOptimizer.h"
#include "itkTranslationTransform.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <gtest/gtest.h>

namespace
{
using ImageType = itk::Image<float, 2>;
using TransformType = itk::TranslationTransform<double, 2>;
using CCType = itk::NormalizedCorrelationImageToImageMetric<ImageType, ImageType>;
using PenalisedType = itk::PenalisedImageToImageMetric<ImageType, ImageType>;
using ParametersType = PenalisedType::ParametersType;

ImageType::Pointer
Blob(double cx, double cy)
{
  auto image = ImageType::New();
  image->SetRegions(ImageType::SizeType{ { 64, 64 } });
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const double x = it.GetIndex()[0] - 32.0 - cx, y = it.GetIndex()[1] - 32.0 - cy;
    it.Set(
      static_cast<float>(std::exp(-(x * x + 2 * y * y) / 60.0) + 0.5 * std::exp(-((x - 8) * (x - 8) + y * y) / 20.0)));
  }
  return image;
}

ParametersType
P(double a, double b)
{
  ParametersType p(2);
  p[0] = a;
  p[1] = b;
  return p;
}

struct Set
{
  CCType::Pointer        cc = CCType::New();
  PenalisedType::Pointer metric = PenalisedType::New();
  TransformType::Pointer transform = TransformType::New();
};

Set
Make(double sx, double sy)
{
  Set        s;
  const auto fixed = Blob(0, 0);
  s.metric->SetMetric(s.cc);
  s.cc->SubtractMeanOn();
  s.metric->SetFixedImage(fixed);
  s.metric->SetMovingImage(Blob(sx, sy));
  s.metric->SetTransform(s.transform);
  s.metric->SetInterpolator(itk::LinearInterpolateImageFunction<ImageType, double>::New());
  s.metric->SetFixedImageRegion(fixed->GetLargestPossibleRegion());
  s.metric->SetBox(P(0, 0), P(5, 5));
  s.metric->SetSupremumOfMetric(1.0); // -CC <= 1
  s.metric->Initialize();
  return s;
}
} // namespace

TEST(PenalisedImageToImageMetric, InsideContinuousGrowingAndAboveOutside)
{
  Set    s = Make(2, -1);
  double insideMax = -1e9;
  for (double a = -5; a <= 5; a += 1.25)
  {
    for (double b = -5; b <= 5; b += 1.25)
    {
      const double v = s.metric->GetValue(P(a, b));
      EXPECT_DOUBLE_EQ(v, s.cc->GetValue(P(a, b)));
      insideMax = std::max(insideMax, v);
    }
  }
  // Continuous across each face.
  for (const auto & edge : { P(5, 1), P(-5, 2), P(1, 5), P(0.5, -5), P(5, 5) })
  {
    ParametersType in(edge), out(edge);
    for (unsigned i = 0; i < 2; ++i)
    {
      in[i] = edge[i] * (1 - 1e-7);
      out[i] = edge[i] * (1 + 1e-7);
    }
    EXPECT_NEAR(s.metric->GetValue(in), s.metric->GetValue(out), 1e-3) << edge;
  }
  // Growing with the distance along outward paths, and above every inside value beyond the shell.
  double previous = s.metric->GetValue(P(5, 1));
  for (double d : { 0.001, 0.004, 0.01, 0.05, 0.5, 3.0, 100.0 })
  {
    const double v = s.metric->GetValue(P(5 * (1 + d), 1));
    EXPECT_GT(v, previous) << d;
    previous = v;
    if (d >= s.metric->GetTransitionWidth())
    {
      EXPECT_GT(v, insideMax);
      EXPECT_GE(v, 1.0 + d - 1e-9);
    }
  }
  EXPECT_TRUE(std::isfinite(s.metric->GetValue(P(1e6, -1e6))));
  EXPECT_DOUBLE_EQ(s.metric->DistanceFromBox(P(7.5, -10)), 0.5 + 1.0);
  PenalisedType::DerivativeType derivative;
  EXPECT_THROW(s.metric->GetDerivative(P(0, 0), derivative), itk::ExceptionObject);
  EXPECT_THROW(s.metric->SetBox(P(0, 0), ParametersType(3)), itk::ExceptionObject);
  EXPECT_THROW(s.metric->SetBox(P(0, 0), P(1, 0)), itk::ExceptionObject);
}

TEST(PenalisedImageToImageMetric, BoxInOtherCoordinates)
{
  // A box on y = (a + b, a - b): inside and outside decided in y, and g taken at the box's point nearest in
  // y, mapped back; without the maps the same parameters are inside.
  Set  s = Make(2, -1);
  auto toBox = [](const ParametersType & x) { return P(x[0] + x[1], x[0] - x[1]); };
  auto fromBox = [](const ParametersType & y) { return P(0.5 * (y[0] + y[1]), 0.5 * (y[0] - y[1])); };
  EXPECT_DOUBLE_EQ(s.metric->DistanceFromBox(P(4, 3)), 0.0);
  s.metric->SetBoxCoordinates(toBox, fromBox);
  EXPECT_DOUBLE_EQ(s.metric->DistanceFromBox(P(4, 3)), 2.0 / 5.0); // y = (7, 1): 2 beyond the face at 5
  EXPECT_DOUBLE_EQ(s.metric->DistanceFromBox(P(2, 2)), 0.0);
  EXPECT_DOUBLE_EQ(s.metric->GetValue(P(2, 2)), s.cc->GetValue(P(2, 2)));
  // Continuous at the face y0 = 5, and above the inside beyond the shell.
  const double onFace = s.cc->GetValue(P(2.5, 2.5));
  EXPECT_NEAR(s.metric->GetValue(P(2.5 * (1 + 1e-9), 2.5)), onFace, 1e-3);
  EXPECT_GT(s.metric->GetValue(P(3.0, 2.5)), 1.0);
  EXPECT_THROW(s.metric->SetBoxCoordinates(toBox, nullptr), itk::ExceptionObject);
}

namespace
{
ParametersType
Register(double sx, double sy)
{
  const auto fixed = Blob(0, 0);
  auto       cc = CCType::New();
  cc->SubtractMeanOn();
  auto metric = PenalisedType::New();
  metric->SetMetric(cc);
  metric->SetBox(P(0, 0), P(5, 5));
  metric->SetSupremumOfMetric(1.0);
  auto optimizer = itk::PowellOptimizer::New();
  optimizer->SetStepLength(1.0);
  optimizer->SetStepTolerance(0.01);
  optimizer->SetValueTolerance(1e-6);
  optimizer->SetMaximumIteration(50);
  auto registration = itk::ImageRegistrationMethod<ImageType, ImageType>::New();
  registration->SetMetric(metric);
  registration->SetOptimizer(optimizer);
  registration->SetTransform(TransformType::New());
  registration->SetInterpolator(itk::LinearInterpolateImageFunction<ImageType, double>::New());
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(Blob(sx, sy));
  registration->SetFixedImageRegion(fixed->GetLargestPossibleRegion());
  registration->SetInitialTransformParameters(P(0, 0));
  registration->Update();
  return registration->GetLastTransformParameters();
}
} // namespace

TEST(PenalisedImageToImageMetric, PowellFindsTheShiftInsideAndStopsAtTheBoxOutside)
{
  const auto inside = Register(3.0, -2.0);
  EXPECT_NEAR(inside[0], 3.0, 0.05);
  EXPECT_NEAR(inside[1], -2.0, 0.05);
  // The moving blob is 8 pixels away, the box allows 5: the best allowed shift is on the box's face.
  const auto beyond = Register(8.0, 1.0);
  EXPECT_NEAR(beyond[0], 5.0, 0.05);
  EXPECT_NEAR(beyond[1], 1.0, 0.2);
}
