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
#ifndef lfdrrPictures_h
#define lfdrrPictures_h

// The pictures lfdrr draws with VTK (lfdrr show-geometry, similarity --plot, evaluate --plot, register --review). This
// header has no VTK types, so that the commands that offer a picture build whether or not VTK was found; without VTK
// the functions fail with one line saying so (lfdrrNoVTK.cxx).
#include "lfdrrCommon.h"

#include "itkRegistrationReview.h"

#include <array>
#include <string>
#include <vector>

namespace lfdrr
{
/** Fails unless `path` is a .png in an existing folder and an X display can be opened for VTK (Debian's VTK
 * renders through X/OpenGL: run under `xvfb-run -a` without one). Call before the long computation. */
void
CheckPictureOutput(const std::string & path, const std::string & option);

/** `lfdrr similarity --plot`: one chart per curve and metric (the paper's Figures 7-8), a line per method,
 * from the CSV text that `lfdrr similarity` writes (curve,method,metric,t,u,value). */
void
PlotSimilarity(const std::string & csv, const std::string & path);

/** One registration of `lfdrr evaluate`: its group (radiograph, metric, method), case number, xi and time. */
struct EvaluationCase
{
  std::string group;
  int         pose;
  double      xi;
  double      seconds;
};

/** `lfdrr evaluate --plot`: xi per case, a point series per group, and the median time per group as bars. */
void
PlotEvaluation(const std::vector<EvaluationCase> & cases, const std::string & path);

/** The subcommand `lfdrr show-geometry`. */
/** A curve of the capture range protocol: per bin of initial mTRE (its centre, mm), the success rate (%) at
 * final mTRE < 2 mm and < 1 mm. */
struct CaptureRangeCurve
{
  std::string         group;
  std::vector<double> centres, success2, success1;
};

void
PlotCaptureRange(const std::vector<CaptureRangeCurve> & curves, const std::string & path);

void
AddShowGeometryCommand(CLI::App & app);

/** The review sheet's layout (pixels): a row per view of six panels (radiograph, DRR at the start, DRR at the answer,
 * their difference, the DRR's edges on the radiograph, the checkerboard), each detector image scaled so that its
 * longer side is PanelSide, in columns PanelSide wide with Gap between and around them; above each row a caption
 * (CaptionHeight) and the panels' titles (TitleHeight); under the rows a LineHeight per line of text. The sheet is
 * 6 PanelSide + 7 Gap wide and Gap + the rows' (CaptionHeight + TitleHeight + panel height + Gap) + lines LineHeight +
 * Gap high. */
struct ReviewSheetLayout
{
  static constexpr int PanelSide = 256;
  static constexpr int Gap = 12;
  static constexpr int CaptionHeight = 26;
  static constexpr int TitleHeight = 20;
  static constexpr int LineHeight = 18;
  //! a line of text longer than this is wrapped at a space (and counts as two or more)
  static constexpr std::size_t CharactersPerLine = 240;
  int                          width{ 0 }, height{ 0 };
  std::vector<int>             panelHeights; //!< per view
  /** The layout of views with these detector sizes (columns, rows) and `lines` lines of text. */
  static ReviewSheetLayout
  Of(const std::vector<std::array<unsigned int, 2>> & detectors, std::size_t lines);
};

/** `lfdrr register --review`: the review sheet of RegistrationReview's views, a row each, and under them `lines` (the
 * pose, the status, ...), written as a PNG (atomically). Grey panels show the normalised values from -3 to 3 standard
 * deviations, the difference blue (the DRR brighter) through white to red (the radiograph brighter) from -2 to 2, its
 * pixels left out of the similarity in dark grey; each panel carries the orientation letters at its borders and a bar
 * of RegistrationReview::ScaleBarLength at the isocenter. */
void
WriteReviewSheet(const std::vector<itk::RegistrationReview::View> & views, const std::vector<std::string> & lines,
                 const std::string & path);
} // namespace lfdrr

#endif
