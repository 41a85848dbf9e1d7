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
#ifndef itkLightFieldDRRMemory_h
#define itkLightFieldDRRMemory_h

// What the module asks of the system's memory, behind portable functions: the system-specific calls stay in
// src/itkLightFieldDRRMemory.cxx, out of the public headers.

#include "LightFieldDRRExport.h"

#include <cstddef>

namespace itk
{
/** A buffer of count floats for data that rays stride through (a CT's voxel weights): aligned to 2 MiB and
 * its size rounded up to whole 2 MiB, on huge pages where the system offers them (Linux transparent huge pages),
 * which spares most TLB misses; elsewhere a plain aligned allocation. The floats are not initialised. Throws
 * std::bad_alloc. Release it with FreeLargeFloatBuffer() (LargeFloatBufferDeleter); on POSIX systems it is
 * memory of posix_memalign, which std::free also releases. */
LightFieldDRR_EXPORT float *
AllocateLargeFloatBuffer(std::size_t count);

/** Releases a buffer of AllocateLargeFloatBuffer(); nullptr is ignored. */
LightFieldDRR_EXPORT void
FreeLargeFloatBuffer(float * buffer) noexcept;

/** The deleter of a std::unique_ptr<float[]> holding a buffer of AllocateLargeFloatBuffer(). */
struct LargeFloatBufferDeleter
{
  void
  operator()(float * buffer) const noexcept
  {
    FreeLargeFloatBuffer(buffer);
  }
};

/** Bytes of memory the system can give now (Linux's MemAvailable), or 0 if unknown (systems other than Linux,
 * or a kernel that does not report it). */
LightFieldDRR_EXPORT unsigned long long
AvailableSystemMemory();

/** Asks the system to back [buffer, buffer + bytes) with huge pages where it can (Linux: madvise MADV_HUGEPAGE on
 * the whole 2 MiB pages inside), before the buffer is first written: a large output (a stack of DRRs) then
 * faults once per 2 MiB, not per 4 KiB. Does nothing elsewhere. */
LightFieldDRR_EXPORT void
AdviseHugePages(void * buffer, std::size_t bytes) noexcept;
} // namespace itk

#endif
