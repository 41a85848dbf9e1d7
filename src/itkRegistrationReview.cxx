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
#include "itkRegistrationReview.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRadiographRegistration.h"

#include "itkCannyEdgeDetectionImageFilter.h"
#include "itkDiscreteGaussianImageFilter.h"
#include "itkGradientMagnitudeImageFilter.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace itk
{
namespace
{
using ImageType = RegistrationReview::ImageType;

std::size_t
PixelCount(const ImageBase<2> * image)
{
  const auto & size = image->GetBufferedRegion().GetSize();
  return size[0] * size[1];
}

void
VerifySameGrid(const ImageType * a, const ImageType * b)
{
  if (a->GetBufferedRegion().GetSize() != b->GetBufferedRegion().GetSize())
  {
    const auto & sa = a->GetBufferedRegion().GetSize();
    const auto & sb = b->GetBufferedRegion().GetSize();
    lfdrrExceptionMacro("the review's images differ in size: " << sa[0] << "x" << sa[1] << " and " << sb[0] << "x"
                                                               << sb[1]);
  }
}

ImageType::Pointer
NewLike(const ImageType * image)
{
  auto out = ImageType::New();
  out->CopyInformation(image);
  out->SetRegions(image->GetBufferedRegion());
  out->Allocate();
  return out;
}

// A copy with unit spacing and the origin at 0: the edge filters then work in pixels whatever the detector.
ImageType::Pointer
InPixels(const ImageType * image)
{
  auto out = ImageType::New();
  out->SetRegions(image->GetBufferedRegion().GetSize());
  out->Allocate();
  std::copy(image->GetBufferPointer(), image->GetBufferPointer() + PixelCount(image), out->GetBufferPointer());
  return out;
}
} // namespace

ImageType::Pointer
RegistrationReview::Normalise(const ImageType * image, const UseType & use)
{
  const std::size_t n = PixelCount(image);
  if (!use.empty() && use.size() != n)
  {
    lfdrrExceptionMacro("the review's mask has " << use.size() << " pixels, the image " << n);
  }
  const float * p = image->GetBufferPointer();
  double        sum = 0.0, count = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    if (use.empty() || use[k])
    {
      sum += p[k];
      count += 1.0;
    }
  }
  if (count == 0.0)
  {
    lfdrrExceptionMacro("the review's mask uses no pixel");
  }
  const double mean = sum / count;
  double       squares = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    if (use.empty() || use[k])
    {
      squares += (p[k] - mean) * (p[k] - mean);
    }
  }
  // An image the same at every pixel used (a DRR that misses the CT) is shown as 0 there, not refused.
  const double sd = std::sqrt(squares / count);
  const double scale = sd > 0.0 && std::isfinite(sd) ? 1.0 / sd : 0.0;
  auto         out = NewLike(image);
  float *      q = out->GetBufferPointer();
  for (std::size_t k = 0; k < n; ++k)
  {
    q[k] = static_cast<float>((p[k] - mean) * scale);
  }
  return out;
}

ImageType::Pointer
RegistrationReview::Difference(const ImageType * a, const ImageType * b, const UseType & use)
{
  VerifySameGrid(a, b);
  const auto        na = Normalise(a, use);
  const auto        nb = Normalise(b, use);
  auto              out = NewLike(a);
  const std::size_t n = PixelCount(a);
  for (std::size_t k = 0; k < n; ++k)
  {
    out->GetBufferPointer()[k] = use.empty() || use[k] ? na->GetBufferPointer()[k] - nb->GetBufferPointer()[k] : 0.0f;
  }
  return out;
}

RegistrationReview::MaskImageType::Pointer
RegistrationReview::Edges(const ImageType * image)
{
  const auto pixels = InPixels(image);
  // The thresholds from the gradient magnitude of the image smoothed as Canny smooths it (the same derivative
  // operator, in pixels): a quantile, so that the edges do not depend on the image's scale.
  auto smooth = DiscreteGaussianImageFilter<ImageType, ImageType>::New();
  smooth->SetInput(pixels);
  smooth->SetVariance(EdgeVariance);
  auto gradient = GradientMagnitudeImageFilter<ImageType, ImageType>::New();
  gradient->SetInput(smooth->GetOutput());
  gradient->Update();
  const float *      g = gradient->GetOutput()->GetBufferPointer();
  std::vector<float> magnitudes(g, g + PixelCount(image));
  const auto         at = magnitudes.begin() + static_cast<std::ptrdiff_t>(EdgeUpperQuantile * (magnitudes.size() - 1));
  std::nth_element(magnitudes.begin(), at, magnitudes.end());
  const float upper = *at;

  auto out = MaskImageType::New();
  out->CopyInformation(image);
  out->SetRegions(image->GetBufferedRegion());
  out->Allocate();
  out->FillBuffer(0);
  if (!(upper > 0.0f))
  {
    return out; // a flat image has no edges
  }
  auto canny = CannyEdgeDetectionImageFilter<ImageType, ImageType>::New();
  canny->SetInput(pixels);
  canny->SetVariance(EdgeVariance);
  canny->SetUpperThreshold(upper);
  canny->SetLowerThreshold(0.5f * upper);
  canny->Update();
  const float * e = canny->GetOutput()->GetBufferPointer();
  std::transform(e, e + PixelCount(image), out->GetBufferPointer(), [](float v) { return v > 0.0f ? 1 : 0; });
  return out;
}

