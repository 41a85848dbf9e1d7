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
// Hostile files at the command line (docs/RELIABILITY.md, "Files that are not regular files" and "Slabs read as
// written"): a FIFO, a device or a folder given as a file, files beyond their size bound, slab headers with every
// NRRD field, a slab of another CT scale. Each refused row: exit 1 (not a signal) within seconds, one line naming
// the file, the folder as before. Each honoured row: the same output as the plain file gives.
#include "lfdrrCommandLineTest.h"

#include <chrono>
#include <sys/stat.h>
#include <unistd.h>

namespace
{
using lfdrr_test::CommandLine;
using lfdrr_test::ReadText;

// A hung run is killed after 20 s (exit 137), so that the row fails instead of hanging the test.
lfdrr_test::RunOptions
Watchdog()
{
  lfdrr_test::RunOptions options;
  options.timeoutSeconds = 20;
  return options;
}

class HostileFilesCommandLine : public CommandLine
{
protected:
  void
  SetUp() override
  {
    CommandLine::SetUp();
    MakePhantomAndGeometry();
  }

  void
  MakeSlab(const std::string & name, const std::string & extra = "") const
  {
    ASSERT_EQ(Run("slab --ct ct.mha --geometry g.json --focal-size 4x4 --image-size 20x20 --range 4,4,4,4,4,4 " +
                  extra + " -o " + name)
                .status,
              0);
  }

  // Refused within seconds, by a clean exit (not a signal, not the watchdog).
  void
  ExpectRefusedQuickly(const std::string & args, const std::string & subject, const std::string & problem) const
  {
    const auto start = std::chrono::steady_clock::now();
    ExpectRefused(args, subject, problem, Watchdog());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0) << args;
  }

  void
  WriteFile(const std::string & name, const std::string & text) const
  {
    std::ofstream(dir + "/" + name, std::ios::binary) << text;
  }
};

TEST_F(HostileFilesCommandLine, AFIFOIsRefusedAtOnceWhereverAFileIsRead)
{
  MakeSlab("s.nrrd");
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0);
  ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
  const std::string problem = "fifo: not a regular file (a FIFO)";
  ExpectRefusedQuickly("drr --slab fifo --geometry g.json -o out.mha", "fifo", problem);
  ExpectRefusedQuickly("drr --ct ct.mha --geometry fifo -o out.mha", "fifo", problem);
  ExpectRefusedQuickly("drr --slab s.nrrd --geometry g.json --poses fifo -o out.mha", "fifo", problem);
  ExpectRefusedQuickly("drr --ct fifo --geometry g.json -o out.mha", "fifo", problem);
  ExpectRefusedQuickly("register --xray fifo --geometry g.json --slab s.nrrd -o out.json", "fifo", problem);
  ExpectRefusedQuickly("register --xray pr.mha --geometry fifo --slab s.nrrd -o out.json", "fifo", problem);
  ExpectRefusedQuickly("register --xray pr.mha --geometry g.json --slab fifo -o out.json", "fifo", problem);
  ExpectRefusedQuickly("register --xray pr.mha --geometry g.json --ct fifo -o out.json", "fifo", problem);
  ExpectRefusedQuickly(
    "register --xray pr.mha --geometry g.json --slab s.nrrd --mask fifo -o out.json", "fifo", problem);
  ExpectRefusedQuickly("geometry --from-dicom fifo -o out.json", "fifo", problem);
}

TEST_F(HostileFilesCommandLine, ADeviceOrAFolderIsRefused)
{
  MakeSlab("s.nrrd");
  ::mkdir((dir + "/folder").c_str(), 0755);
  ExpectRefusedQuickly("drr --ct ct.mha --geometry /dev/zero -o out.mha", "/dev/zero", "a character device");
  ExpectRefusedQuickly(
    "drr --slab s.nrrd --geometry g.json --poses /dev/zero -o out.mha", "/dev/zero", "a character device");
  ExpectRefusedQuickly("drr --slab /dev/zero --geometry g.json -o out.mha", "/dev/zero", "a character device");
  ExpectRefusedQuickly("drr --ct ct.mha --geometry folder -o out.mha", "folder", "not a regular file (a folder)");
  ExpectRefusedQuickly("drr --slab folder --geometry g.json -o out.mha", "folder", "not a regular file (a folder)");
  ExpectRefusedQuickly(
    "drr --slab s.nrrd --geometry g.json --poses folder -o out.mha", "folder", "not a regular file (a folder)");
}

TEST_F(HostileFilesCommandLine, TextFilesBeyondTheirBoundAreRefused)
{
  MakeSlab("s.nrrd");
  WriteFile("big.json", "{");
  ASSERT_EQ(::truncate((dir + "/big.json").c_str(), (16 << 20) + 1), 0);
  ExpectRefusedQuickly("drr --ct ct.mha --geometry big.json -o out.mha", "big.json", "larger than 16 MiB");
  WriteFile("big.csv", "0,0,0,0,0,0\n");
  ASSERT_EQ(::truncate((dir + "/big.csv").c_str(), (64 << 20) + 1), 0);
  ExpectRefusedQuickly(
    "drr --slab s.nrrd --geometry g.json --poses big.csv -o out.mha", "big.csv", "larger than 64 MiB");
  WriteFile("long.csv", "0,0,0,0,0,0\n" + std::string(300, 'q') + "\n");
  ExpectRefusedQuickly("drr --slab s.nrrd --geometry g.json --poses long.csv -o out.mha",
                       "long.csv",
                       std::string(80, 'q') + "\xE2\x80\xA6");
  const std::string slab = ReadText(dir + "/s.nrrd");
  WriteFile("longheader.nrrd", "NRRD0004\n# " + std::string(70000, 'x') + "\n" + slab.substr(9));
  ExpectRefusedQuickly("drr --slab longheader.nrrd --geometry g.json -o out.mha",
                       "longheader.nrrd",
                       "the NRRD header is longer than 64 KiB");
}

