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
#ifndef lfdrrCommon_h
#define lfdrrCommon_h

// What every lfdrr subcommand shares: option parsing (poses, sizes, points), progress lines and timing.
// Parsing and printing only: reading, checking and writing files, and every algorithm, are the library's.
#include "itkImage.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographReader.h"
#include "itkAtomicFileWriter.h"
#include "itkCTVolumeReader.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightSlab.h"
#include "itkLightSlabFileIO.h"
#include "itkProcessObject.h"

#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace lfdrr
{
using CTImageType = itk::Image<float, 3>;
using DRRImageType = itk::Image<float, 2>;
using PoseType = itk::ProjectionGeometry::PoseType;

/** A failure to report as one line "lfdrr <command>: error: <what>", exit status 1. */
class Error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/** The exit status of a command that succeeded, its outputs written: 0, or a status that tells a script the
 * answer must not be acted on as it is (3: a registration at its search range's limit). Set by the command. */
int &
ExitStatus();

/** "tx,ty,tz,rx,ry,rz" (mm, degrees); `option` names the option in errors. */
PoseType
ParsePose(const std::string & text, const std::string & option);

/** A point "x,y,z" (mm, world coordinates); `option` names the option in errors. */
itk::ProjectionGeometry::PointType
ParsePoint(const std::string & text, const std::string & option);

/** A pose range "tx,ty,tz,rx,ry,rz": each value above 0 and at most 90 (mm, degrees). */
PoseType
ParseRange(const std::string & text, const std::string & option);

/** `count` comma-separated finite numbers. */
std::vector<double>
ParseNumbers(const std::string & text, std::size_t count, const std::string & option);

/** "NUxNV" with both whole numbers from 1 to `maximum`. */
std::array<unsigned int, 2>
ParseSize(const std::string & text, const std::string & option, unsigned int maximum);

/** CLI::Range for a real option that refuses NaN too (every comparison with NaN is false, so CLI::Range lets it
 * through). */
inline CLI::Validator
FiniteRange(double minimum, double maximum)
{
  const std::string range = "[" + std::to_string(minimum) + " - " + std::to_string(maximum) + "]";
  return CLI::Validator(
    [minimum, maximum, range](std::string & text) {
      char *       end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !(v >= minimum && v <= maximum))
      {
        return "Value " + text + " not in range " + range;
      }
      return std::string();
    },
    "FLOAT in " + range);
}

/** A thread count given by the user: 1 to 1024 (itk::LightFieldDRRVerifyThreadCount); `option` names it. */
int
CheckThreads(int threads, const std::string & option);

/** Runs `call` and reports an itk::ExceptionObject it throws as an Error "<option>: <its one line>": the
 * library's messages name files and values, not the options a user typed. */
template <typename TCall>
auto
ForOption(const std::string & option, TCall && call) -> decltype(call())
{
  try
  {
    return call();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(option + ": " + itk::OneLineDescription(e.GetDescription()));
  }
}

/** itk::ImageFileChecks::CheckOutputPath for an option. */
void
CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions, const std::string & option);

/** Fits a light slab to the geometry, the CT and the range, and computes it (a progress line on a terminal). */
itk::LightSlab::Pointer
ComputeSlab(const CTImageType * ct, const itk::ProjectionGeometry & geometry, const PoseType & range,
            const std::array<unsigned int, 4> & size, int threads);

/** Prints a progress line on stderr while `filter` runs, when stderr is a terminal. */
void
ShowProgress(itk::ProcessObject * filter, const std::string & label);

/** Updates `filter` `repeat` times (marking it modified each time) and returns each update's milliseconds. */
std::vector<double>
TimedUpdates(itk::ProcessObject * filter, int repeat);

/** Milliseconds since `start`. */
double
MillisecondsSince(std::chrono::steady_clock::time_point start);

/** The registered similarity measures for help texts: "mi (mutual information), cc (...) or gc (...)". */
std::string
MeasureNames();

/** The subcommands: each adds itself to the application. */
void
AddPhantomCommand(CLI::App & app);
void
AddGeometryCommand(CLI::App & app);
void
AddDRRCommand(CLI::App & app);
void
AddSlabCommand(CLI::App & app);
void
AddRegisterCommand(CLI::App & app);
void
AddEvaluateCommand(CLI::App & app);
void
AddSimilarityCommand(CLI::App & app);
void
AddTrackCommand(CLI::App & app);
} // namespace lfdrr

#endif
