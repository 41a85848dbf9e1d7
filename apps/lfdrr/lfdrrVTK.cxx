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
#include "lfdrrVTK.h"

#include "itkVTKImageExport.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartMatrix.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkImageImport.h>
#include <vtkObject.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <cstdlib>

namespace lfdrr
{
namespace
{
template <typename TImage>
vtkSmartPointer<vtkImageData>
Bridge(const TImage * image)
{
  auto exporter = itk::VTKImageExport<TImage>::New();
  exporter->SetInput(image);
  auto importer = vtkSmartPointer<vtkImageImport>::New();
  importer->SetUpdateInformationCallback(exporter->GetUpdateInformationCallback());
  importer->SetPipelineModifiedCallback(exporter->GetPipelineModifiedCallback());
  importer->SetWholeExtentCallback(exporter->GetWholeExtentCallback());
  importer->SetSpacingCallback(exporter->GetSpacingCallback());
  importer->SetOriginCallback(exporter->GetOriginCallback());
  importer->SetDirectionCallback(exporter->GetDirectionCallback());
  importer->SetScalarTypeCallback(exporter->GetScalarTypeCallback());
  importer->SetNumberOfComponentsCallback(exporter->GetNumberOfComponentsCallback());
  importer->SetPropagateUpdateExtentCallback(exporter->GetPropagateUpdateExtentCallback());
  importer->SetUpdateDataCallback(exporter->GetUpdateDataCallback());
  importer->SetDataExtentCallback(exporter->GetDataExtentCallback());
  importer->SetBufferPointerCallback(exporter->GetBufferPointerCallback());
  importer->SetCallbackUserData(exporter->GetCallbackUserData());
  importer->Update();
  // The importer only points at the ITK buffer: copy, so that the picture does not depend on its lifetime.
  auto copy = vtkSmartPointer<vtkImageData>::New();
  copy->DeepCopy(importer->GetOutput());
  copy->SetDirectionMatrix(importer->GetOutput()->GetDirectionMatrix());
  return copy;
}
} // namespace

vtkSmartPointer<vtkImageData>
ToVTK(const CTImageType * image)
{
  return Bridge(image);
}

vtkSmartPointer<vtkImageData>
ToVTK(const DRRImageType * image)
{
  return Bridge(image);
}

vtkSmartPointer<vtkRenderWindow>
MakeOffScreenWindow(int width, int height)
{
  // Problems come back as lfdrr's one-line errors; VTK's multi-line warnings would bury them.
  vtkObject::GlobalWarningDisplayOff();
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->SetMultiSamples(0); // the same pixels whatever the GL driver's default
  return window;
}

void
WriteWindowPNG(vtkRenderWindow * window, const std::string & path)
{
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  itk::AtomicFileWriter::Write(path, [&](const std::string & temporary) {
    auto writer = vtkSmartPointer<vtkPNGWriter>::New();
    writer->SetFileName(temporary.c_str());
    writer->SetCompressionLevel(9); // the same pixels in fewer bytes (the README's pictures)
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
    if (writer->GetErrorCode() != 0)
    {
      throw Error(path + ": cannot write");
    }
  });
}

std::array<unsigned char, 3>
PlotColor(std::size_t k)
{
  // Distinct at a glance and from the white background (Tableau 10).
  static constexpr unsigned char colors[][3] = { { 31, 119, 180 },  { 255, 127, 14 },  { 44, 160, 44 },
                                                 { 214, 39, 40 },   { 148, 103, 189 }, { 140, 86, 75 },
                                                 { 227, 119, 194 }, { 127, 127, 127 }, { 188, 189, 34 },
                                                 { 23, 190, 207 } };
  const auto &                   c = colors[k % (sizeof(colors) / sizeof(colors[0]))];
  return { { c[0], c[1], c[2] } };
}

void
WritePlots(const std::vector<PlotPanel> & panels, int columns, int width, int height, const std::string & path)
{
  if (panels.empty() || columns < 1)
  {
    throw Error(path + ": nothing to plot");
  }
  auto view = vtkSmartPointer<vtkContextView>::New();
  view->SetRenderWindow(MakeOffScreenWindow(width, height));
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  auto      matrix = vtkSmartPointer<vtkChartMatrix>::New();
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  matrix->SetSize(vtkVector2i(columns, rows));
  matrix->SetGutter(vtkVector2f(60.0f, 60.0f));
  matrix->SetBorders(60, 50, 20, 30);
  view->GetScene()->AddItem(matrix);
  for (std::size_t k = 0; k < panels.size(); ++k)
  {
    const auto & panel = panels[k];
    // The chart matrix counts rows from the bottom; the first panel goes top left.
    auto * chart = vtkChartXY::SafeDownCast(
      matrix->GetChart(vtkVector2i(static_cast<int>(k) % columns, rows - 1 - static_cast<int>(k) / columns)));
    chart->SetTitle(panel.title);
    chart->GetTitleProperties()->SetFontSize(14);
    chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(panel.xTitle);
    chart->GetAxis(vtkAxis::LEFT)->SetTitle(panel.yTitle);
    for (int a : { vtkAxis::BOTTOM, vtkAxis::LEFT })
    {
      chart->GetAxis(a)->GetTitleProperties()->SetFontSize(12);
      chart->GetAxis(a)->GetLabelProperties()->SetFontSize(11);
    }
    if (!panel.xTickPositions.empty())
    {
      auto positions = vtkSmartPointer<vtkDoubleArray>::New();
      auto labels = vtkSmartPointer<vtkStringArray>::New();
      for (std::size_t i = 0; i < panel.xTickPositions.size(); ++i)
      {
        positions->InsertNextValue(panel.xTickPositions[i]);
        labels->InsertNextValue(i < panel.xTickLabels.size() ? panel.xTickLabels[i] : "");
      }
      chart->GetAxis(vtkAxis::BOTTOM)->SetCustomTickPositions(positions, labels);
    }
    if (panel.xRange[1] > panel.xRange[0])
    {
      chart->GetAxis(vtkAxis::BOTTOM)->SetBehavior(vtkAxis::FIXED);
      chart->GetAxis(vtkAxis::BOTTOM)->SetRange(panel.xRange[0], panel.xRange[1]);
    }
    for (std::size_t s = 0; s < panel.series.size(); ++s)
    {
      const auto & series = panel.series[s];
      auto         table = vtkSmartPointer<vtkTable>::New();
      auto         x = vtkSmartPointer<vtkDoubleArray>::New();
      auto         y = vtkSmartPointer<vtkDoubleArray>::New();
      x->SetName("x");
      y->SetName(series.name.c_str());
      for (std::size_t i = 0; i < series.x.size() && i < series.y.size(); ++i)
      {
        x->InsertNextValue(series.x[i]);
        y->InsertNextValue(series.y[i]);
      }
      table->AddColumn(x);
      table->AddColumn(y);
      const int type = series.style == PlotSeries::Style::Line     ? vtkChart::LINE
                       : series.style == PlotSeries::Style::Points ? vtkChart::POINTS
                                                                   : vtkChart::BAR;
      vtkPlot * plot = chart->AddPlot(type);
      plot->SetInputData(table, 0, 1);
      const auto c = PlotColor(s);
      plot->SetColor(c[0], c[1], c[2], 255);
      plot->SetWidth(series.style == PlotSeries::Style::Bars ? 0.6f : 2.0f);
      plot->SetLabel(series.name);
      if (auto * points = vtkPlotPoints::SafeDownCast(plot); points && series.style == PlotSeries::Style::Points)
      {
        points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
        points->SetMarkerSize(8.0f);
      }
    }
    chart->SetShowLegend(panel.legend);
    if (panel.legend)
    {
      chart->GetLegend()->GetLabelProperties()->SetFontSize(12);
    }
  }
  WriteWindowPNG(view->GetRenderWindow(), path);
}
} // namespace lfdrr

// Last: Xlib's macros (None, Status, Bool) would clash with VTK's and ITK's names above.
#include <X11/Xlib.h>

namespace lfdrr
{
void
CheckDisplay()
{
  const char * name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0')
  {
    throw Error("no X display for the VTK picture (DISPLAY is unset): run under xvfb-run -a");
  }
  ::Display * display = XOpenDisplay(nullptr);
  if (display == nullptr)
  {
    throw Error(std::string("cannot open the X display \"") + name + "\" for the VTK picture: run under xvfb-run -a");
  }
  XCloseDisplay(display);
}
} // namespace lfdrr
