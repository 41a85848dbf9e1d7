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

// What every lfdrr subcommand shares: option parsing (poses, sizes, points), reading and checking a CT,
// atomic image writing, progress lines and timing. Parsing and printing only; the algorithms are in include/.
#include "itkImage.h"
#include "itkProjectionGeometry.h"
#include "itkLightSlab.h"
#include "itkProcessObject.h"

#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace lfdrr {
using CTImageType = itk::Image<float, 3>;
using DRRImageType = itk::Image<float, 2>;
using PoseType = itk::ProjectionGeometry::PoseType;

/** A failure to report as one line "lfdrr <command>: error: <what>", exit status 1. */
class Error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/** The first line of an ITK exception's description, trimmed (ITK's are several lines long). */
std::string
OneLine(const std::string & text);

/** "tx,ty,tz,rx,ry,rz" (mm, degrees); `option` names the option in errors. */
PoseType
ParsePose(const std::string & text, const std::string & option);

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

/** A thread count: 1 to 1024. */
int
CheckThreads(int threads, const std::string & option);

/** Reads a CT volume (any format ITK reads, or a DICOM series folder) as float and checks it: 3-D, one
 * component, not empty, finite values, positive spacing, orthonormal direction. Errors name the file. */
CTImageType::Pointer
ReadCT(const std::string & path);

// What ReadCT checks of a CT once read (voxels, spacing, origin, direction, finite values); `name` names it
// in the error.
void
CheckCT(const CTImageType * image, const std::string & name);

// ITK's own check (on SetDirection) refuses only singular matrices, with a message about ITK internals.
void
CheckDirection(const CTImageType::DirectionType & direction, const std::string & name);

/** The 8 corners of the CT's bounding box (voxel faces) in world coordinates. */
std::array<itk::Point<double, 3>, 8>
Corners(const CTImageType * image);

/** Fails unless the geometry's source lies outside the CT's voxels (no ray could start outside the CT). */
void
CheckSourceOutsideCT(const CTImageType * ct, const itk::ProjectionGeometry & geometry);

/** Reads and validates a geometry JSON file. */
itk::ProjectionGeometry::Pointer
ReadGeometry(const std::string & path);

/** Reads a light slab and checks that it was computed for `geometry` (same source and beam axis). */
itk::LightSlab::Pointer
ReadSlab(const std::string & path, const itk::ProjectionGeometry & geometry);

// Throws unless the slab was computed for this geometry's source and beam axis (ReadSlab checks it).
void
CheckSlabForGeometry(const itk::LightSlab &          slab,
                     const std::string &             slabName,
                     const itk::ProjectionGeometry & geometry);

// Throws unless the slab was computed from this CT (LightSlabGeometry::GetCTFingerprint; slabs that record
// none pass).
void
CheckSlabFromCT(const itk::LightSlab & slab,
                const std::string &    slabPath,
                const CTImageType *    ct,
                const std::string &    ctPath);

/** Fits a light slab to the geometry, the CT and the range, and computes it (a progress line on a terminal). */
itk::LightSlab::Pointer
ComputeSlab(const CTImageType *                 ct,
            const itk::ProjectionGeometry &     geometry,
            const PoseType &                    range,
            const std::array<unsigned int, 4> & size,
            int                                 threads);

/** Fails unless |pose_i| <= range_i for every axis; `option` names the pose in the message. */
void
CheckPoseInRange(const PoseType & pose, const std::array<double, 6> & range, const std::string & option);

/** Reads a radiograph: any 2-D scalar image ITK reads, as float; refuses 3-D images and other pixel types. */
DRRImageType::Pointer
ReadRadiograph(const std::string & path);

/** Fails unless the output path has one of the given extensions and its folder exists. */
void
CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions, const std::string & option);

/** Lower-case extension, ".nii.gz" counted as one. */
std::string
Extension(const std::string & path);

/** Writes a DRR by extension: .mha/.nrrd/.nii/.nii.gz the float values; .png 8-bit and .tif/.tiff 16-bit,
 * rescaled from the image's range, for viewing. Atomic: a temporary file beside it, then a rename. */
void
WriteDRR(const DRRImageType * image, const std::string & path);

/** Writes a volume as 16-bit integers, atomically. */
void
WriteVolume(const itk::Image<short, 3> * image, const std::string & path);

/** Makes SIGINT and SIGTERM, at any time of a run (computing or writing), remove the temporary file being
 * written, print one line and exit with 128 + the signal; ignores SIGXFSZ so that a write beyond the file-size
 * limit fails with EFBIG and is reported instead of killing the process with a partial file. */
void
InstallSignalHandlers();

/** Runs `write(temporaryPath)` and renames the result onto `path`; removes the temporary file on any
 * failure or on SIGINT/SIGTERM. */
void
WriteAtomically(const std::string & path, const std::function<void(const std::string &)> & write);

/** Prints a progress line on stderr while `filter` runs, when stderr is a terminal. */
void
ShowProgress(itk::ProcessObject * filter, const std::string & label);

/** Updates `filter` `repeat` times (marking it modified each time) and returns each update's milliseconds;
 * ITK errors become Error. */
std::vector<double>
TimedUpdates(itk::ProcessObject * filter, int repeat);

/** Milliseconds since `start`. */
double
MillisecondsSince(std::chrono::steady_clock::time_point start);

double
Median(std::vector<double> values);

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
} // namespace lfdrr

#endif
