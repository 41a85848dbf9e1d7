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
#ifndef itkMappedSlabGuard_h
#define itkMappedSlabGuard_h

#include "LightFieldDRRExport.h"

namespace itk
{
/** \class MappedSlabGuard
 * \brief What a host's SIGBUS handler calls so that a light slab file cut while mapped does not end the process.
 *
 * LightSlabFileIO::Read() maps slab files read-only (their pages are the page cache's, shared by every process
 * that maps them). If another process truncates a mapped file, reading a page past the new end raises SIGBUS,
 * whose default action ends the process. The library is a guest and installs no signal handler; a host that
 * wants to survive the cut installs its own and calls HandleBusError() first:
 *
 * \code
 * extern "C" void OnBusError(int, siginfo_t * info, void *)
 * {
 *   if (itk::MappedSlabGuard::HandleBusError(info->si_addr))
 *     return; // the rest of that mapping now reads zeros; the DRRs from it are refused
 *   // not a slab: the host's own choice (e.g. restore SIG_DFL and return, so that the fault repeats)
 * }
 * \endcode
 *
 * Where the address lies in a mapped slab, HandleBusError() maps zeros over the rest of that mapping and marks it
 * damaged: the read returns 0, and every DRR rendered from the slab afterwards is refused naming the file
 * (LightSlab::VerifyMapping()). It is async-signal-safe (lock-free loads, one mmap). `lfdrr` installs such a
 * handler; the Python module does not (a cut mapped slab then ends the interpreter, as a cut numpy.memmap does).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT MappedSlabGuard
{
public:
  MappedSlabGuard() = delete;

  /** True where `address` (siginfo_t::si_addr) lies in a mapped slab file: the rest of that mapping then reads
   * zeros and is marked damaged, and the handler may return. False for any other address. */
  static bool
  HandleBusError(const void * address) noexcept;
};
} // namespace itk

#endif
