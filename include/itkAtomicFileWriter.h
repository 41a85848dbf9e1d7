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
#include <memory>
#include <string>
#include <vector>

namespace itk
{
/** \class AtomicFileWriter
 * \brief Every file the module writes is written through here: into a temporary file beside the target (same
 * extension, so that ITK picks the same writer), checked, then renamed onto the target, so that an interrupted or
 * failed run leaves no half-written file.
 *
 * A guest in its host: it installs no signal handler, ends no process and leaves the host's file descriptors
 * alone. The temporary is removed when the write throws, and a write function may stop early by throwing
 * (ProcessAborted at a cooperative stop: LightSlabFileIO::Write asks its StopFunction between chunks). The
 * temporaries being written are kept in fixed storage, so that a host's own SIGINT/SIGTERM handler can remove
 * them with RemoveTemporaries() (async-signal-safe) before it ends the process, as the lfdrr tool does.
 *
 * ITK's MetaImage, NIfTI and PNG writers print a failed write and return as if all went well, so images are read
 * back and compared before the rename. Their own prints reach the host's stderr unless the host wraps the writes
 * in a WriteGuard that silences them (the tool does: it reports the failure in one line itself).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT AtomicFileWriter
{
public:
  using WriteFunction = std::function<void(const std::string & temporaryPath)>;
  /** What a host does around each write function (the third-party writers' calls): by default it calls
   * `write` as it is. It must let exceptions through. */
  using WriteGuard = std::function<void(const std::function<void()> & write)>;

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

  /** How many copies of an image the writes hold beside it at once: the file, read back whole to check it. */
  static constexpr unsigned int ReadBackCopies = 1;

  /** Writes a volume of 16-bit integers (compressed where the format allows). */
  static void
  WriteVolume(const Image<short, 3> * image, const std::string & path);
  /** Writes a volume of floats (a stack of DRRs: .mha, .nrrd, .nii; .nii.gz compressed). */
  static void
  WriteVolume(const Image<float, 3> * image, const std::string & path);

  /** The extensions WriteDRR() writes without a geometry (the float formats first), and with one (.dcm too). */
  static const std::vector<std::string> &
  DRRExtensions(bool withGeometry);
  /** The extensions WriteVolume() writes. */
  static const std::vector<std::string> &
  VolumeExtensions();

  /** Sets the host's guard around every later write (nullptr: none). Set it before threads write. */
  static void
  SetWriteGuard(WriteGuard guard);

  /** Removes every temporary being written at this moment, by unlink(2) on fixed storage only: async-signal-safe,
   * for a host's signal handler. The writes in progress then fail, or their rename does. */
  static void
  RemoveTemporaries() noexcept;

  /** The number of temporaries being written at this moment (for tests). */
  static unsigned int
  GetNumberOfTemporaries() noexcept;

  /** \class Transaction
   * \brief All outputs or none: while a transaction lives on a thread, Write() on that thread leaves each file as
   * its checked temporary; Commit() renames them all onto their targets, and a transaction ended without Commit()
   * (an exception, a stop) removes them. A command with several outputs (two views' DRRs, a result and its
   * pictures) so writes all of them or none. The temporaries stay known to RemoveTemporaries() until the rename.
   * A transaction begun inside another joins it: only the outermost commits. A target written twice keeps the
   * last. */
  class LightFieldDRR_EXPORT Transaction
  {
  public:
    Transaction();
    ~Transaction();
    Transaction(const Transaction &) = delete;
    Transaction &
    operator=(const Transaction &) = delete;

    /** Renames every temporary onto its target, in the order written; throws naming the file whose rename
     * failed (the later ones are removed). A no-op in a joined transaction. */
    void
    Commit();

    /** The targets written so far and not yet committed. */
    std::vector<std::string>
    GetPendingFiles() const;

    /** Whether a transaction lives on this thread (Write() then defers its renames). */
    static bool
    IsActive();

  private:
    struct Pending;
    friend class AtomicFileWriter;
    void
    Keep(std::unique_ptr<Pending> pending);
    void
    Discard() noexcept;

    std::vector<std::unique_ptr<Pending>> m_Pending;
    Transaction *                         m_Outer{ nullptr };
    bool                                  m_Joined{ false };
  };
};
} // namespace itk

#endif
