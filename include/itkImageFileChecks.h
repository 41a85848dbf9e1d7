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
#ifndef itkImageFileChecks_h
#define itkImageFileChecks_h

#include "LightFieldDRRExport.h"
#include "itkImageIOBase.h"

#include <string>
#include <vector>

namespace itk
{
/** \class ImageFileChecks
 * \brief The checks every reader and writer of the module makes of a file before ITK's IO touches it, so that
 * a bad file is refused with one line that names it instead of a crash, a long ITK message or a silently
 * wrong image.
 *
 * Each check throws an ExceptionObject whose description is one line beginning with the path.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT ImageFileChecks
{
public:
  /** The lower-case extension of a path, ".nii.gz" counted as one; empty when there is none. */
  static std::string
  Extension(const std::string & path);

  /** Throws unless `path` names an existing, readable, non-empty file; `what` names what it should be
   * ("radiograph file", ...) in the message for a missing one. */
  static void
  CheckReadableFile(const std::string & path, const std::string & what);

  /** Throws when a MetaImage (.mha/.mhd, uncompressed) holds fewer voxel bytes than its header promises: ITK's
   * reader only warns and returns a partly filled image. Other formats pass. */
  static void
  CheckMetaImageComplete(const std::string & path, const ImageIOBase * io);

  /** The ImageIO that reads `path`, its header read; throws when no ITK reader recognises the file. */
  static ImageIOBase::Pointer
  CreateReadImageIO(const std::string & path);

  /** Throws unless `path` ends in one of `extensions` and its folder exists and is writable. The message names
   * the path, not an option: front ends prefix what they call it. */
  static void
  CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions);
};
} // namespace itk

#endif
