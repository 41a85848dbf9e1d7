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

#include <cstddef>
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

  /** Throws unless `path` names an existing, readable, non-empty regular file; `what` names what it should be
   * ("radiograph file", ...) in the message for a missing one. CheckRegularFile() comes first, so that a FIFO
   * is refused before anything opens it. */
  static void
  CheckReadableFile(const std::string & path, const std::string & what);

  /** Throws unless `path` is a regular file (or a link to one): a FIFO, a character or block device, a socket
   * or a folder is refused with one line naming the path and what it is ("g.json: not a regular file (a
   * FIFO)"). Only stat(2) is called, never open(2): a FIFO with no writer cannot block it, a device cannot be
   * read without end. A missing path says "no such <what>". */
  static void
  CheckRegularFile(const std::string & path, const std::string & what);

  /** Throws when the folder `path` holds an entry that is neither a regular file nor a folder (a FIFO, a device,
   * a socket, followed through links), naming the entry: a reader of every file in a folder (a DICOM series)
   * would block on it or read it without end. */
  static void
  CheckFolderEntries(const std::string & path);

  /** The whole text of the regular file `path`, at most `maximumBytes` long: refused with one line naming the
   * file when it is larger ("is larger than 16 MiB"), not a regular file, or unreadable ("cannot read
   * (Permission denied)"). The file is opened non-blocking and checked again after open (fstat), so a file
   * replaced by a FIFO in between cannot block either; reading stops at the bound, so a file that grows while
   * it is read cannot exhaust memory. `what` names the file in the message for a missing one. */
  static std::string
  ReadTextFile(const std::string & path, const std::string & what, std::size_t maximumBytes);

  /** The first `most` bytes of the file `path` (fewer if it is shorter), opened non-blocking and checked to be
   * a regular file after open: "cannot read (...)" names the reason (Permission denied). */
  static std::string
  ReadHead(const std::string & path, std::size_t most);

  /** `text` made fit for a one-line message: control characters shown as '?', cut after `maximumCharacters`
   * (UTF-8 characters) with "…" added. */
  static std::string
  Excerpt(const std::string & text, std::size_t maximumCharacters = MaximumMessageExcerptCharacters);

  /** The size bounds of the text the module reads (docs/RELIABILITY.md, "Files that are not regular files"). */
  /** A geometry JSON file: 16 MiB (a geometry is some 1 KiB). */
  static constexpr std::size_t MaximumGeometryFileBytes = std::size_t{ 16 } << 20;
  /** A pose CSV file: 64 MiB, and at most MaximumNumberOfPoses poses, each line at most MaximumPoseLineBytes. */
  static constexpr std::size_t MaximumPoseFileBytes = std::size_t{ 64 } << 20;
  static constexpr std::size_t MaximumNumberOfPoses = 1000000;
  static constexpr std::size_t MaximumPoseLineBytes = 4096;
  /** A light slab's NRRD header (up to the blank line that ends it): 64 KiB (the slabs written are 1-2 KiB). */
  static constexpr std::size_t MaximumSlabHeaderBytes = std::size_t{ 64 } << 10;
  /** A bad line quoted in a message is cut after this many characters. */
  static constexpr std::size_t MaximumMessageExcerptCharacters = 80;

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
