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
#ifndef itkAtomicFileWriter_h
#define itkAtomicFileWriter_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"
#include "itkProjectionGeometry.h"

#include <functional>
#include <string>

namespace itk
{
/** \class AtomicFileWriter
 * \brief Every file the module writes is written through here: into a temporary file beside the target (same
 * extension, so that ITK picks the same writer), checked, then renamed onto the target, so that an interrupted or
 * failed run leaves no half-written file.
 *
 * While a file is being written, SIGINT and SIGTERM (once InstallSignalHandlers() was called) remove the
 * temporary, print one line and end the process with 128 + the signal; SIGXFSZ is ignored so that a write beyond
 * the file-size limit fails (EFBIG) and is reported. ITK's MetaImage, NIfTI and PNG writers print a failed write
 * and return as if all went well, so images are read back and compared before the rename; their own prints are
 * silenced (one line reaches the user: the exception's).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT AtomicFileWriter
{
public:
  using WriteFunction = std::function<void(const std::string & temporaryPath)>;

  /** Runs `write(temporary)` and renames the temporary onto `path`; removes the temporary on any failure. */
  static void
  Write(const std::string & path, const WriteFunction & write);

  /** Writes text (JSON, Markdown, CSV). */
  static void
  WriteText(const std::string & path, const std::string & text);

  /** Writes a DRR by extension: .mha, .nrrd, .nii, .nii.gz the float values; .png 8-bit and .tif/.tiff 16-bit,
   * rescaled from the image's own range, for viewing. */
  static void
  WriteDRR(const Image<float, 2> * image, const std::string & path);

  /** WriteDRR(), and .dcm as a DICOM RT Image of the DRR on `geometry` (RTImageFile), with the patient, study and
   * Frame of Reference of the CT at `ctPath` where that is DICOM (empty: none). */
  static void
  WriteDRR(const Image<float, 2> * image, const std::string & path, const ProjectionGeometry & geometry,
           const std::string & ctPath);

  /** Writes a volume of 16-bit integers (compressed where the format allows). */
  static void
  WriteVolume(const Image<short, 3> * image, const std::string & path);
  /** Writes a volume of floats (a stack of DRRs: .mha, .nrrd, .nii; .nii.gz compressed). */
  static void
  WriteVolume(const Image<float, 3> * image, const std::string & path);

  /** Makes SIGINT and SIGTERM, at any time of the process (computing or writing), remove the temporary being
   * written, print "<program>: interrupted; no partial file left" and exit with 128 + the signal; ignores
   * SIGXFSZ. */
  static void
  InstallSignalHandlers(const std::string & program);
};
} // namespace itk

#endif
