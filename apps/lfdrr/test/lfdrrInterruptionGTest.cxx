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
// Interrupted and failed writes: SIGINT or SIGTERM while lfdrr computes a light slab or writes it, and writes
// beyond a file-size limit (a full disk), must exit non-zero with one line and leave no file behind.
#include "lfdrrCommandLineTest.h"

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

namespace
{
class Interruption : public lfdrr_test::CommandLine
{
protected:
  // Starts `lfdrr slab` on a terminal (so that it shows its progress line), waits until the output holds
  // `wait` (or, with an empty `wait`, until the temporary slab file appears), sends `signal` and returns the
  // exit status and everything lfdrr printed.
  std::pair<int, std::string>
  SlabInterrupted(const std::string & imageSize, const std::string & wait, int signal)
  {
    int         master = -1;
    const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
    if (pid == 0)
    {
      if (::chdir(dir.c_str()) != 0)
      {
        ::_exit(127);
      }
      ::execl(LFDRR_EXECUTABLE,
              LFDRR_EXECUTABLE,
              "slab",
              "--ct",
              "ct.mha",
              "--geometry",
              "g.json",
              "--focal-size",
              "16x16",
              "--image-size",
              imageSize.c_str(),
              "--threads",
              "1",
              "-o",
              "s.nrrd",
              static_cast<char *>(nullptr));
      ::_exit(127);
    }
    EXPECT_GT(pid, 0);
    std::string output;
    bool        seen = false;
    const auto  deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!seen && std::chrono::steady_clock::now() < deadline)
    {
      pollfd p{ master, POLLIN, 0 };
      if (::poll(&p, 1, wait.empty() ? 1 : 100) > 0)
      {
        char      buffer[256];
        const int n = static_cast<int>(::read(master, buffer, sizeof(buffer)));
        if (n <= 0)
        {
          break; // lfdrr ended before the signal
        }
        output.append(buffer, n);
      }
      if (wait.empty())
      {
        for (const auto & name : lfdrr_test::Listing(dir))
        {
          seen = seen || name.find(".tmp") != std::string::npos;
        }
      }
      else
      {
        seen = output.find(wait) != std::string::npos;
      }
    }
    EXPECT_TRUE(seen) << "waited in vain for " << (wait.empty() ? "the temporary file" : wait) << ": " << output;
    ::kill(pid, signal);
    // Drain the terminal so that lfdrr never blocks on it.
    for (;;)
    {
      char   buffer[256];
      pollfd p{ master, POLLIN, 0 };
      if (::poll(&p, 1, 30000) <= 0)
      {
        break;
      }
      const int n = static_cast<int>(::read(master, buffer, sizeof(buffer)));
      if (n <= 0)
      {
        break;
      }
      output.append(buffer, n);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(master);
    return { WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), output };
  }
};

TEST_F(Interruption, SIGINTWhileComputingTheSlab)
{
  MakePhantomAndGeometry();
  const auto before = lfdrr_test::Listing(dir);
  const auto [status, output] = SlabInterrupted("512x512", "computing the light slab:", SIGINT);
  EXPECT_EQ(status, 128 + SIGINT) << output;
  EXPECT_NE(output.find("lfdrr: interrupted; no partial file left"), std::string::npos) << output;
  EXPECT_EQ(lfdrr_test::Listing(dir), before);
}

TEST_F(Interruption, SIGTERMWhileComputingTheSlab)
{
  MakePhantomAndGeometry();
  const auto before = lfdrr_test::Listing(dir);
  const auto [status, output] = SlabInterrupted("512x512", "computing the light slab:", SIGTERM);
  EXPECT_EQ(status, 128 + SIGTERM) << output;
  EXPECT_NE(output.find("lfdrr: interrupted; no partial file left"), std::string::npos) << output;
  EXPECT_EQ(lfdrr_test::Listing(dir), before);
}

TEST_F(Interruption, SIGTERMWhileWritingTheSlab)
{
  MakePhantomAndGeometry();
  const auto before = lfdrr_test::Listing(dir);
  // 16 x 16 x 512 x 512 samples: 256 MiB to write, long enough to be caught with the temporary file open.
  const auto [status, output] = SlabInterrupted("512x512", "", SIGTERM);
  EXPECT_EQ(status, 128 + SIGTERM) << output;
  EXPECT_NE(output.find("lfdrr: interrupted; no partial file left"), std::string::npos) << output;
  EXPECT_EQ(lfdrr_test::Listing(dir), before);
}

// A file-size limit stands in for a full disk: lfdrr ignores SIGXFSZ, so the write fails with EFBIG.
TEST_F(Interruption, WritesBeyondAFileSizeLimitAreReported)
{
  MakePhantomAndGeometry();
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0);
  // A 4 KiB limit (RLIMIT_FSIZE, SIGXFSZ at its default action in lfdrr's process): less than every output below.
  lfdrr_test::RunOptions limit;
  limit.fileSizeLimitBytes = 4096;
  ExpectRefused("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 32x32 -o s.nrrd",
                "s.nrrd",
                "cannot write",
                limit);
  ExpectRefused("phantom --size 64 -o p.mha", "p.mha", "cannot write", limit);
  ExpectRefused("phantom --size 64 -o p.nii.gz", "p.nii.gz", "cannot write", limit);
  ASSERT_EQ(Run("geometry --sad 1000 --sid 1500 --detector 256x256 --spacing 1 --ct ct.mha -o big.json").status, 0);
  for (const char * out : { "d.mha", "d.nrrd", "d.nii", "d.png", "d.tif" })
  {
    ExpectRefused(std::string("drr --ct ct.mha --geometry big.json -o ") + out, out, "cannot write", limit);
  }
  // All outputs or none: the first view's DRR (3 KiB) fits, the second's (256 KiB) does not, and neither is left.
  ExpectRefused("drr --ct ct.mha --geometry g.json --geometry big.json -o small.mha -o large.mha",
                "large.mha",
                "cannot write",
                limit);
  ExpectRefused("drr --ct ct.mha --geometry g.json -o small.mha --geometry big.json -o large.mha -o x.mha",
                "--output",
                "given 3 times for 2 --geometry");
}
} // namespace
