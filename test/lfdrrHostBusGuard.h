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
#ifndef lfdrrHostBusGuard_h
#define lfdrrHostBusGuard_h

// What a host does so that a slab file cut while mapped does not end it (the library installs no handler):
// a SIGBUS handler that asks itk::MappedSlabGuard first. Installed for a test's scope, the one before restored.

#include "itkMappedSlabGuard.h"

#include <csignal>
#include <cstring>

namespace lfdrr_test
{
class HostBusGuard
{
public:
  HostBusGuard()
  {
    struct sigaction action;
    std::memset(&action, 0, sizeof(action));
    action.sa_sigaction = &HostBusGuard::OnBusError;
    action.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGBUS, &action, &m_Previous);
  }
  ~HostBusGuard() { ::sigaction(SIGBUS, &m_Previous, nullptr); }
  HostBusGuard(const HostBusGuard &) = delete;
  HostBusGuard &
  operator=(const HostBusGuard &) = delete;

private:
  static void
  OnBusError(int signal, siginfo_t * info, void *)
  {
    if (itk::MappedSlabGuard::HandleBusError(info->si_addr))
    {
      return;
    }
    std::signal(signal, SIG_DFL); // not a slab: the fault repeats, now to the default action
  }

  struct sigaction m_Previous;
};
} // namespace lfdrr_test

#endif