ImageType::Pointer
RegistrationReview::Checkerboard(const ImageType * a, const ImageType * b, unsigned int square)
{
  VerifySameGrid(a, b);
  if (square == 0)
  {
    lfdrrExceptionMacro("the checkerboard's square must be at least 1 pixel");
  }
  auto         out = NewLike(a);
  const auto & size = a->GetBufferedRegion().GetSize();
  for (std::size_t j = 0; j < size[1]; ++j)
  {
    for (std::size_t i = 0; i < size[0]; ++i)
    {
      const std::size_t k = j * size[0] + i;
      out->GetBufferPointer()[k] =
        ((i / square) + (j / square)) % 2 == 0 ? a->GetBufferPointer()[k] : b->GetBufferPointer()[k];
    }
  }
  return out;
}

ImageType::Pointer
RegistrationReview::RescaleToUnitRange(const ImageType * image)
{
  const std::size_t n = PixelCount(image);
  const float *     p = image->GetBufferPointer();
  const auto        range = std::minmax_element(p, p + n);
  const double      low = n ? *range.first : 0.0;
  const double      width = n ? std::max(1e-12, double(*range.second) - low) : 1.0;
  auto              out = NewLike(image);
  for (std::size_t k = 0; k < n; ++k)
  {
    out->GetBufferPointer()[k] = static_cast<float>((p[k] - low) / width);
  }
  return out;
}

unsigned int
RegistrationReview::DefaultCheckerboardSquare(const ProjectionGeometry & geometry)
{
  const auto & size = geometry.GetDetectorSize();
  return std::max<unsigned int>(4, static_cast<unsigned int>(std::max(size[0], size[1]) / 8));
}

std::string
RegistrationReview::DirectionLetters(const VectorType & direction)
{
  static constexpr char positive[3] = { 'L', 'P', 'H' };
  static constexpr char negative[3] = { 'R', 'A', 'F' };
  const double          norm = direction.GetNorm();
  if (!(norm > 0.0) || !std::isfinite(norm))
  {
    lfdrrExceptionMacro("a direction of length " << norm << " has no orientation letters");
  }
  int axes[3] = { 0, 1, 2 };
  // Largest component first; ties keep x, y, z order.
  std::stable_sort(axes, axes + 3, [&](int a, int b) { return std::abs(direction[a]) > std::abs(direction[b]); });
  auto        letter = [&](int axis) { return direction[axis] > 0.0 ? positive[axis] : negative[axis]; };
  std::string letters(1, letter(axes[0]));
  if (std::abs(direction[axes[1]]) / norm >= ObliqueComponent)
  {
    letters += letter(axes[1]);
  }
  return letters;
}

RegistrationReview::Orientation
RegistrationReview::OrientationOf(const ProjectionGeometry & geometry)
{
  const VectorType & u = geometry.GetDetectorU();
  const VectorType & v = geometry.GetDetectorV();
  Orientation        o;
  o.right = DirectionLetters(u);
  o.left = DirectionLetters(-u);
  o.bottom = DirectionLetters(v);
  o.top = DirectionLetters(-v);
  return o;
}

double
RegistrationReview::ScaleBarPixels(const ProjectionGeometry & geometry, double millimetres)
{
  const VectorType n = geometry.GetDetectorNormal();
  const double     sid = std::abs((geometry.GetDetectorOrigin() - geometry.GetSourcePoint()) * n);
  const double     sad = std::abs((geometry.GetIsocenter() - geometry.GetSourcePoint()) * n);
  if (!(sad > 0.0))
  {
    lfdrrExceptionMacro("the isocenter lies in the source's plane parallel to the detector: no magnification");
  }
  return millimetres * (sid / sad) / geometry.GetDetectorSpacing()[0];
}

double
RegistrationReview::GantryAngle(const ProjectionGeometry & geometry)
{
  const auto d = geometry.GetSourcePoint() - geometry.GetIsocenter();
  double     g = std::atan2(d[0], -d[1]) * 180.0 / Math::pi;
  if (g < 0.0)
  {
    g += 360.0;
  }
  return g >= 360.0 ? 0.0 : g;
}

