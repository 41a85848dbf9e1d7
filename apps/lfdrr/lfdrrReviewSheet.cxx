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
// The review sheet of lfdrr register --review: the images RegistrationReview computed, drawn in a grid (a row per
// view) with their labels, the scale bars and the caller's lines of text, off-screen with VTK.
#include "lfdrrPictures.h"
#include "lfdrrVTK.h"

#include <vtkActor2D.h>
#include <vtkImageMapper.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace lfdrr
{
namespace
{
using Review = itk::RegistrationReview;
using RGB = std::array<unsigned char, 3>;

constexpr RGB    Background{ { 24, 24, 24 } };
constexpr RGB    LeftOut{ { 90, 90, 90 } }; // difference: pixels the similarity did not use
constexpr RGB    EdgeColor{ { 40, 255, 40 } };
constexpr RGB    BarColor{ { 255, 215, 0 } };
constexpr RGB    FoundColor{ { 0, 220, 255 } };     // a marker's detection (ring)
constexpr RGB    PredictedColor{ { 255, 0, 255 } }; // its projection at the pose (cross)
constexpr RGB    MovedColor{ { 255, 0, 0 } };       // either, of a marker the registration found moved
constexpr double GreyWindow = 3.0;                  // normalised values -3 ... 3 sd: black ... white
constexpr double DifferenceWindow = 2.0;            // -2 ... 2 sd: blue ... white ... red

// The sheet's pixels, row 0 at the top (VTK's images start at the bottom: flipped when handed over).
struct Canvas
{
  int              width, height;
  std::vector<RGB> pixels;
  void
  Set(int x, int y, const RGB & c)
  {
    if (x >= 0 && y >= 0 && x < width && y < height)
    {
      pixels[static_cast<std::size_t>(y) * width + x] = c;
    }
  }
};

unsigned char
Byte(double v)
{
  return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 255.0)));
}

RGB
Grey(double normalised)
{
  const unsigned char g = Byte((normalised + GreyWindow) / (2.0 * GreyWindow) * 255.0);
  return { { g, g, g } };
}

// A diverging scale centred on white (the ends of Moreland's cool-warm): blue where the DRR is the brighter, red where
// the radiograph is.
RGB
Diverging(double d)
{
  const double   t = std::clamp(d / DifferenceWindow, -1.0, 1.0);
  const double   white[3] = { 242, 242, 242 }, blue[3] = { 59, 76, 192 }, red[3] = { 180, 4, 38 };
  const double * end = t < 0 ? blue : red;
  const double   a = std::abs(t);
  RGB            c;
  for (int k = 0; k < 3; ++k)
  {
    c[k] = Byte(white[k] + a * (end[k] - white[k]));
  }
  return c;
}

// A detector image resampled to the panel: bilinear at the centre of each panel pixel.
struct Sampler
{
  const float * data;
  int           nu, nv;
  double
  At(double x, double y) const
  {
    x = std::clamp(x, 0.0, nu - 1.0);
    y = std::clamp(y, 0.0, nv - 1.0);
    const int    i = std::min(static_cast<int>(x), nu - 2 < 0 ? 0 : nu - 2);
    const int    j = std::min(static_cast<int>(y), nv - 2 < 0 ? 0 : nv - 2);
    const int    i1 = std::min(i + 1, nu - 1), j1 = std::min(j + 1, nv - 1);
    const double fx = x - i, fy = y - j;
    auto         v = [&](int a, int b) { return static_cast<double>(data[static_cast<std::size_t>(b) * nu + a]); };
    return (1 - fy) * ((1 - fx) * v(i, j) + fx * v(i1, j)) + fy * ((1 - fx) * v(i, j1) + fx * v(i1, j1));
  }
};

enum class Panel
{
  Radiograph,
  Start,
  Answer,
  Difference,
  Edges,
  Checkerboard
};
constexpr int NumberOfPanels = 6;

