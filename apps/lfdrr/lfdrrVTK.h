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
#ifndef lfdrrVTK_h
#define lfdrrVTK_h

// What every VTK picture of lfdrr shares: the one ITK -> VTK bridge, the display check, off-screen windows
// written as PNG (atomically), and a grid of vtkChartXY charts.
#include "lfdrrCommon.h"

#include <vtkImageData.h>
#include <vtkRenderWindow.h>
#include <vtkSmartPointer.h>

#include <array>
#include <string>
#include <vector>

namespace lfdrr
{
/** The ITK -> VTK bridge (Debian's ITK has no ITKVtkGlue): itk::VTKImageExport feeding vtkImageImport, deep
 * copied so that the result outlives the ITK image. Origin, spacing and direction are kept. */
vtkSmartPointer<vtkImageData>
ToVTK(const CTImageType * image);
vtkSmartPointer<vtkImageData>
ToVTK(const DRRImageType * image);

/** Fails with one line unless an X display can be opened; VTK would abort the process otherwise. */
void
CheckDisplay();

/** An off-screen render window of the given size (requires CheckDisplay()). */
vtkSmartPointer<vtkRenderWindow>
MakeOffScreenWindow(int width, int height);

/** Renders `window` and writes it as an RGB PNG, atomically. */
void
WriteWindowPNG(vtkRenderWindow * window, const std::string & path);

/** One series of a chart: points (x, y), drawn as a line, as points or as bars. */
struct PlotSeries
{
  enum class Style
  {
    Line,
    Points,
    Bars
  };
  std::string         name;
  std::vector<double> x, y;
  Style               style = Style::Line;
};

/** One chart: title, axis titles, series (coloured by their index, PlotColor), optional labelled x ticks and
 * x range. */
struct PlotPanel
{
  std::string              title, xTitle, yTitle;
  std::vector<PlotSeries>  series;
  std::vector<double>      xTickPositions;
  std::vector<std::string> xTickLabels;
  std::array<double, 2>    xRange{ { 0.0, 0.0 } }; // fixed when not empty, else fitted to the data
  bool                     legend = false;
};

/** The colour (RGB 0-255) of series k in every chart: the same method keeps its colour across charts. */
std::array<unsigned char, 3>
PlotColor(std::size_t k);

/** Draws the panels with vtkChartXY in a grid of `columns` (first panel top left) and writes a PNG. */
void
WritePlots(const std::vector<PlotPanel> & panels, int columns, int width, int height, const std::string & path);
} // namespace lfdrr

#endif
