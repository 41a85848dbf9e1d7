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
// The module as a guest in its host: writes that leave the host's signal dispositions and descriptors alone,
// clean up on a failure and on a cooperative stop, and show a host's signal handler what to remove.
#include "itkAtomicFileWriter.h"
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkCTVolumeReader.h"
#include "itkLightSlabFileIO.h"
#include "itkLightSlabImageFilter.h"
#include "lfdrrTestUtilities.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

using namespace lfdrr_test;

namespace
{
extern "C" void
HostHandler(int)
{}

// The disposition of `signal` now.
struct sigaction
Disposition(int signal)
{
  struct sigaction now
  {};
  sigaction(signal, nullptr, &now);
  return now;
}

// The names in `folder` that hold ".tmp" (a temporary left behind).
std::vector<std::string>
Temporaries(const std::string & folder)
{
  std::vector<std::string> found;
  if (DIR * d = ::opendir(folder.c_str()))
  {
    while (const dirent * e = ::readdir(d))
    {
      const std::string name = e->d_name;
      if (name.find(".tmp") != std::string::npos)
      {
        found.push_back(name);
      }
    }
    ::closedir(d);
  }
  return found;
}

// A folder of the test's own (ctest keeps its LastTest.log.tmp in the shared output folder).
std::string
OwnFolder(const std::string & name)
{
  const std::string folder = OutputDir() + "/" + name;
  ::mkdir(folder.c_str(), 0755);
  return folder;
}

std::string
ReadText(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool
Exists(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A small slab: a 32^3 phantom, 4x4 x 32x32 samples (64 KiB).
itk::LightSlab::Pointer
SmallSlab()
{
  auto phantom = itk::AnthropomorphicPhantomImageSource<VolumeType>::New();
  phantom->SetSize(32);
  phantom->Update();
  itk::ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  const auto geometry = itk::ProjectionGeometry::FromConventional(
    1000, 1500, 0, iso, { { 32, 32 } }, itk::ProjectionGeometry::SpacingType(10.0));
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(
    *geometry, itk::ProjectionGeometry::ImageCorners(phantom->GetOutput()), { { 5, 5, 5, 5, 5, 5 } }, 4, 4, 32, 32);
  auto filter = itk::LightSlabImageFilter<VolumeType>::New();
  filter->SetInput(phantom->GetOutput());
  filter->SetSlabGeometry(slabGeometry);
  filter->Update();
  return filter->GetSlab();
}
} // namespace

TEST(AtomicFileWriter, LeavesTheHostsSignalHandlersAsTheyAre)
{
  struct sigaction host
  {};
  host.sa_handler = HostHandler;
  host.sa_flags = SA_ONSTACK; // as Python's: its flags must come back as they were (no SA_RESTART added)
  sigemptyset(&host.sa_mask);
  struct sigaction savedInt
  {
  }, savedTerm{}, savedXfsz{};
  ASSERT_EQ(sigaction(SIGINT, &host, &savedInt), 0);
  ASSERT_EQ(sigaction(SIGTERM, &host, &savedTerm), 0);
  ASSERT_EQ(sigaction(SIGXFSZ, &host, &savedXfsz), 0);
  const std::string path = OutputDir() + "/guest_text.json";
  bool              sawHandlerDuringWrite = false;
  itk::AtomicFileWriter::Write(path, [&](const std::string & temporary) {
    // During the write too: the library never swaps the host's handler for its own.
    sawHandlerDuringWrite = Disposition(SIGINT).sa_handler == HostHandler;
    std::FILE * f = std::fopen(temporary.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("{}", f);
    std::fclose(f);
  });
  itk::AtomicFileWriter::WriteText(path, "{\"a\": 1}\n");
  EXPECT_TRUE(sawHandlerDuringWrite);
  EXPECT_EQ(Disposition(SIGINT).sa_handler, HostHandler);
  EXPECT_EQ(Disposition(SIGTERM).sa_handler, HostHandler);
  EXPECT_EQ(Disposition(SIGXFSZ).sa_handler, HostHandler);
  for (const int signal : { SIGINT, SIGTERM, SIGXFSZ })
  {
    EXPECT_EQ(Disposition(signal).sa_flags & (SA_ONSTACK | SA_RESTART), SA_ONSTACK) << "signal " << signal;
  }
  EXPECT_TRUE(Exists(path));
  sigaction(SIGINT, &savedInt, nullptr);
  sigaction(SIGTERM, &savedTerm, nullptr);
  sigaction(SIGXFSZ, &savedXfsz, nullptr);
  std::remove(path.c_str());
}

TEST(AtomicFileWriter, LeavesStandardErrorAsItIs)
{
  struct stat before;
  ASSERT_EQ(::fstat(2, &before), 0);
  const std::string path = OutputDir() + "/guest_fd.json";
  struct stat       during
  {};
  itk::AtomicFileWriter::Write(path, [&](const std::string & temporary) {
    ::fstat(2, &during);
    std::FILE * f = std::fopen(temporary.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  });
  EXPECT_EQ(during.st_ino, before.st_ino);
  EXPECT_EQ(during.st_dev, before.st_dev);
  std::remove(path.c_str());
}

TEST(AtomicFileWriter, AFailedWriteLeavesNoFileAndTheGuardWrapsEachWrite)
{
  const std::string folder = OwnFolder("guest_failed");
  const std::string path = folder + "/guest_failed.json";
  std::remove(path.c_str());
  int guarded = 0;
  itk::AtomicFileWriter::SetWriteGuard([&guarded](const std::function<void()> & write) {
    ++guarded;
    write();
  });
  EXPECT_THROW(itk::AtomicFileWriter::Write(path,
                                            [](const std::string & temporary) {
                                              std::FILE * f = std::fopen(temporary.c_str(), "w");
                                              std::fputs("half", f);
                                              std::fclose(f);
                                              itkGenericExceptionMacro("the disk is full");
                                            }),
               itk::ExceptionObject);
  itk::AtomicFileWriter::WriteText(path, "whole\n");
  itk::AtomicFileWriter::SetWriteGuard(nullptr);
  EXPECT_EQ(guarded, 2);
  EXPECT_TRUE(Temporaries(folder).empty());
  EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
  std::remove(path.c_str());
}

TEST(AtomicFileWriter, AHostsSignalHandlerCanRemoveTheTemporaries)
{
  const std::string path = OutputDir() + "/guest_removed.json";
  std::remove(path.c_str());
  std::string seen;
  EXPECT_THROW(itk::AtomicFileWriter::Write(path,
                                            [&](const std::string & temporary) {
                                              std::FILE * f = std::fopen(temporary.c_str(), "w");
                                              std::fputs("{}", f);
                                              std::fclose(f);
                                              seen = temporary;
                                              EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 1u);
                                              // What a host's SIGINT handler does before it ends the process.
                                              itk::AtomicFileWriter::RemoveTemporaries();
                                            }),
               itk::ExceptionObject); // the rename then fails: the file is gone
  EXPECT_FALSE(seen.empty());
  EXPECT_FALSE(Exists(seen));
  EXPECT_FALSE(Exists(path));
  EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
}

// All outputs or none: in a transaction the files stay temporaries until Commit(); one ended without a commit
// leaves nothing; a nested one joins the outer.
TEST(AtomicFileWriter, ATransactionWritesAllOutputsOrNone)
{
  const std::string folder = OwnFolder("guest_transaction");
  const std::string a = folder + "/a.json", b = folder + "/b.csv";
  std::remove(a.c_str());
  std::remove(b.c_str());
  EXPECT_FALSE(itk::AtomicFileWriter::Transaction::IsActive());
  {
    itk::AtomicFileWriter::Transaction outputs;
    EXPECT_TRUE(itk::AtomicFileWriter::Transaction::IsActive());
    itk::AtomicFileWriter::WriteText(a, "{}\n");
    {
      itk::AtomicFileWriter::Transaction inner; // joins: its end neither commits nor removes
      itk::AtomicFileWriter::WriteText(b, "x\n");
      inner.Commit();
    }
    EXPECT_FALSE(Exists(a));
    EXPECT_FALSE(Exists(b));
    EXPECT_EQ(Temporaries(folder).size(), 2u);
    EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 2u) << "a signal handler still finds them";
    EXPECT_EQ(outputs.GetPendingFiles(), (std::vector<std::string>{ a, b }));
    // The third output fails: the command throws, and the transaction's end removes the first two.
    EXPECT_THROW(itk::AtomicFileWriter::Write(
                   folder + "/c.json", [](const std::string &) { itkGenericExceptionMacro("the disk is full"); }),
                 itk::ExceptionObject);
  }
  EXPECT_FALSE(itk::AtomicFileWriter::Transaction::IsActive());
  EXPECT_FALSE(Exists(a));
  EXPECT_FALSE(Exists(b));
  EXPECT_TRUE(Temporaries(folder).empty());
  EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
  {
    itk::AtomicFileWriter::Transaction outputs;
    itk::AtomicFileWriter::WriteText(a, "first\n");
    itk::AtomicFileWriter::WriteText(a, "{}\n"); // written twice: the last is kept
    itk::AtomicFileWriter::WriteText(b, "x\n");
    outputs.Commit();
    EXPECT_TRUE(outputs.GetPendingFiles().empty());
  }
  EXPECT_EQ(ReadText(a), "{}\n");
  EXPECT_EQ(ReadText(b), "x\n");
  EXPECT_TRUE(Temporaries(folder).empty());
  EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(AtomicFileWriter, TheFormatsItWritesAreAskedFromIt)
{
  const auto & volumes = itk::AtomicFileWriter::VolumeExtensions();
  const auto & images = itk::AtomicFileWriter::DRRExtensions(false);
  const auto & dicom = itk::AtomicFileWriter::DRRExtensions(true);
  EXPECT_EQ(volumes, (std::vector<std::string>{ ".mha", ".nrrd", ".nii", ".nii.gz" }));
  EXPECT_EQ(std::count(images.begin(), images.end(), ".png"), 1);
  EXPECT_EQ(std::count(images.begin(), images.end(), ".dcm"), 0);
  EXPECT_EQ(std::count(dicom.begin(), dicom.end(), ".dcm"), 1);
  EXPECT_EQ(dicom.size(), images.size() + 1);
}

TEST(LightSlabFileIO, AStopBetweenChunksLeavesNoFileAndALaterWriteSucceeds)
{
  const auto        slab = SmallSlab();
  const std::string folder = OwnFolder("guest_stopped");
  const std::string path = folder + "/guest_stopped.nrrd";
  std::remove(path.c_str());
  int asked = 0;
  EXPECT_THROW(itk::LightSlabFileIO::Write(*slab, path, [&asked]() { return ++asked >= 1; }), itk::ProcessAborted);
  EXPECT_EQ(asked, 1);
  EXPECT_FALSE(Exists(path));
  EXPECT_TRUE(Temporaries(folder).empty());
  itk::LightSlabFileIO::Write(*slab, path, [&asked]() { return false; });
  const auto back = itk::LightSlabFileIO::Read(path);
  const auto n = slab->GetData()->GetBufferedRegion().GetNumberOfPixels();
  ASSERT_EQ(back->GetData()->GetBufferedRegion().GetNumberOfPixels(), n);
  EXPECT_TRUE(std::equal(
    slab->GetData()->GetBufferPointer(), slab->GetData()->GetBufferPointer() + n, back->GetData()->GetBufferPointer()));
  std::remove(path.c_str());
}
