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
// The pictures when lfdrr is built without VTK (libvtk9-dev missing): the options stay, and refuse with one
// line, so that scripts see why rather than an unknown option.
#include "lfdrrPictures.h"

namespace lfdrr
{
namespace
{
[[noreturn]] void
NoVTK(const std::string & what)
{
  throw Error(what + ": this lfdrr was built without VTK (install libvtk9-dev and rebuild)");
}
} // namespace

void
CheckPictureOutput(const std::string &, const std::string & option)
{
  NoVTK(option);
}

void
PlotSimilarity(const std::string &, const std::string &)
{
  NoVTK("--plot");
}

void
PlotEvaluation(const std::vector<EvaluationCase> &, const std::string &)
{
  NoVTK("--plot");
}

void
PlotCaptureRange(const std::vector<CaptureRangeCurve> &, const std::string &)
{
  NoVTK("--plot");
}

void
WriteReviewSheet(const std::vector<itk::RegistrationReview::View> &, const std::vector<std::string> &,
                 const std::string &)
{
  NoVTK("--review");
}

void
AddShowGeometryCommand(CLI::App & app)
{
  auto * cmd = app.add_subcommand("show-geometry", "A VTK picture of the case (not available: built without VTK)");
  cmd->allow_extras();
  cmd->callback([]() { NoVTK("show-geometry"); });
}
} // namespace lfdrr
