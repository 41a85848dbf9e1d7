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
#include "itkLightFieldDRRMemory.h"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#if defined(_WIN32)
#  include <malloc.h>
#elif __has_include(<sys/mman.h>)
#  include <sys/mman.h>
#endif

namespace itk
{
namespace
{
constexpr std::size_t HugePage = std::size_t{ 1 } << 21;
} // namespace

float *
AllocateLargeFloatBuffer(std::size_t count)
{
  const std::size_t bytes = (count * sizeof(float) + HugePage - 1) / HugePage * HugePage;
  void *            memory = nullptr;
#if defined(_WIN32)
  memory = _aligned_malloc(bytes, HugePage);
  if (memory == nullptr && bytes != 0)
  {
    throw std::bad_alloc();
  }
#else
  if (posix_memalign(&memory, HugePage, bytes) != 0)
  {
    throw std::bad_alloc();
  }
#  if defined(MADV_HUGEPAGE)
  madvise(memory, bytes, MADV_HUGEPAGE);
#  endif
#endif
  return static_cast<float *>(memory);
}

void
FreeLargeFloatBuffer(float * buffer) noexcept
{
#if defined(_WIN32)
  _aligned_free(buffer);
#else
  std::free(buffer);
#endif
}

void
AdviseHugePages(void * buffer, std::size_t bytes) noexcept
{
#if !defined(_WIN32) && defined(MADV_HUGEPAGE)
  const auto begin = (reinterpret_cast<std::uintptr_t>(buffer) + HugePage - 1) / HugePage * HugePage;
  const auto end = (reinterpret_cast<std::uintptr_t>(buffer) + bytes) / HugePage * HugePage;
  if (end > begin)
  {
    madvise(reinterpret_cast<void *>(begin), end - begin, MADV_HUGEPAGE);
  }
#else
  (void)buffer;
  (void)bytes;
#endif
}

unsigned long long
AvailableSystemMemory()
{
  std::ifstream      meminfo("/proc/meminfo"); // absent (not Linux): nothing is read, 0
  std::string        key;
  unsigned long long value = 0;
  std::string        unit;
  while (meminfo >> key >> value >> unit)
  {
    if (key == "MemAvailable:")
    {
      return value * 1024ULL;
    }
  }
  return 0;
}
} // namespace itk