// Draws one panel of a view at (x0, y0), w x h pixels.
void
DrawPanel(Canvas & canvas, const Review::View & view, Panel panel, int x0, int y0, int w, int h)
{
  const auto &  size = view.radiograph->GetLargestPossibleRegion().GetSize();
  const int     nu = static_cast<int>(size[0]), nv = static_cast<int>(size[1]);
  const double  sx = static_cast<double>(nu) / w, sy = static_cast<double>(nv) / h;
  const float * image = panel == Panel::Radiograph || panel == Panel::Edges ? view.radiograph->GetBufferPointer()
                        : panel == Panel::Start                             ? view.startDRR->GetBufferPointer()
                        : panel == Panel::Answer                            ? view.answerDRR->GetBufferPointer()
                        : panel == Panel::Difference                        ? view.difference->GetBufferPointer()
                                                                            : view.checkerboard->GetBufferPointer();
  const Sampler sample{ image, nu, nv };
  const unsigned char * edges = view.edges->GetBufferPointer();
  for (int y = 0; y < h; ++y)
  {
    for (int x = 0; x < w; ++x)
    {
      const double u = (x + 0.5) * sx - 0.5, v = (y + 0.5) * sy - 0.5;
      // The detector pixels under this panel pixel: one or more (a panel smaller than the detector).
      const int i0 = std::min(nu - 1, static_cast<int>(x * sx)), j0 = std::min(nv - 1, static_cast<int>(y * sy));
      const int i1 = std::max(i0 + 1, std::min(nu, static_cast<int>(std::ceil((x + 1) * sx))));
      const int j1 = std::max(j0 + 1, std::min(nv, static_cast<int>(std::ceil((y + 1) * sy))));
      RGB       c;
      if (panel == Panel::Difference)
      {
        const int ni = std::clamp(static_cast<int>(std::lround(u)), 0, nu - 1);
        const int nj = std::clamp(static_cast<int>(std::lround(v)), 0, nv - 1);
        c = view.use.empty() || view.use[static_cast<std::size_t>(nj) * nu + ni] ? Diverging(sample.At(u, v)) : LeftOut;
      }
      else
      {
        c = Grey(sample.At(u, v));
        if (panel == Panel::Edges)
        {
          bool edge = false;
          for (int j = j0; j < j1 && !edge; ++j)
          {
            for (int i = i0; i < i1 && !edge; ++i)
            {
              edge = edges[static_cast<std::size_t>(j) * nu + i] != 0;
            }
          }
          c = edge ? EdgeColor : c;
        }
      }
      canvas.Set(x0 + x, y0 + y, c);
    }
  }
  // A markers registration's points, on the radiograph.
  if (panel == Panel::Radiograph)
  {
    for (const auto & p : Review::MarkPixels(view.marks, nu, nv, w, h))
    {
      canvas.Set(x0 + p.x, y0 + p.y, p.moved ? MovedColor : p.found ? FoundColor : PredictedColor);
    }
  }
}

vtkSmartPointer<vtkTextActor>
Text(const std::string & text, int x, int y, int fontSize, int horizontal, int vertical, bool bold = false,
     bool boxed = false)
{
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  auto * p = actor->GetTextProperty();
  p->SetFontFamilyToArial();
  p->SetFontSize(fontSize);
  p->SetBold(bold);
  p->SetColor(0.93, 0.93, 0.93);
  p->SetShadow(1);
  p->SetShadowOffset(1, -1);
  if (boxed) // on an image: a dark box keeps it legible on white and grey alike
  {
    p->SetShadow(0);
    p->SetBackgroundColor(0.0, 0.0, 0.0);
    p->SetBackgroundOpacity(0.65);
    p->SetFrame(0);
  }
  p->SetJustification(horizontal);
  p->SetVerticalJustification(vertical);
  actor->SetDisplayPosition(x, y);
  return actor;
}

std::string
Fixed(double v, int digits)
{
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
} // namespace

