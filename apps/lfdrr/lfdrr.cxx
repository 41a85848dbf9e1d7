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
// lfdrr: the LightFieldDRR command-line tool. Each subcommand lives in its own lfdrr<Name>Command.cxx.
#include "lfdrrCommon.h"
#include "lfdrrPictures.h"
#include "itkMappedSlabGuard.h"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <unistd.h>

namespace
{
// How the process ends is the tool's to decide, not the library's: SIGINT and SIGTERM remove the temporaries
// the library is writing, print one line and exit with 128 + the signal, at any time (computing or writing).
char                       g_Interrupted[] = "lfdrr: interrupted; no partial file left\n";
volatile std::sig_atomic_t g_MessageFd = 2; // stderr, or its saved copy while the writers are silenced

extern "C" void
RemoveTemporariesAndExit(int signal)
{
  itk::AtomicFileWriter::RemoveTemporaries();
  const ssize_t ignored = ::write(g_MessageFd, g_Interrupted, sizeof(g_Interrupted) - 1);
  (void)ignored;
  ::_exit(128 + signal);
}

// A slab file cut by another process while this one maps it raises SIGBUS on the next read of a missing page: the
// library's guard maps zeros there (and refuses the DRRs from that slab, naming the file), so the tool reports it in
// one line instead of dying. Any other SIGBUS gets the default action: the fault repeats once the handler returns.
extern "C" void
GuardMappedSlabs(int signal, siginfo_t * info, void *)
{
  if (itk::MappedSlabGuard::HandleBusError(info->si_addr))
  {
    return;
  }
  itk::AtomicFileWriter::RemoveTemporaries();
  struct sigaction fallback;
  std::memset(&fallback, 0, sizeof(fallback));
  fallback.sa_handler = SIG_DFL;
  ::sigaction(signal, &fallback, nullptr);
  if (info->si_code <= 0) // sent, not a fault: send it again, now to the default action
  {
    ::raise(signal);
  }
}

// ITK's MetaImage and NIfTI writers print their own lines on a failed write, which the library then reports:
// their stderr goes to /dev/null for the write, so that the user reads one line.
void
SilenceWriters(const std::function<void()> & write)
{
  std::cerr.flush();
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0)
  {
    g_MessageFd = saved;
    ::dup2(null, 2);
  }
  if (null >= 0)
  {
    ::close(null);
  }
  auto restore = [saved]() {
    std::fflush(stderr);
    if (saved >= 0)
    {
      ::dup2(saved, 2);
      g_MessageFd = 2;
      ::close(saved);
    }
  };
  try
  {
    write();
  }
  catch (...)
  {
    restore();
    throw;
  }
  restore();
}
} // namespace

int
main(int argc, char * argv[])
{
  CLI::App app{ "lfdrr: fast digitally reconstructed radiographs (exact Siddon-Jacobs ray casting and light "
                "fields) for 2D-3D registration" };
  // Problems are reported as one line each, by lfdrr itself; ITK's multi-line warnings would bury them.
  itk::Object::GlobalWarningDisplayOff();
  std::signal(SIGINT, RemoveTemporariesAndExit);
  std::signal(SIGTERM, RemoveTemporariesAndExit);
  std::signal(SIGXFSZ, SIG_IGN); // a write beyond the file-size limit then fails (EFBIG) and is reported
  struct sigaction busAction;
  std::memset(&busAction, 0, sizeof(busAction));
  busAction.sa_sigaction = GuardMappedSlabs;
  busAction.sa_flags = SA_SIGINFO | SA_NODEFER;
  sigemptyset(&busAction.sa_mask);
  ::sigaction(SIGBUS, &busAction, nullptr);
  itk::AtomicFileWriter::SetWriteGuard(SilenceWriters);
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfdrr 0.1.0");
  lfdrr::AddPhantomCommand(app);
  lfdrr::AddGeometryCommand(app);
  lfdrr::AddDRRCommand(app);
  lfdrr::AddSlabCommand(app);
  lfdrr::AddRegisterCommand(app);
  lfdrr::AddEvaluateCommand(app);
  lfdrr::AddSimilarityCommand(app);
  lfdrr::AddTrackCommand(app);
  lfdrr::AddShowGeometryCommand(app);

  auto name = [&app]() {
    const auto subs = app.get_subcommands();
    return std::string("lfdrr") + (subs.empty() ? "" : " " + subs.front()->get_name());
  };
  try
  {
    // A command's outputs are renamed onto their names only when all of them are written: all or none.
    itk::AtomicFileWriter::Transaction outputs;
    app.parse(argc, argv);
    outputs.Commit();
  }
  catch (const CLI::CallForHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForAllHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForVersion & e)
  {
    return app.exit(e);
  }
  catch (const CLI::ParseError & e)
  {
    std::cerr << name() << ": error: " << e.what() << " (see --help)" << std::endl;
    return 2;
  }
  catch (const lfdrr::Error & e)
  {
    std::cerr << name() << ": error: " << e.what() << std::endl;
    return 1;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << name() << ": error: " << itk::OneLineDescription(e.GetDescription()) << std::endl;
    return 1;
  }
  catch (const std::bad_alloc &)
  {
    std::cerr << name() << ": error: out of memory" << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << name() << ": error: " << e.what() << std::endl;
    return 1;
  }
  return lfdrr::ExitStatus();
}