std::vector<RegistrationReview::Mark>
RegistrationReview::Marks(const MarkerRegistration::Result & result, unsigned int view)
{
  std::vector<Mark> marks;
  for (const auto & marker : result.markers)
  {
    Mark mark;
    mark.found = view < marker.found.size() ? marker.found[view] : std::nullopt;
    mark.predicted = view < marker.predicted.size() ? marker.predicted[view] : std::nullopt;
    mark.moved = marker.moved;
    if (mark.found || mark.predicted)
    {
      marks.push_back(mark);
    }
  }
  return marks;
}

std::vector<RegistrationReview::MarkPixel>
RegistrationReview::MarkPixels(const std::vector<Mark> & marks, unsigned int nu, unsigned int nv, int w, int h)
{
  if (nu == 0 || nv == 0 || w <= 0 || h <= 0)
  {
    lfdrrExceptionMacro("the review's marks need a detector and a panel of at least one pixel: "
                        << nu << "x" << nv << " on " << w << "x" << h);
  }
  // The inverse of the panel's sampling (u = (x + 0.5) nu / w - 0.5): the panel's point of a detector point.
  const double sx = static_cast<double>(w) / nu, sy = static_cast<double>(h) / nv;
  auto         at = [&](const MarkerRegistration::PixelType & p) {
    return std::array<double, 2>{ { (p[0] + 0.5) * sx - 0.5, (p[1] + 0.5) * sy - 0.5 } };
  };
  std::vector<MarkPixel> pixels;
  auto                   add = [&](int x, int y, bool found, bool moved) {
    if (x >= 0 && y >= 0 && x < w && y < h)
    {
      pixels.push_back({ x, y, found, moved });
    }
  };
  for (const auto & mark : marks)
  {
    if (mark.found)
    {
      // The ring: every pixel whose centre lies within half a pixel of the circle.
      const auto c = at(*mark.found);
      const int  r = MarkRadius;
      for (int y = static_cast<int>(std::floor(c[1])) - r - 1; y <= static_cast<int>(std::ceil(c[1])) + r + 1; ++y)
      {
        for (int x = static_cast<int>(std::floor(c[0])) - r - 1; x <= static_cast<int>(std::ceil(c[0])) + r + 1; ++x)
        {
          if (std::abs(std::hypot(x - c[0], y - c[1]) - r) <= 0.5)
          {
            add(x, y, true, mark.moved);
          }
        }
      }
    }
  }
  for (const auto & mark : marks)
  {
    if (mark.predicted)
    {
      // The cross (x): the two diagonals through the pixel nearest the projection.
      const auto c = at(*mark.predicted);
      const int  cx = static_cast<int>(std::lround(c[0])), cy = static_cast<int>(std::lround(c[1]));
      for (int d = -MarkRadius; d <= MarkRadius; ++d)
      {
        add(cx + d, cy + d, false, mark.moved);
        add(cx + d, cy - d, false, mark.moved);
      }
    }
  }
  return pixels;
}

RegistrationReview::View
RegistrationReview::Make(const RadiographRegistration & registration, unsigned int view, unsigned int square)
{
  const auto & geometry = *registration.GetView(view).geometry;
  const auto & result = registration.GetViewResult(view);
  const auto   prepared = registration.PrepareView(view);
  View         row;
  row.name = registration.GetView(view).name;
  row.gantry = GantryAngle(geometry);
  row.use = prepared.use;
  row.square = square > 0 ? square : DefaultCheckerboardSquare(geometry);
  row.similarity = result.similarity;
  row.radiograph = Normalise(prepared.lineIntegrals, row.use);
  row.startDRR = Normalise(registration.RenderDRR(view, registration.GetResult().initialPose), row.use);
  row.answerDRR = Normalise(result.finalDRR, row.use);
  row.difference = Difference(prepared.lineIntegrals, result.finalDRR, row.use);
  row.edges = Edges(result.finalDRR);
  row.checkerboard = Checkerboard(row.radiograph, row.answerDRR, row.square);
  row.orientation = OrientationOf(geometry);
  row.scaleBarPixels = ScaleBarPixels(geometry);
  if (registration.GetResult().markers)
  {
    // The markers' points are on the view's detector grid; the review's images may be on another (binned).
    row.marks = Marks(*registration.GetResult().markers, view);
    const auto & detector = geometry.GetDetectorSize();
    const auto & size = row.radiograph->GetBufferedRegion().GetSize();
    const double fu = static_cast<double>(size[0]) / detector[0], fv = static_cast<double>(size[1]) / detector[1];
    if (fu != 1.0 || fv != 1.0)
    {
      for (auto & mark : row.marks)
      {
        for (auto * p : { &mark.found, &mark.predicted })
        {
          if (*p)
          {
            **p = { { ((**p)[0] + 0.5) * fu - 0.5, ((**p)[1] + 0.5) * fv - 0.5 } };
          }
        }
      }
    }
  }
  return row;
}
} // namespace itk