// A byte-order mark before the first line: the first pose is kept (three poses, slice k is pose k).
TEST_F(HostileFilesCommandLine, AByteOrderMarkKeepsTheFirstPose)
{
  MakeSlab("s.nrrd");
  const std::string poses = "1,-2,0.5,2,-1,3\n0,0,0,0,0,0\n-3,1,2,-1,4,-2\n";
  WriteFile("plain.csv", poses);
  WriteFile("bom.csv", "\xEF\xBB\xBF" + poses);
  ASSERT_EQ(Run("drr --slab s.nrrd --geometry g.json --poses plain.csv -o plain.mha").status, 0);
  const auto r = Run("drr --slab s.nrrd --geometry g.json --poses bom.csv -o bom.mha");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string plain = ReadText(dir + "/plain.mha"), bom = ReadText(dir + "/bom.mha");
  EXPECT_NE(plain.find("DimSize = 32 24 3"), std::string::npos);
  EXPECT_EQ(plain, bom) << "the stack of the file with a byte-order mark differs";
}

// Slabs whose headers use byteskip, lineskip, a detached data file or the other byte order give the DRR of the
// plain slab; encodings and fields NRRD defines but the reader does not honour are refused, naming the field.
TEST_F(HostileFilesCommandLine, SlabHeadersAreReadAsWritten)
{
  MakeSlab("s.nrrd");
  ASSERT_EQ(Run("drr --slab s.nrrd --geometry g.json --pose 1,2,-1,2,-1,1 -o plain.mha").status, 0);
  const std::string plain = ReadText(dir + "/plain.mha");
  const std::string all = ReadText(dir + "/s.nrrd");
  const auto        end = all.find("\n\n");
  const std::string header = all.substr(0, end + 1), samples = all.substr(end + 2);
  WriteFile("byteskip.nrrd", header + "byteskip: 12\n\n" + std::string(12, '\0') + samples);
  WriteFile("lineskip.nrrd", header + "lineskip: 2\n\nfirst\nsecond\n" + samples);
  WriteFile("data.raw", samples);
  WriteFile("detached.nhdr", header + "data file: data.raw\n");
  for (const std::string name : { "byteskip.nrrd", "lineskip.nrrd", "detached.nhdr" })
  {
    const auto r = Run("drr --slab " + name + " --geometry g.json --pose 1,2,-1,2,-1,1 -o x.mha");
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    EXPECT_EQ(ReadText(dir + "/x.mha"), plain) << name << " gives another DRR";
    std::remove((dir + "/x.mha").c_str());
  }
  auto replaced = [&](const std::string & from, const std::string & to) {
    std::string h = header;
    h.replace(h.find(from), from.size(), to);
    return h;
  };
  WriteFile("hex.nrrd", replaced("encoding: raw", "encoding: hex") + "\n" + samples);
  ExpectRefusedQuickly(
    "drr --slab hex.nrrd --geometry g.json -o out.mha", "hex.nrrd", "the NRRD encoding 'hex' is not supported");
  WriteFile("list.nhdr", header + "data file: LIST\ndata.raw\n");
  ExpectRefusedQuickly(
    "drr --slab list.nhdr --geometry g.json -o out.mha", "list.nhdr", "detached data is not supported");
  WriteFile("colour.nrrd", header + "colour: blue\n\n" + samples);
  ExpectRefusedQuickly(
    "drr --slab colour.nrrd --geometry g.json -o out.mha", "colour.nrrd", "'colour' is not a NRRD field");
  WriteFile("short.raw", samples.substr(0, 64));
  WriteFile("short.nhdr", header + "data file: short.raw\n");
  ExpectRefusedQuickly(
    "drr --slab short.nhdr --geometry g.json -o out.mha", "short.nhdr", "its data file short.raw is truncated");
}

// An unreadable slab says "cannot read" (as root, run as nobody).
TEST_F(HostileFilesCommandLine, AnUnreadableSlabSaysCannotRead)
{
  MakeSlab("unreadable.nrrd");
  ASSERT_EQ(::chmod((dir + "/unreadable.nrrd").c_str(), 0), 0);
  auto options = Watchdog();
  if (::geteuid() == 0)
  {
    ::chmod(dir.c_str(), 0777);
    options.asUser = 65534;
    if (lfdrr_test::RunProgram({ "test", "-x", LFDRR_EXECUTABLE, "-a", "-r", dir + "/g.json" }, options) != 0)
    {
      GTEST_SKIP() << "running as root, and nobody cannot reach lfdrr or this folder to be refused a file";
    }
  }
  ExpectRefused("drr --slab unreadable.nrrd --geometry g.json -o out.mha",
                "unreadable.nrrd",
                "cannot read (Permission denied)",
                options);
}

// register --slab --ct with a slab computed with another mu_water than the CT's ray casts use: refused, naming both.
TEST_F(HostileFilesCommandLine, ASlabOfAnotherCTScaleIsRefused)
{
  MakeSlab("s03.nrrd", "--mu-water 0.03");
  ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0);
  ExpectRefusedQuickly("register --xray pr.mha --geometry g.json --ct ct.mha --slab s03.nrrd --range 4,4,4,4,4,4 "
                       "-o out.json",
                       "s03.nrrd",
                       "computed with mu_water 0.03 /mm, but the CT ct.mha is ray cast with mu_water 0.02 /mm");
}
} // namespace
