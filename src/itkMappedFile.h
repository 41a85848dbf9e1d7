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
#ifndef itkMappedFile_h
#define itkMappedFile_h

// Private to the library (src/, not installed): the system calls behind memory-mapped light slab files.

#include "itkImportImageContainer.h"

#include <memory>
#include <string>
#include <vector>

namespace itk
{
/** \class MappedFile
 * \brief A file mapped read-only into memory (POSIX mmap), which a host can guard against the file being cut.
 *
 * Pages of a mapped file share the page cache: processes that map one slab hold one copy of it. A page beyond
 * the end of a file that another process truncated raises SIGBUS when read. The library installs no handler for
 * it (it is a guest in its host): a host that wants to survive such a cut calls HandleBusError() from its own
 * SIGBUS handler (MappedSlabGuard, the public face; lfdrr does), which maps zeros over the rest of the mapping
 * where that happens and marks it damaged: the read then returns 0 instead of killing the process, and
 * IsDamaged() tells the renderers, which refuse their result (LightSlab::VerifyMapping()). Without such a
 * handler the signal's default action applies, as for any program reading a mapped file that is cut.
 *
 * Open() returns nullptr where the system has no mmap (Windows) or the guard's table of mappings is full: the
 * caller then reads the file (LightSlabFileIO does).
 *
 * \ingroup LightFieldDRR
 */
class MappedFile
{
public:
  MappedFile(const MappedFile &) = delete;
  MappedFile &
  operator=(const MappedFile &) = delete;
  ~MappedFile();

  /** Maps the whole file read-only, or returns nullptr where mapping is not available; throws (naming the file)
   * when the file cannot be opened or mapped, or is not a regular file (it is opened non-blocking and checked
   * with fstat before anything is read, so a FIFO cannot block it). The file stays open (close-on-exec) while
   * mapped, so that HasChanged() asks the file that is mapped, not whatever the path names later. */
  static std::shared_ptr<MappedFile>
  Open(const std::string & fileName);

  const char *
  GetData() const
  {
    return m_Data;
  }
  unsigned long long
  GetSize() const
  {
    return m_Size;
  }
  const std::string &
  GetFileName() const
  {
    return m_FileName;
  }

  /** For a host's SIGBUS handler, async-signal-safe: where `address` lies in a mapping of this class, maps zeros
   * over the rest of that mapping, marks it damaged and returns true (returning from the handler then reads the
   * zeros); false for any other address. */
  static bool
  HandleBusError(const void * address) noexcept;

  /** Whether a page of the file went missing while mapped (the file was cut): it now reads as zeros. */
  bool
  IsDamaged() const;

  /** Keeps a copy of the bytes [offset, offset + bytes) of the mapping (clipped to the file; 64 KiB at most per
   * range), compared by HasChanged(): the slab's header and the first and last samples. */
  void
  KeepFingerprint(unsigned long long offset, unsigned long long bytes);

  /** Whether the mapped file was changed since it was opened: its size or modification time (st_mtim, in
   * nanoseconds) differ, or a byte kept by KeepFingerprint() does (a rewrite within the file system's clock
   * tick). O(1) in the file's size: one fstat and a compare of the kept bytes. Samples read from a file changed
   * while mapped may mix two files. */
  bool
  HasChanged() const;

  /** Asks the system to read [offset, offset + bytes) ahead, in the background (madvise MADV_WILLNEED). */
  void
  Prefetch(unsigned long long offset, unsigned long long bytes) const;

  /** An ITK pixel container of count floats at byte `offset` of the mapping (which must be aligned to a float),
   * not owned: it keeps the mapping alive, and the mapping is read-only. */
  class FloatContainer : public ImportImageContainer<SizeValueType, float>
  {
  public:
    ITK_DISALLOW_COPY_AND_MOVE(FloatContainer);
    using Self = FloatContainer;
    using Superclass = ImportImageContainer<SizeValueType, float>;
    using Pointer = SmartPointer<Self>;
    itkNewMacro(Self);
    itkTypeMacro(FloatContainer, ImportImageContainer);

    void
    SetMapping(std::shared_ptr<const MappedFile> mapping, unsigned long long offset, SizeValueType count);
    const MappedFile *
    GetMapping() const
    {
      return m_Mapping.get();
    }

  protected:
    FloatContainer() = default;
    ~FloatContainer() override = default;

  private:
    std::shared_ptr<const MappedFile> m_Mapping;
  };

private:
  MappedFile() = default;

  std::string        m_FileName;
  const char *       m_Data{ nullptr };
  unsigned long long m_Size{ 0 };
  int                m_Slot{ -1 }; // the guard's table entry
  int                m_Descriptor{ -1 };
  long long          m_ModifiedSeconds{ 0 };
  long long          m_ModifiedNanoseconds{ 0 };
  struct KeptBytes
  {
    unsigned long long offset;
    std::string        bytes;
  };
  std::vector<KeptBytes> m_Fingerprint;
};
} // namespace itk

#endif