ReviewSheetLayout
ReviewSheetLayout::Of(const std::vector<std::array<unsigned int, 2>> & detectors, std::size_t lines)
{
  ReviewSheetLayout layout;
  layout.width = NumberOfPanels * PanelSide + (NumberOfPanels + 1) * Gap;
  layout.height = Gap;
  for (const auto & d : detectors)
  {
    const int h = static_cast<int>(std::lround(static_cast<double>(PanelSide) * d[1] / std::max(d[0], d[1])));
    layout.panelHeights.push_back(std::max(1, h));
    layout.height += CaptionHeight + TitleHeight + layout.panelHeights.back() + Gap;
  }
  layout.height += static_cast<int>(lines) * LineHeight + Gap;
  return layout;
}

void
WriteReviewSheet(const std::vector<itk::RegistrationReview::View> & views, const std::vector<std::string> & given,
                 const std::string & path)
{
  // Long lines wrapped at a space, the rest indented.
  std::vector<std::string> lines;
  for (std::string line : given)
  {
    while (line.size() > ReviewSheetLayout::CharactersPerLine)
    {
      std::size_t cut = line.rfind(' ', ReviewSheetLayout::CharactersPerLine);
      cut = cut == std::string::npos || cut < 8 ? ReviewSheetLayout::CharactersPerLine : cut;
      lines.push_back(line.substr(0, cut));
      line = "        " + line.substr(cut + (line[cut] == ' ' ? 1 : 0));
    }
    lines.push_back(line);
  }
  if (views.empty())
  {
    throw Error("--review: no view to review");
  }
  std::vector<std::array<unsigned int, 2>> detectors;
  for (const auto & view : views)
  {
    const auto & size = view.radiograph->GetLargestPossibleRegion().GetSize();
    detectors.push_back({ { static_cast<unsigned int>(size[0]), static_cast<unsigned int>(size[1]) } });
  }
  const auto layout = ReviewSheetLayout::Of(detectors, lines.size());
  Canvas     canvas{ layout.width,
                 layout.height,
                 std::vector<RGB>(static_cast<std::size_t>(layout.width) * layout.height, Background) };
  auto       renderer = vtkSmartPointer<vtkRenderer>::New();
  // The pixels as an RGB image drawn 1:1, first, so that the text lies on top; filled at the end.
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(layout.width, layout.height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto mapper = vtkSmartPointer<vtkImageMapper>::New();
  mapper->SetInputData(image);
  mapper->SetColorWindow(255.0);
  mapper->SetColorLevel(127.5);
  auto picture = vtkSmartPointer<vtkActor2D>::New();
  picture->SetMapper(mapper);
  picture->SetPosition(0, 0);
  renderer->AddActor2D(picture);
  // Text goes to display coordinates, whose y grows upwards from the bottom.
  auto         add = [&](vtkSmartPointer<vtkTextActor> actor) { renderer->AddViewProp(actor); };
  auto         up = [&](int y) { return layout.height - 1 - y; };
  const char * titles[NumberOfPanels] = {
    "radiograph",  "DRR at the start", "DRR at the answer", "radiograph - DRR", "DRR edges on the radiograph",
    "checkerboard"
  };
  int top = ReviewSheetLayout::Gap;
  for (std::size_t k = 0; k < views.size(); ++k)
  {
    const auto & view = views[k];
    const int    h = layout.panelHeights[k];
    const int    w = static_cast<int>(std::lround(ReviewSheetLayout::PanelSide * static_cast<double>(detectors[k][0]) /
                                               std::max(detectors[k][0], detectors[k][1])));
    add(Text("view " + std::to_string(k + 1) + ": " + (view.name.empty() ? std::string("(unnamed)") : view.name) +
               "    gantry " + Fixed(view.gantry, 1) + " deg    similarity at the answer " + Fixed(view.similarity, 4),
             ReviewSheetLayout::Gap,
             up(top + ReviewSheetLayout::CaptionHeight / 2),
             15,
             VTK_TEXT_LEFT,
             VTK_TEXT_CENTERED,
             true));
    const int panelTop = top + ReviewSheetLayout::CaptionHeight + ReviewSheetLayout::TitleHeight;
    // The bar: ScaleBarLength at the isocenter, in panel pixels, bottom left.
    const int bar = std::max(1, static_cast<int>(std::lround(view.scaleBarPixels * w / detectors[k][0])));
    for (int p = 0; p < NumberOfPanels; ++p)
    {
      const int x0 = ReviewSheetLayout::Gap + p * (ReviewSheetLayout::PanelSide + ReviewSheetLayout::Gap) +
                     (ReviewSheetLayout::PanelSide - w) / 2;
      std::string title = titles[p];
      if (p == static_cast<int>(Panel::Difference))
      {
        title += " (blue..red: -2..2 sd)";
      }
      if (p == static_cast<int>(Panel::Checkerboard))
      {
        title += " (" + std::to_string(view.square) + " px squares)";
      }
      add(Text(title,
               x0 + w / 2,
               up(top + ReviewSheetLayout::CaptionHeight + ReviewSheetLayout::TitleHeight / 2),
               13,
               VTK_TEXT_CENTERED,
               VTK_TEXT_CENTERED));
      DrawPanel(canvas, view, static_cast<Panel>(p), x0, panelTop, w, h);
      // Orientation letters, in the middle of each border.
      const int m = 4;
      add(Text(view.orientation.left, x0 + m, up(panelTop + h / 2), 15, VTK_TEXT_LEFT, VTK_TEXT_CENTERED, true, true));
      add(Text(
        view.orientation.right, x0 + w - m, up(panelTop + h / 2), 15, VTK_TEXT_RIGHT, VTK_TEXT_CENTERED, true, true));
      add(Text(view.orientation.top, x0 + w / 2, up(panelTop + m), 15, VTK_TEXT_CENTERED, VTK_TEXT_TOP, true, true));
      add(Text(view.orientation.bottom,
               x0 + w / 2,
               up(panelTop + h - 1 - m),
               15,
               VTK_TEXT_CENTERED,
               VTK_TEXT_BOTTOM,
               true,
               true));
      // The scale bar: 3 pixels thick with a dark outline, its length written above it.
      const int bx = x0 + 8, by = panelTop + h - 10;
      for (int y = by - 2; y <= by + 2; ++y)
      {
        for (int x = bx - 1; x <= bx + std::min(bar, w - 16); ++x)
        {
          const bool inside = y >= by - 1 && y <= by + 1 && x >= bx && x < bx + std::min(bar, w - 16);
          canvas.Set(x, y, inside ? BarColor : Background);
        }
      }
      add(Text(
        Fixed(Review::ScaleBarLength, 0) + " mm", bx, up(by - 4), 11, VTK_TEXT_LEFT, VTK_TEXT_BOTTOM, false, true));
    }
    top += ReviewSheetLayout::CaptionHeight + ReviewSheetLayout::TitleHeight + h + ReviewSheetLayout::Gap;
  }
  for (std::size_t l = 0; l < lines.size(); ++l)
  {
    add(Text(lines[l],
             ReviewSheetLayout::Gap,
             up(top + static_cast<int>(l) * ReviewSheetLayout::LineHeight + ReviewSheetLayout::LineHeight / 2),
             13,
             VTK_TEXT_LEFT,
             VTK_TEXT_CENTERED));
  }

  // VTK's rows start at the bottom.
  auto * out = static_cast<unsigned char *>(image->GetScalarPointer());
  for (int y = 0; y < layout.height; ++y)
  {
    for (int x = 0; x < layout.width; ++x)
    {
      const RGB & c = canvas.pixels[static_cast<std::size_t>(layout.height - 1 - y) * layout.width + x];
      std::copy(c.begin(), c.end(), out + 3 * (static_cast<std::size_t>(y) * layout.width + x));
    }
  }
  image->Modified();
  renderer->SetBackground(Background[0] / 255.0, Background[1] / 255.0, Background[2] / 255.0);
  auto window = MakeOffScreenWindow(layout.width, layout.height);
  window->AddRenderer(renderer);
  WriteWindowPNG(window, path);
}
} // namespace lfdrr
