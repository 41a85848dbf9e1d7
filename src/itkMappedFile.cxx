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
#include "itkMappedFile.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <mutex>

#if defined(__unix__) || defined(__APPLE__)
#  define LFDRR_HAVE_MMAP 1
#  include <fcntl.h>
#  include <sys/mman.h>
#  include <sys/stat.h>
#  include <unistd.h>
#endif

namespace itk
{
#ifdef LFDRR_HAVE_MMAP
namespace
{
// The mappings the guard knows: read from a host's SIGBUS handler (MappedFile::HandleBusError), so lock-free
// atomics only.
struct GuardSlot
{
  std::atomic<std::uintptr_t> begin{ 0 }, end{ 0 }; // whole pages; end == 0: free
  std::atomic<bool>           damaged{ false };
};
constexpr int GuardSlots = 256;
GuardSlot     Guard[GuardSlots];
std::mutex    GuardMutex; // taken to claim and free slots, never in the handler

} // namespace
#endif

std::shared_ptr<MappedFile>
MappedFile::Open(const std::string & fileName)
{
#ifdef LFDRR_HAVE_MMAP
  // Non-blocking, and checked before anything is read: a FIFO with no writer would block a plain open.
  const int fd = ::open(fileName.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
  {
    lfdrrExceptionMacro(fileName << ": cannot open the file: " << std::strerror(errno));
  }
  struct stat st;
  if (::fstat(fd, &st) == 0 && !S_ISREG(st.st_mode))
  {
    ::close(fd);
    lfdrrExceptionMacro(fileName << ": not a regular file");
  }
  if (::fstat(fd, &st) != 0 || st.st_size <= 0)
  {
    ::close(fd);
    return nullptr; // nothing to map: the reader explains what is wrong
  }
  const auto                  page = static_cast<unsigned long long>(::sysconf(_SC_PAGESIZE));
  const auto                  size = static_cast<unsigned long long>(st.st_size);
  const auto                  mapped = (size + page - 1) / page * page;
  std::shared_ptr<MappedFile> file(new MappedFile);
  {
    std::lock_guard<std::mutex> lock(GuardMutex);
    for (int k = 0; k < GuardSlots; ++k)
    {
      if (Guard[k].end.load() == 0 && Guard[k].begin.load() == 0)
      {
        Guard[k].begin.store(1); // claimed; filled in once mapped
        file->m_Slot = k;
        break;
      }
    }
  }
  if (file->m_Slot < 0)
  {
    ::close(fd);
    return nullptr; // more mappings than the guard holds: the caller reads the file instead
  }
  void *    data = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_SHARED, fd, 0);
  const int error = errno;
  if (data == MAP_FAILED)
  {
    ::close(fd);
    std::lock_guard<std::mutex> lock(GuardMutex);
    Guard[file->m_Slot].begin.store(0);
    file->m_Slot = -1;
    lfdrrExceptionMacro(fileName << ": cannot map the file: " << std::strerror(error));
  }
  file->m_FileName = fileName;
  file->m_Data = static_cast<const char *>(data);
  file->m_Size = size;
  file->m_Descriptor = fd; // kept for HasChanged(): the file mapped, whatever its path names later
  file->m_ModifiedSeconds = static_cast<long long>(st.st_mtim.tv_sec);
  file->m_ModifiedNanoseconds = static_cast<long long>(st.st_mtim.tv_nsec);
  GuardSlot & slot = Guard[file->m_Slot];
  slot.damaged.store(false);
  slot.begin.store(reinterpret_cast<std::uintptr_t>(data), std::memory_order_release);
  slot.end.store(reinterpret_cast<std::uintptr_t>(data) + mapped, std::memory_order_release);
  return file;
#else
  (void)fileName;
  return nullptr;
#endif
}

MappedFile::~MappedFile()
{
#ifdef LFDRR_HAVE_MMAP
  if (m_Slot >= 0)
  {
    std::lock_guard<std::mutex> lock(GuardMutex);
    Guard[m_Slot].end.store(0, std::memory_order_release);
    Guard[m_Slot].begin.store(0, std::memory_order_release);
  }
  if (m_Data)
  {
    ::munmap(const_cast<char *>(m_Data), static_cast<std::size_t>(m_Size));
  }
  if (m_Descriptor >= 0)
  {
    ::close(m_Descriptor);
  }
#endif
}

void
MappedFile::KeepFingerprint(unsigned long long offset, unsigned long long bytes)
{
  constexpr unsigned long long most = 1ULL << 16;
  if (offset >= m_Size || IsDamaged())
  {
    return;
  }
  const unsigned long long n = std::min({ bytes, m_Size - offset, most });
  m_Fingerprint.push_back({ offset, std::string(m_Data + offset, static_cast<std::size_t>(n)) });
}

bool
MappedFile::HasChanged() const
{
#ifdef LFDRR_HAVE_MMAP
  struct stat st;
  if (m_Descriptor < 0 || ::fstat(m_Descriptor, &st) != 0)
  {
    return false;
  }
  if (static_cast<unsigned long long>(st.st_size) != m_Size ||
      static_cast<long long>(st.st_mtim.tv_sec) != m_ModifiedSeconds ||
      static_cast<long long>(st.st_mtim.tv_nsec) != m_ModifiedNanoseconds)
  {
    return true;
  }
  for (const KeptBytes & kept : m_Fingerprint)
  {
    if (std::memcmp(m_Data + kept.offset, kept.bytes.data(), kept.bytes.size()) != 0)
    {
      return true;
    }
  }
#endif
  return false;
}

bool
MappedFile::HandleBusError(const void * address) noexcept
{
#ifdef LFDRR_HAVE_MMAP
  const auto where = reinterpret_cast<std::uintptr_t>(address);
  for (GuardSlot & slot : Guard)
  {
    const std::uintptr_t begin = slot.begin.load(std::memory_order_acquire);
    const std::uintptr_t end = slot.end.load(std::memory_order_acquire);
    if (end != 0 && begin <= where && where < end)
    {
      // The file was cut: zeros over the rest of the mapping, so that the read goes on, and a mark.
      const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
      const auto from = where / page * page;
      if (::mmap(
            reinterpret_cast<void *>(from), end - from, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) !=
          MAP_FAILED)
      {
        slot.damaged.store(true, std::memory_order_release);
        return true;
      }
    }
  }
#else
  (void)address;
#endif
  return false;
}

bool
MappedFile::IsDamaged() const
{
#ifdef LFDRR_HAVE_MMAP
  return m_Slot >= 0 && Guard[m_Slot].damaged.load(std::memory_order_acquire);
#else
  return false;
#endif
}

void
MappedFile::Prefetch(unsigned long long offset, unsigned long long bytes) const
{
#ifdef LFDRR_HAVE_MMAP
  const auto page = static_cast<unsigned long long>(::sysconf(_SC_PAGESIZE));
  const auto from = offset / page * page;
  if (from < m_Size)
  {
    ::madvise(const_cast<char *>(m_Data) + from,
              static_cast<std::size_t>(std::min(m_Size, offset + bytes) - from),
              MADV_WILLNEED);
  }
#else
  (void)offset;
  (void)bytes;
#endif
}

void
MappedFile::FloatContainer::SetMapping(std::shared_ptr<const MappedFile> mapping, unsigned long long offset,
                                       SizeValueType count)
{
  if (!mapping || offset % sizeof(float) != 0 || offset + count * sizeof(float) > mapping->GetSize())
  {
    lfdrrExceptionMacro("the samples do not lie in the mapped file");
  }
  // Read-only memory behind a non-const pointer, as ITK's containers hold it: the slab never writes its samples.
  this->SetImportPointer(reinterpret_cast<float *>(const_cast<char *>(mapping->GetData() + offset)), count, false);
  m_Mapping = std::move(mapping);
}
} // namespace itk
