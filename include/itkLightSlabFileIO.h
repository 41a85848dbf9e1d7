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
#ifndef itkLightSlabFileIO_h
#define itkLightSlabFileIO_h

#include "LightFieldDRRExport.h"
#include "itkLightSlab.h"

#include <functional>
#include <string>

namespace itk
{
/** \class LightSlabFileIO
 * \brief Light slab files, apart from the slab's data and interpolation (as RTK keeps its geometry readers
 * apart from its geometry): every check of a slab file is here.
 *
 * The file is a NRRD file (ITK's NrrdImageIO) holding the float samples as a 4-D image of size
 * ns x nt x nu x nv (s fastest) and, in the header field `LightSlabGeometry`, the geometry as one line of JSON
 * (LightSlabGeometry::ToJSONString()).
 *
 * Write() is atomic (AtomicFileWriter: a temporary file beside the target, then a rename). Read() refuses a
 * missing file, a file that is not a regular file (a FIFO, a device, a folder: refused from stat(2), unopened),
 * an unreadable one ("cannot read (Permission denied)"), a file that is not a 4-D float NRRD image, a header
 * without the geometry field, a geometry that does not validate, sizes that disagree with the image, a raw file
 * shorter than its header says, non-finite samples, and a file that changed while it was read.
 *
 * The NRRD header (at most ImageFileChecks::MaximumSlabHeaderBytes, 64 KiB) is parsed here before ITK's reader
 * sees the file, and every field NRRD defines is honoured or refused with a line naming it: `encoding` raw
 * (mapped where the byte order is this machine's and the samples are float-aligned, read otherwise), ascii/text/
 * txt and gzip/gz (read by ITK) are honoured, hex and bzip2 refused; `endian` is honoured (the other byte order
 * is swapped); `byte skip`/`byteskip` (-1 included) and `line skip`/`lineskip` are honoured with raw data;
 * `data file`/`datafile` naming one file (relative to the header's folder) is honoured with raw data, a LIST or
 * a numbered sequence refused ("detached data is not supported"); `block size` is refused; the fields that
 * describe the grid or the values (sizes, spacings, space directions, space origin, kinds, units, ...) are read by
 * ITK; a field NRRD does not define is refused; key/value pairs ("key:=value") are kept.
 *
 * A mapped file's size, modification time (ns), header and first and last 4 KiB of samples are kept when it is
 * read: LightSlab::VerifyFile() refuses the DRRs rendered from it once any changed (MappedFile::HasChanged()).
 * Errors are one line that begins with the file's name (lfdrrExceptionMacro).
 *
 * LightSlab itself knows no files: this class is the only one that reads or writes them.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT LightSlabFileIO
{
public:
  /** Reads and checks a light slab file. */
  static LightSlab::Pointer
  Read(const std::string & fileName);
  /** Read(), then LightSlab::VerifyGeometry() with the file's name: refuses a slab computed for another geometry. */
  static LightSlab::Pointer
  Read(const std::string & fileName, const ProjectionGeometry & geometry);

  /** Asked between chunks of a long write: true stops it (ProcessAborted, no file left). */
  using StopFunction = std::function<bool()>;

  /** Writes the slab atomically, its samples in chunks of ChunkBytes; throws if the slab is empty (no geometry
   * or no data), and ProcessAborted (the temporary removed) when `stop` says so between two chunks. */
  static void
  Write(const LightSlab & slab, const std::string & fileName, const StopFunction & stop = {});

  /** The samples written between two questions to the StopFunction: 16 MiB, some 10 ms of a disk's time. */
  static constexpr std::size_t ChunkBytes = std::size_t{ 16 } << 20;
};
} // namespace itk

#endif
