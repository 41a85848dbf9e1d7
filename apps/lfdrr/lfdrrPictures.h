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

// The pictures lfdrr draws with VTK (lfdrr show-geometry, similarity --plot, evaluate --plot). This header has no
// VTK types, so that the commands that offer a picture build whether or not VTK was found; without VTK the
// functions fail with one line saying so (lfdrrNoVTK.cxx).
#include "lfdrrCommon.h"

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
} // namespace lfdrr

#endif
