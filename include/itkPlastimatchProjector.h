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
#ifndef itkPlastimatchProjector_h
#define itkPlastimatchProjector_h

#include "LightFieldDRRExport.h"

#include "itkImage.h"
#include "itkProjectionGeometry.h"

#include <string>
#include <vector>

namespace itk
{
/** \class PlastimatchProjector
 * \brief Renders a reference DRR with plastimatch (`plastimatch drr -i exact`), an independent exact ray
 * tracer, at a ProjectionGeometry and a pose.
 *
 * The program is run directly from an argument vector (itksys' process API): no shell is involved, so a CT
 * file name may hold any character (quotes, `$(...)`, backticks, spaces, newlines) without being
 * interpreted, and a name starting with '-' is passed as "./name" so that plastimatch's option parser does not
 * take it for an option. Its output is discarded.
 *
 * The pose is applied as plastimatch's geometry (isocenter, detector normal, up vector) moved by the inverse
 * of the CT motion ProjectionGeometry::MakePoseTransform(pose); `-r` and `-z` take "columns rows". plastimatch
 * ignores the CT's direction matrix: callers should use it only for CTs whose direction is the identity.
 *
 * All members are static:
 * \code
 *   if (itk::PlastimatchProjector::IsAvailable())
 *   {
 *     const std::string folder = itk::PlastimatchProjector::MakeWorkFolder();
 *     auto drr = itk::PlastimatchProjector::Render(ctFile, *geometry, pose, folder); // null on failure
 *     itk::PlastimatchProjector::RemoveWorkFolder(folder);
 *   }
 * \endcode
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT PlastimatchProjector
{
public:
  using Self = PlastimatchProjector;
  using ImageType = Image<float, 2>;
  using PoseType = ProjectionGeometry::PoseType;

  PlastimatchProjector() = delete;

  /** Full path of the `plastimatch` executable found on PATH (no shell involved); empty if there is none. */
  static std::string
  FindExecutable();

  /** True when FindExecutable() finds plastimatch. */
  static bool
  IsAvailable();

  /** The arguments that follow the program name (argv[1], argv[2], ...) of
   * `plastimatch drr -i exact -t raw -r "NU NV" -z "W H" --sad SAD --sid SID -o "x y z" --nrm "x y z"
   * --vup "x y z" -O PREFIX CT`, each option value one element, lengths printed with 6 decimals and unit
   * vectors with 9. `outputPrefix` is the prefix of the output files (plastimatch writes
   * `<outputPrefix>0000.raw`). `ctPath` is the last element, unchanged unless it starts with '-', in which
   * case it is "./" + ctPath (the same file, no longer option-like). */
  static std::vector<std::string>
  Arguments(const std::string & ctPath, const ProjectionGeometry & geometry, const PoseType & pose,
            const std::string & outputPrefix);

  /** Runs plastimatch with Arguments(ctPath, geometry, pose, workFolder + "/pm_") and returns the DRR it writes
   * to `<workFolder>/pm_0000.raw`, on the detector grid of the geometry (ProjectionGeometry::SetDetectorGridOf).
   * Returns null on any failure: plastimatch missing, not started, killed or exiting non-zero, or its output
   * missing or of the wrong length (plastimatch exits 0 when it cannot read the CT, and writes nothing). */
  static ImageType::Pointer
  Render(const std::string & ctPath, const ProjectionGeometry & geometry, const PoseType & pose,
         const std::string & workFolder);

  /** Creates a fresh private (mode 0700) temporary folder under std::filesystem::temp_directory_path() and
   * returns its path; throws an ExceptionObject with a one-line description on failure. */
  static std::string
  MakeWorkFolder();

  /** Removes a folder and everything in it; never throws (errors are ignored). */
  static void
  RemoveWorkFolder(const std::string & folder);
};
} // namespace itk

#endif
