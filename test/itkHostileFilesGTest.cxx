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
// Hostile files: FIFOs, devices and folders refused before anything opens them; text reads bounded; every NRRD
// field of a slab honoured or refused; a slab changed while mapped refused; a slab of another CT scale refused.
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkByteSwapper.h"
#include "itkCTVolumeReader.h"
#include "itkCommand.h"
#include "itkDRRBatchImageSource.h"
#include "itkImageFileChecks.h"
#include "itkImageFileWriter.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightSlabFileIO.h"
#include "itkLightSlabImageFilter.h"
#include "itkProjectionGeometry.h"
#include "itkRadiographReader.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"
#include "lfdrrTestUtilities.h"

#include "gtest/gtest.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace
{
using CTType = itk::Image<float, 3>;
using DRRType = itk::Image<float, 2>;
using PoseType = itk::DRRBatchImageSource::PoseType;
using Checks = itk::ImageFileChecks;
using lfdrr_test::Refusal;

// A fresh folder per test.
std::string
Folder()
{
  const auto *      info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = lfdrr_test::OutputDir() + "/hostile_" + info->name();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `f` is refused with one line that begins with `path` and contains `problem`.
void
ExpectRefused(const std::function<void()> & f, const std::string & path, const std::string & problem)
{
  const std::string m = Refusal(f);
  EXPECT_EQ(m.rfind(path, 0), 0u) << "'" << m << "' should begin with " << path;
  EXPECT_NE(m.find(problem), std::string::npos) << "'" << m << "' should say " << problem;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

void
WriteText(const std::string & path, const std::string & text)
{
  std::ofstream(path, std::ios::binary) << text;
}

std::string
ReadBytes(const std::string & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Case
{
  CTType::Pointer                  ct;
  itk::ProjectionGeometry::Pointer geometry;
  itk::LightSlab::ConstPointer     slab;
};

// The phantom, a geometry and a small slab of it (mu_water `mu`).
Case
MakeCase(double mu = 0.02)
{
  Case c;
  auto phantom = itk::AnthropomorphicPhantomImageSource<CTType>::New();
  phantom->SetSize(40);
  phantom->Update();
  c.ct = phantom->GetOutput();
  c.geometry = itk::ProjectionGeometry::FromConventional(
    1000, 1500, 0, itk::CTVolumeReader::Center(c.ct), { { 40, 28 } }, itk::ProjectionGeometry::SpacingType(7.0));
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->SetWaterAttenuation(mu);
  slabGeometry->Fit(*c.geometry, c.ct.GetPointer(), { { 5, 5, 5, 5, 5, 5 } }, 4, 4, 40, 28);
  auto slab = itk::LightSlabImageFilter<CTType>::New();
  slab->SetInput(c.ct);
  slab->SetSlabGeometry(slabGeometry);
  slab->Update();
  c.slab = slab->GetSlab();
  return c;
}

const Case &
TheCase()
{
  static const Case c = MakeCase();
  return c;
}

// Opens the FIFO for writing, without blocking, every few milliseconds while it runs: an open succeeds only
// while a reader holds the FIFO open, so `opened` says whether any code under test opened it (a blocked reader
// is released by it, so the test ends either way).
class FIFOWatch
{
public:
  explicit FIFOWatch(const std::string & path)
    : m_Path(path)
    , m_Thread([this] {
      while (!m_Stop)
      {
        const int fd = ::open(m_Path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd >= 0)
        {
          m_Opened = true;
          ::close(fd);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    })
  {}
  ~FIFOWatch()
  {
    m_Stop = true;
    m_Thread.join();
  }
  bool
  Opened() const
  {
    return m_Opened;
  }

private:
  std::string       m_Path;
  std::atomic<bool> m_Stop{ false };
  std::atomic<bool> m_Opened{ false };
  std::thread       m_Thread;
};

// The header and samples of a slab file written by LightSlabFileIO.
struct SlabFile
{
  std::string header; // up to and with the newline before the blank line
  std::string samples;
};

SlabFile
SplitSlab(const std::string & path)
{
  const std::string all = ReadBytes(path);
  const auto        end = all.find("\n\n");
  return { all.substr(0, end + 1), all.substr(end + 2) };
}

std::string
Replaced(std::string s, const std::string & from, const std::string & to)
{
  const auto at = s.find(from);
  if (at != std::string::npos)
  {
    s.replace(at, from.size(), to);
  }
  return s;
}

// The samples of a slab, as bytes.
std::string
SamplesOf(const itk::LightSlab & slab)
{
  const auto * data = slab.GetData();
  return std::string(reinterpret_cast<const char *>(data->GetBufferPointer()),
                     data->GetBufferedRegion().GetNumberOfPixels() * sizeof(float));
}
} // namespace

// Every reader refuses a FIFO with no writer at once, and none opens it (the watch would see the open).
TEST(HostileFiles, AFIFOIsRefusedByEveryReaderWithoutBeingOpened)
{
  const std::string dir = Folder();
  const std::string fifo = dir + "/f.nrrd";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const auto start = std::chrono::steady_clock::now();
  {
    FIFOWatch         watch(fifo);
    const std::string problem = "not a regular file (a FIFO)";
    ExpectRefused([&] { Checks::CheckRegularFile(fifo, "file"); }, fifo, problem);
    ExpectRefused([&] { Checks::CheckReadableFile(fifo, "file"); }, fifo, problem);
    ExpectRefused([&] { Checks::ReadTextFile(fifo, "file", 100); }, fifo, problem);
    ExpectRefused([&] { itk::ProjectionGeometry::Read(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::DRRBatchImageSource::ReadPoses(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::LightSlabFileIO::Read(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::CTVolumeReader::Read(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::RadiographReader::Read(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::RadiographReader::ReadMask(fifo); }, fifo, problem);
    ExpectRefused([&] { itk::RadiographReader::ReadView(fifo, TheCase().geometry); }, fifo, problem);
    ExpectRefused([&] { itk::RadiographReader::ReadGeometry(fifo); }, fifo, problem);
    // A DICOM series folder holding a FIFO: refused, naming the entry, before any reader of the folder opens it.
    const std::string m = Refusal([&] { itk::CTVolumeReader::Read(dir); });
    EXPECT_NE(m.find(fifo + ": not a regular file (a FIFO) in the folder"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_FALSE(watch.Opened()) << "a reader opened the FIFO";
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

// A device is refused (/dev/zero would be read without end), and so is a folder where a file is expected.
TEST(HostileFiles, ADamagedPNGIsRefusedInOneLineNotAborted)
{
  // libpng aborts the process on a damaged chunk (a fuzzer found one: a chunk type of non-letters): the chunks are
  // checked first. A PNG written by ITK reads; the same with a chunk's type, its CRC, its length or its end spoiled
  // is refused in one line naming the file.
  const std::string good = "hostile_good.png";
  {
    auto image = itk::Image<unsigned char, 2>::New();
    image->SetRegions(itk::Size<2>{ { 16, 12 } });
    image->Allocate();
    image->FillBuffer(7);
    auto writer = itk::ImageFileWriter<itk::Image<unsigned char, 2>>::New();
    writer->SetFileName(good);
    writer->SetInput(image);
    writer->Update();
  }
  EXPECT_NO_THROW(itk::RadiographReader::Read(good));
  std::ifstream                    in(good, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 45u);
  struct Damage
  {
    const char *                                      name;
    std::function<void(std::vector<unsigned char> &)> spoil;
    const char *                                      why;
  };
  const Damage damages[] = {
    { "type", [](std::vector<unsigned char> & b) { b[8 + 25 + 4] = 0x00; }, "type is not four letters" },
    { "crc", [](std::vector<unsigned char> & b) { b[8 + 8 + 13] ^= 0x01; }, "CRC of its IHDR chunk" },
    { "length", [](std::vector<unsigned char> & b) { b[8 + 25] = 0x7f; }, "runs past the end" },
    { "cut", [](std::vector<unsigned char> & b) { b.resize(b.size() - 12); }, "cut short" },
  };
  for (const auto & damage : damages)
  {
    auto spoiled = bytes;
    damage.spoil(spoiled);
    const std::string path = std::string("hostile_") + damage.name + ".png";
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char *>(spoiled.data()), spoiled.size());
    try
    {
      itk::RadiographReader::Read(path);
      ADD_FAILURE() << damage.name << ": read";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      EXPECT_NE(message.find(path + ": not a valid PNG file"), std::string::npos) << message;
      EXPECT_NE(message.find(damage.why), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
    std::remove(path.c_str());
  }
  std::remove(good.c_str());
}

TEST(HostileFiles, DevicesAndFoldersAreRefused)
{
  const std::string dir = Folder();
  for (const std::string & device : { std::string("/dev/zero"), std::string("/dev/null") })
  {
    const std::string problem = "not a regular file (a character device)";
    ExpectRefused([&] { itk::ProjectionGeometry::Read(device); }, device, problem);
    ExpectRefused([&] { itk::DRRBatchImageSource::ReadPoses(device); }, device, problem);
    ExpectRefused([&] { itk::LightSlabFileIO::Read(device); }, device, problem);
    ExpectRefused([&] { itk::RadiographReader::ReadGeometry(device); }, device, problem);
    ExpectRefused([&] { itk::RadiographReader::ReadView(device, TheCase().geometry); }, device, problem);
    ExpectRefused([&] { itk::CTVolumeReader::Read(device); }, device, problem);
  }
  ExpectRefused([&] { itk::ProjectionGeometry::Read(dir); }, dir, "not a regular file (a folder)");
  ExpectRefused([&] { itk::DRRBatchImageSource::ReadPoses(dir); }, dir, "not a regular file (a folder)");
  ExpectRefused([&] { itk::LightSlabFileIO::Read(dir); }, dir, "not a regular file (a folder)");
}

// Text reads are bounded: a file over the bound is refused from its size, before it is read.
TEST(HostileFiles, TextFilesLargerThanTheirBoundAreRefused)
{
  const std::string dir = Folder();
  auto              sparse = [&](const std::string & name, std::size_t bytes) {
    const std::string path = dir + "/" + name;
    WriteText(path, "{");
    EXPECT_EQ(::truncate(path.c_str(), static_cast<off_t>(bytes)), 0);
    return path;
  };
  const std::string json = sparse("big.json", Checks::MaximumGeometryFileBytes + 1);
  ExpectRefused([&] { itk::ProjectionGeometry::Read(json); }, json, "the geometry file is larger than 16 MiB");
  const std::string csv = sparse("big.csv", Checks::MaximumPoseFileBytes + 1);
  ExpectRefused([&] { itk::DRRBatchImageSource::ReadPoses(csv); }, csv, "the pose file is larger than 64 MiB");
  // At the bound itself the geometry is read (and refused for what it says, not for its size).
  const std::string edge = sparse("edge.json", Checks::MaximumGeometryFileBytes);
  const std::string m = Refusal([&] { itk::ProjectionGeometry::Read(edge); });
  EXPECT_EQ(m.find("larger than"), std::string::npos) << m;
  EXPECT_NE(m.find("invalid JSON"), std::string::npos) << m;
  // A slab header longer than 64 KiB.
  const std::string nrrd = dir + "/long.nrrd";
  WriteText(nrrd, "NRRD0004\n# " + std::string(Checks::MaximumSlabHeaderBytes, 'x') + "\n\n");
  ExpectRefused([&] { itk::LightSlabFileIO::Read(nrrd); }, nrrd, "the NRRD header is longer than 64 KiB");
}

// A bad line is quoted cut at 80 characters with an ellipsis; a line beyond 4096 characters is refused as such.
TEST(HostileFiles, LongBadLinesAreCutInMessages)
{
  const std::string dir = Folder();
  const std::string csv = dir + "/p.csv";
  WriteText(csv, "tx,ty,tz,rx,ry,rz\n0,0,0,0,0,0\n" + std::string(500, 'z') + "\n");
  std::string m = Refusal([&] { itk::DRRBatchImageSource::ReadPoses(csv); });
  EXPECT_NE(m.find("line 3: expected six numbers"), std::string::npos) << m;
  EXPECT_NE(m.find(std::string(80, 'z') + "\xE2\x80\xA6\""), std::string::npos) << m;
  EXPECT_EQ(m.find(std::string(81, 'z')), std::string::npos) << m;
  EXPECT_LT(m.size(), 250u);
  WriteText(csv, "0,0,0,0,0,0\n" + std::string(5000, '1') + "\n");
  m = Refusal([&] { itk::DRRBatchImageSource::ReadPoses(csv); });
  EXPECT_NE(m.find("line 2 is longer than 4096 characters"), std::string::npos) << m;
  EXPECT_LT(m.size(), 250u);
  EXPECT_EQ(Checks::Excerpt("a\tb\nc"), "a?b?c");
  EXPECT_EQ(Checks::Excerpt("\xC3\xA9\xC3\xA9\xC3\xA9", 2), "\xC3\xA9\xC3\xA9\xE2\x80\xA6"); // cut between characters
}

// A UTF-8 byte-order mark before the first line is skipped: the first pose is kept, and slice k is pose k.
TEST(HostileFiles, AByteOrderMarkDoesNotLoseTheFirstPose)
{
  const std::string           dir = Folder();
  const std::string           csv = dir + "/bom.csv";
  const std::vector<PoseType> poses{ { { 1, -2, 0.5, 2, -1, 3 } },
                                     { { 0, 0, 0, 0, 0, 0 } },
                                     { { -3, 1, 2, -1, 4, -2 } } };
  for (const std::string & header : { std::string(), std::string("tx,ty,tz,rx,ry,rz\r\n") })
  {
    WriteText(csv, "\xEF\xBB\xBF" + header + "1,-2,0.5,2,-1,3\r\n0,0,0,0,0,0\r\n-3,1,2,-1,4,-2\r\n");
    const auto read = itk::DRRBatchImageSource::ReadPoses(csv);
    ASSERT_EQ(read.size(), 3u) << (header.empty() ? "no header" : "a header");
    for (std::size_t k = 0; k < 3; ++k)
    {
      EXPECT_EQ(read[k], poses[k]) << k;
    }
    auto lf = itk::LightFieldImageFilter<DRRType>::New();
    lf->SetInput(TheCase().slab);
    lf->SetGeometry(TheCase().geometry);
    auto batch = itk::DRRBatchImageSource::New();
    batch->SetProjector(lf);
    batch->SetPoses(read);
    batch->Update();
    const std::size_t pixels = 40 * 28;
    for (std::size_t k = 0; k < 3; ++k)
    {
      lf->SetPose(poses[k]);
      lf->Update();
      const float * single = lf->GetOutput()->GetBufferPointer();
      EXPECT_TRUE(std::equal(single, single + pixels, batch->GetOutput()->GetBufferPointer() + k * pixels))
        << "slice " << k;
    }
  }
}

// Every NRRD field a slab header may hold is honoured (the samples read are the samples written) or refused
// with a line naming it.
TEST(HostileFiles, NRRDFieldsAreHonouredOrRefused)
{
  const std::string dir = Folder();
  const std::string original = dir + "/s.nrrd";
  itk::LightSlabFileIO::Write(*TheCase().slab, original);
  const auto        file = SplitSlab(original);
  const std::string expected = SamplesOf(*TheCase().slab);
  ASSERT_EQ(file.samples, expected);
  auto write = [&](const std::string & name, const std::string & header, const std::string & data) {
    const std::string path = dir + "/" + name;
    WriteText(path, header + "\n" + data);
    return path;
  };
  std::string swapped = file.samples;
  for (std::size_t k = 0; k + 4 <= swapped.size(); k += 4)
  {
    std::swap(swapped[k], swapped[k + 3]);
    std::swap(swapped[k + 1], swapped[k + 2]);
  }
  WriteText(dir + "/data.raw", file.samples);
  WriteText(dir + "/skipped.raw", "0123456" + file.samples);
  const std::string otherEndian = itk::ByteSwapper<float>::SystemIsLittleEndian() ? "big" : "little";
  const std::string ourEndian = itk::ByteSwapper<float>::SystemIsLittleEndian() ? "little" : "big";
  const std::vector<std::pair<std::string, std::string>> honoured = {
    { "byteskip", write("byteskip.nrrd", file.header + "byteskip: 12\n", std::string(12, '\0') + file.samples) },
    { "byte skip, odd", write("oddskip.nrrd", file.header + "byte skip: 13\n", std::string(13, 'x') + file.samples) },
    { "byte skip -1", write("end.nrrd", file.header + "byte skip: -1\n", "junk" + file.samples) },
    { "lineskip", write("lineskip.nrrd", file.header + "lineskip: 2\n", "one\ntwo, longer\n" + file.samples) },
    { "line skip and byte skip",
      write("both.nrrd", file.header + "line skip: 1\nbyte skip: 3\n", "a line\nabc" + file.samples) },
    { "endian " + otherEndian,
      write("swapped.nrrd", Replaced(file.header, "endian: " + ourEndian, "endian: " + otherEndian), swapped) },
    { "data file", write("detached.nhdr", file.header + "data file: data.raw\n", "") },
    { "datafile, byte skip", write("detached2.nhdr", file.header + "datafile: ./skipped.raw\nbyte skip: 7\n", "") },
    { "key/value",
      write("kv.nrrd", file.header + "note:=a: b\nspace units: \"mm\" \"mm\" \"mm\" \"mm\"\n", file.samples) },
  };
  for (const auto & [what, honouredPath] : honoured)
  {
    const std::string &     path = honouredPath; // a lambda may not capture a structured binding (clang before C++20)
    itk::LightSlab::Pointer slab;
    ASSERT_NO_THROW(slab = itk::LightSlabFileIO::Read(path))
      << what << ": " << Refusal([&] { itk::LightSlabFileIO::Read(path); });
    EXPECT_TRUE(SamplesOf(*slab) == expected) << what << ": other samples than written";
  }
  // A detached header without the blank line that ends an attached one, as NRRD writes them.
  {
    std::string       header = file.header + "data file: data.raw\n";
    const std::string path = dir + "/noblank.nhdr";
    WriteText(path, header);
    itk::LightSlab::Pointer slab;
    ASSERT_NO_THROW(slab = itk::LightSlabFileIO::Read(path));
    EXPECT_TRUE(SamplesOf(*slab) == expected);
  }
  const std::vector<std::array<std::string, 2>> refused = {
    { write("list.nhdr", file.header + "data file: LIST\ndata.raw\n", ""),
      "detached data is not supported (data file: LIST)" },
    { write("numbered.nhdr", file.header + "data file: slice%03d.raw 0 3 1\n", ""), "detached data is not supported" },
    { write("missingdata.nhdr", file.header + "data file: none.raw\n", ""), "no such data file" },
    { write("shortdata.nhdr", file.header + "data file: short.raw\n", ""), "" },
    { write("hex.nrrd", Replaced(file.header, "encoding: raw", "encoding: hex"), file.samples),
      "the NRRD encoding 'hex' is not supported" },
    { write("bz.nrrd", Replaced(file.header, "encoding: raw", "encoding: bzip2"), file.samples),
      "the NRRD encoding 'bzip2' is not supported" },
    { write("noendian.nrrd", Replaced(file.header, "endian: " + ourEndian + "\n", ""), file.samples),
      "the NRRD field 'endian' must be little or big" },
    { write("noencoding.nrrd", Replaced(file.header, "encoding: raw\n", ""), file.samples),
      "the NRRD field 'encoding' is missing" },
    { write("unknown.nrrd", file.header + "colour: blue\n", file.samples), "'colour' is not a NRRD field" },
    { write("notafield.nrrd", file.header + "just words\n", file.samples), "is neither a field nor a key/value" },
    { write("block.nrrd", file.header + "block size: 4\n", file.samples),
      "the NRRD field 'block size' is not supported" },
    { write("badskip.nrrd", file.header + "byte skip: -2\n", file.samples), "must be a whole number" },
    { write("gzskip.nrrd", Replaced(file.header, "encoding: raw", "encoding: gzip") + "byte skip: 4\n", file.samples),
      "'line skip' and 'byte skip' are supported with encoding raw only" },
    { write("short.nrrd", file.header + "byte skip: 64\n", file.samples), "the light slab file is truncated" },
    { write("farlines.nrrd",
            file.header + "line skip: 1\n",
            std::string(Checks::MaximumSlabHeaderBytes, 'x') + file.samples),
      "the NRRD line skip of 1 lines" },
  };
  WriteText(dir + "/short.raw", file.samples.substr(0, 100));
  for (const auto & [refusedPath, problem] : refused)
  {
    const std::string & path = refusedPath; // a lambda may not capture a structured binding (clang before C++20)
    const std::string   want = path.find("shortdata") != std::string::npos
                                 ? "its data file " + dir + "/short.raw is truncated (100 of"
                                 : problem;
    const std::string   m = Refusal([&] { itk::LightSlabFileIO::Read(path); });
    EXPECT_NE(m.find(want), std::string::npos) << path << ": " << m;
    EXPECT_NE(m.find(path.find("missingdata") != std::string::npos ? dir + "/none.raw" : path), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.find("\n"), std::string::npos);
  }
}

// An unreadable slab says "cannot read", not "not a light slab" (as root: checked as nobody, in a child).
TEST(HostileFiles, AnUnreadableSlabSaysCannotRead)
{
  const std::string dir = Folder();
  const std::string path = dir + "/s.nrrd";
  itk::LightSlabFileIO::Write(*TheCase().slab, path);
  ASSERT_EQ(::chmod(path.c_str(), 0), 0);
  if (::geteuid() != 0)
  {
    ExpectRefused([&] { itk::LightSlabFileIO::Read(path); }, path, "cannot read (Permission denied)");
    return;
  }
  int pipeEnds[2];
  ASSERT_EQ(::pipe(pipeEnds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    ::close(pipeEnds[0]);
    std::string m = "cannot become nobody";
    if (::setgid(65534) == 0 && ::setuid(65534) == 0)
    {
      m = Refusal([&] { itk::LightSlabFileIO::Read(path); });
    }
    (void)!::write(pipeEnds[1], m.data(), m.size());
    ::_exit(0);
  }
  ::close(pipeEnds[1]);
  std::string m;
  char        buffer[512];
  for (ssize_t n; (n = ::read(pipeEnds[0], buffer, sizeof(buffer))) > 0;)
  {
    m.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipeEnds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(m.rfind(path, 0), 0u) << m;
  EXPECT_NE(m.find("cannot read (Permission denied)"), std::string::npos) << m;
  EXPECT_EQ(m.find("not a light slab"), std::string::npos) << m;
}

namespace
{
// Rewrites the samples of a slab file in place (the same file, the same size): the middle sample and the header's
// padding comment, with the modification time set back to what it was when `keepTime` (a rewrite within one tick
// of the file system's clock).
void
RewriteInPlace(const std::string & path, bool header, bool keepTime)
{
  struct stat before;
  ASSERT_EQ(::stat(path.c_str(), &before), 0);
  const auto file = SplitSlab(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    if (header)
    {
      const auto at = file.header.find("for memory mapping");
      f.seekp(static_cast<std::streamoff>(at));
      f.write("FOR", 3);
    }
    else
    {
      const float value = 123.0f;
      f.seekp(static_cast<std::streamoff>(file.header.size() + 1 + file.samples.size() / 2 / 4 * 4));
      f.write(reinterpret_cast<const char *>(&value), sizeof(value));
    }
  }
  struct timespec times[2] = { before.st_atim, before.st_mtim };
  if (!keepTime)
  {
    times[1].tv_sec += 1; // a later time, as a rewrite a tick later has
  }
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), times, 0), 0);
}
} // namespace

// A mapped slab rewritten in place between its mapping and a DRR, or during a batch, is refused, naming it; the
// check is on the size and time of the file and on its header and end samples, so it holds within one clock tick.
TEST(HostileFiles, ASlabChangedWhileMappedIsRefused)
{
  const std::string dir = Folder();
  struct Change
  {
    const char * what;
    bool         header, keepTime;
  };
  for (const Change change :
       { Change{ "samples, later time", false, false }, Change{ "header, same time", true, true } })
  {
    const std::string path = dir + "/s.nrrd";
    itk::LightSlabFileIO::Write(*TheCase().slab, path);
    auto slab = itk::LightSlabFileIO::Read(path);
    ASSERT_TRUE(slab->IsMapped());
    auto lf = itk::LightFieldImageFilter<DRRType>::New();
    lf->SetInput(slab);
    lf->SetGeometry(TheCase().geometry);
    ASSERT_NO_THROW(lf->Update()); // unchanged: rendered
    RewriteInPlace(path, change.header, change.keepTime);
    lf->SetPose({ { 1, 0, 0, 0, 0, 0 } });
    ExpectRefused(
      [&] { lf->Update(); }, path, "the light slab file changed while it was read; the DRRs are not written");
    // Read again, it renders.
    auto again = itk::LightSlabFileIO::Read(path);
    lf->SetInput(again);
    EXPECT_NO_THROW(lf->Update()) << change.what;
  }
  // During a batch: the file rewritten as the batch starts (a hook on its StartEvent), on 1 and 2 threads.
  for (int threads : { 1, 2 })
  {
    const std::string path = dir + "/b.nrrd";
    itk::LightSlabFileIO::Write(*TheCase().slab, path);
    auto slab = itk::LightSlabFileIO::Read(path);
    auto lf = itk::LightFieldImageFilter<DRRType>::New();
    lf->SetInput(slab);
    lf->SetGeometry(TheCase().geometry);
    lf->SetNumberOfThreads(threads);
    auto batch = itk::DRRBatchImageSource::New();
    batch->SetProjector(lf);
    batch->SetPoses(std::vector<PoseType>(64, PoseType{ { 0.5, 0, 0, 0, 0, 0 } }));
    auto hook = itk::CStyleCommand::New();
    hook->SetClientData(const_cast<char *>(path.c_str()));
    hook->SetCallback([](itk::Object *, const itk::EventObject &, void * data) {
      RewriteInPlace(static_cast<const char *>(data), false, false);
    });
    batch->AddObserver(itk::StartEvent(), hook);
    ExpectRefused([&] { batch->Update(); }, path, "changed while it was read");
  }
  // From another thread while a batch of 2000 poses runs: refused, or (had the batch ended first) every slice the
  // DRR of the slab as it was; never a stack that mixes the two.
  {
    const std::string path = dir + "/t.nrrd";
    itk::LightSlabFileIO::Write(*TheCase().slab, path);
    auto slab = itk::LightSlabFileIO::Read(path);
    auto lf = itk::LightFieldImageFilter<DRRType>::New();
    lf->SetInput(slab);
    lf->SetGeometry(TheCase().geometry);
    lf->SetNumberOfThreads(2);
    std::vector<PoseType> poses;
    for (int k = 0; k < 2000; ++k)
    {
      poses.push_back({ { 0.002 * k - 2, 0, 0, 0, 0.001 * k - 1, 0 } });
    }
    auto batch = itk::DRRBatchImageSource::New();
    batch->SetProjector(lf);
    batch->SetPoses(poses);
    std::atomic<bool> started{ false };
    auto              start = itk::CStyleCommand::New();
    start->SetClientData(&started);
    start->SetCallback([](itk::Object *, const itk::EventObject &, void * data) {
      static_cast<std::atomic<bool> *>(data)->store(true);
    });
    batch->AddObserver(itk::StartEvent(), start);
    std::thread       writer([&] {
      while (!started)
      {
        std::this_thread::yield();
      }
      RewriteInPlace(path, false, false);
    });
    const std::string m = Refusal([&] { batch->Update(); });
    writer.join();
    if (m.empty())
    {
      auto reference = itk::LightFieldImageFilter<DRRType>::New();
      reference->SetInput(TheCase().slab);
      reference->SetGeometry(TheCase().geometry);
      const std::size_t pixels = 40 * 28;
      for (std::size_t k = 0; k < poses.size(); k += 97)
      {
        reference->SetPose(poses[k]);
        reference->Update();
        const float * single = reference->GetOutput()->GetBufferPointer();
        EXPECT_TRUE(std::equal(single, single + pixels, batch->GetOutput()->GetBufferPointer() + k * pixels)) << k;
      }
    }
    else
    {
      EXPECT_NE(m.find(path + ": the light slab file changed while it was read"), std::string::npos) << m;
    }
  }
}

// register --slab --ct: a slab computed with another mu_water (or without the HU conversion) than the CT's ray
// casts is refused, naming both values.
TEST(HostileFiles, ASlabOfAnotherCTScaleIsRefused)
{
  const Case & c = TheCase();
  const Case   other = MakeCase(0.03);
  auto         drr = itk::RayCastDRRImageFilter<CTType>::New();
  drr->SetInput(c.ct);
  drr->SetGeometry(c.geometry);
  drr->SetConvertHUToAttenuation(true);
  drr->Update();
  auto                              registration = itk::RadiographRegistration::New();
  itk::RadiographRegistration::View view;
  view.radiograph = drr->GetOutput();
  view.geometry = c.geometry;
  view.slab = other.slab;
  view.slabName = "s03.nrrd";
  registration->AddView(view);
  registration->SetCT(c.ct);
  registration->SetCTName("ct.mha");
  const std::string m = Refusal([&] { registration->Update(); });
  EXPECT_NE(m.find("s03.nrrd: the light slab was computed with mu_water 0.03 /mm, but the CT ct.mha is ray cast with "
                   "mu_water 0.02 /mm"),
            std::string::npos)
    << m;
  // The same scale passes the check (and registers).
  registration->SetWaterAttenuation(0.03);
  const std::string passed = Refusal([&] { registration->Update(); });
  EXPECT_EQ(passed.find("mu_water"), std::string::npos) << passed;
}

// The one rule by which a radiograph is of the CT's patient: Patient IDs where both have one, else name and birth
// date where both have both; files that name nobody pass.
TEST(HostileFiles, PatientIdentitiesAreComparedByIDThenNameAndBirthDate)
{
  itk::PatientIdentity ct, xray;
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"), "") << "neither names a patient";
  ct.patientID = "P-001";
  ct.patientName = "DOE^JOHN";
  ct.patientBirthDate = "19500101";
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"), "") << "a PNG says no patient";
  xray.patientID = "P-001 "; // DICOM's padding
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"), "");
  xray.patientID = "P-002";
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"),
            "x.dcm: Patient ID (0010,0020) is 'P-002' but ct's is 'P-001': images of another patient");
  // Without an ID on one side: name and birth date.
  xray.patientID.clear();
  xray.patientName = "DOE^JOHN";
  xray.patientBirthDate = "19500101";
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"), "");
  xray.patientBirthDate = "19600101";
  EXPECT_NE(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct").find("(0010,0030)"), std::string::npos);
  xray.patientBirthDate.clear(); // a name alone is not compared: names repeat
  EXPECT_EQ(itk::PatientIdentity::SamePatientOrWhy(xray, "x.dcm", ct, "ct"), "");
  EXPECT_TRUE(ct.NamesPatient());
  EXPECT_FALSE(xray.NamesPatient());
}

// A registration refuses radiographs of another patient than the CT's (or than view 1's), unless allowed, and
// records the identities it was given.
TEST(HostileFiles, AnotherPatientsRadiographIsRefusedUnlessAllowed)
{
  const Case & c = TheCase();
  auto         drr = itk::RayCastDRRImageFilter<CTType>::New();
  drr->SetInput(c.ct);
  drr->SetGeometry(c.geometry);
  drr->Update();
  auto                              registration = itk::RadiographRegistration::New();
  itk::RadiographRegistration::View view;
  view.radiograph = drr->GetOutput();
  view.geometry = c.geometry;
  view.slab = c.slab;
  view.name = "x.dcm";
  view.identity.patientID = "P-002";
  view.identity.frameOfReferenceUID = "1.2.3.4";
  registration->AddView(view);
  itk::PatientIdentity ct;
  ct.patientID = "P-001";
  ct.frameOfReferenceUID = "1.2.3";
  registration->SetCTIdentity(ct);
  registration->SetCTName("ct.dcm");
  const std::string m = Refusal([&] { registration->Update(); });
  EXPECT_EQ(m,
            "x.dcm: Patient ID (0010,0020) is 'P-002' but ct.dcm's is 'P-001': images of another patient; if they "
            "are of one patient, allow it (--allow-other-patient)");
  auto settings = registration->GetSettings();
  settings.allowOtherPatient = true;
  registration->SetSettings(settings);
  ASSERT_EQ(Refusal([&] { registration->Update(); }), "");
  EXPECT_TRUE(registration->GetResult().otherPatientAllowed);
  EXPECT_EQ(registration->GetResult().ct.frameOfReferenceUID, "1.2.3");
  EXPECT_EQ(registration->GetResult().views[0].identity.frameOfReferenceUID, "1.2.3.4");
  const std::string json = registration->GetResultAsJSON();
  EXPECT_NE(json.find("\"frame_of_reference_uid\": \"1.2.3.4\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"other_patient_allowed\": true"), std::string::npos) << json;
  // The same patient passes without the setting.
  view.identity.patientID = "P-001";
  registration->RemoveAllViews();
  registration->AddView(view);
  settings.allowOtherPatient = false;
  registration->SetSettings(settings);
  EXPECT_EQ(Refusal([&] { registration->Update(); }), "");
  EXPECT_FALSE(registration->GetResult().otherPatientAllowed);
}

// An isocenter outside the CT is refused where the CT is known: the slab's fit, the ray caster, the registration.
TEST(HostileFiles, AnIsocenterOutsideTheCTIsRefused)
{
  const Case & c = TheCase();
  auto         corners = itk::ProjectionGeometry::ImageCorners(c.ct);
  // 340 mm beyond the CT's last voxel face along x, at the centre of the others.
  itk::ProjectionGeometry::PointType iso = itk::CTVolumeReader::Center(c.ct);
  iso[0] = corners[7][0] + 340.0;
  const auto far = itk::ProjectionGeometry::FromConventional(
    1000, 1500, 0, iso, c.geometry->GetDetectorSize(), c.geometry->GetDetectorSpacing());
  const std::string m = Refusal([&] { far->VerifyIsocenterInside(c.ct, "ct.mha"); });
  EXPECT_NE(m.find(") lies 340 mm outside ct.mha"), std::string::npos) << m;
  EXPECT_EQ(Refusal([&] { c.geometry->VerifyIsocenterInside(c.ct); }), "");
  auto slab = itk::LightSlabGeometry::New();
  EXPECT_NE(Refusal([&] {
              slab->Fit(*far, c.ct, { { 5, 5, 5, 5, 5, 5 } }, 4, 4, 8, 8);
            }).find("mm outside the CT"),
            std::string::npos);
  auto drr = itk::RayCastDRRImageFilter<CTType>::New();
  drr->SetInput(c.ct);
  drr->SetGeometry(far);
  EXPECT_NE(Refusal([&] { drr->Update(); }).find("mm outside the CT"), std::string::npos);
  auto                              registration = itk::RadiographRegistration::New();
  itk::RadiographRegistration::View view;
  auto                              image = itk::Image<float, 2>::New();
  far->SetDetectorGridOf(image.GetPointer());
  image->SetBufferedRegion(image->GetLargestPossibleRegion());
  image->Allocate(true);
  view.radiograph = image;
  view.geometry = far;
  registration->AddView(view);
  registration->SetCT(c.ct);
  registration->SetCTName("ct.mha");
  const std::string r = Refusal([&] { registration->Update(); });
  EXPECT_NE(r.find("mm outside ct.mha"), std::string::npos) << r;
}

// The status of an answer from its curvature and similarities: a weak axis is named, translations and rotations
// each against their own kind; an answer at the range's limit stays so, the weak reasons added.
TEST(HostileFiles, WeakAxesAndSimilaritiesAreNamed)
{
  itk::RegistrationResult r;
  r.views.resize(2);
  r.views[0].similarity = 1.5;
  r.views[1].similarity = 1.5;
  r.views[1].name = "lateral.dcm";
  r.curvature = { { 0.2, 0.001, 0.1, 0.06, 0.2, 0.08 } }; // the AP view alone: ty 0.005 of tx
  r.AssessRange();
  r.AssessConstraint({ 1.0, 1.0 });
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::Weak);
  ASSERT_EQ(r.statusReasons.size(), 1u);
  EXPECT_EQ(r.statusReasons[0].rfind("ty is weakly constrained", 0), 0u) << r.statusReasons[0];
  // Rotations are compared among themselves: rx at 0.3 of ry is not weak, though 0.06 < 0.05 x 0.2 x 10.
  r.curvature = { { 0.2, 0.15, 0.1, 0.06, 0.2, 0.08 } };
  r.AssessRange();
  r.AssessConstraint({ 1.0, 1.0 });
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::Ok);
  EXPECT_TRUE(r.statusReasons.empty());
  r.views[1].similarity = 0.4;
  r.AssessRange();
  r.AssessConstraint({ 1.0, 1.0 });
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::Weak);
  ASSERT_EQ(r.statusReasons.size(), 1u);
  EXPECT_EQ(r.statusReasons[0].rfind("lateral.dcm: the similarity at the answer, 0.4, is below", 0), 0u)
    << r.statusReasons[0];
  // NaN: a measure without a level; a NaN curvature is weak (a cost that says nothing).
  r.AssessRange();
  r.AssessConstraint({ std::nan(""), std::nan("") });
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::Ok);
  r.pose[2] = 5.0; // at the +/-5 range's bound
  r.curvature[1] = std::nan("");
  r.AssessRange();
  r.AssessConstraint({ 1.0, 1.0 });
  EXPECT_EQ(r.status, itk::RegistrationResult::Status::AtRangeLimit);
  ASSERT_EQ(r.statusReasons.size(), 3u); // tz at the limit, ty weak, view 2's similarity
  EXPECT_EQ(r.statusReasons[0].rfind("tz = 5", 0), 0u) << r.statusReasons[0];
}

// A radiograph stored bone-dark (its line integrals negated) is found against the DRR at the initial pose,
// registered inverted and said so; one whose polarity is not clear (a correlation of -0.2) is refused.
TEST(HostileFiles, ABoneDarkRadiographIsInvertedAndAnUnclearOneRefused)
{
  const Case & c = TheCase();
  auto         drr = itk::RayCastDRRImageFilter<CTType>::New();
  drr->SetInput(c.ct);
  drr->SetGeometry(c.geometry);
  drr->SetPose({ { 1, -1, 1, 1, 0, -1 } });
  drr->SetConvertHUToAttenuation(true);
  drr->Update();
  const auto *      truth = drr->GetOutput();
  const std::size_t n = truth->GetBufferedRegion().GetNumberOfPixels();
  auto              make = [&](const std::function<float(float, std::size_t)> & value) {
    auto image = itk::Image<float, 2>::New();
    image->CopyInformation(truth);
    image->SetRegions(truth->GetLargestPossibleRegion());
    image->Allocate();
    for (std::size_t k = 0; k < n; ++k)
    {
      image->GetBufferPointer()[k] = value(truth->GetBufferPointer()[k], k);
    }
    return image;
  };
  auto registration = itk::RadiographRegistration::New();
  auto settings = registration->GetSettings();
  settings.similarity = "cc";
  registration->SetSettings(settings);
  itk::RadiographRegistration::View view;
  view.geometry = c.geometry;
  view.slab = c.slab;
  view.name = "dark.mha";
  view.radiograph = make([](float v, std::size_t) { return 10.0f - v; });
  registration->AddView(view);
  ASSERT_EQ(Refusal([&] { registration->Update(); }), "");
  const auto & result = registration->GetResult();
  EXPECT_TRUE(result.views[0].inverted);
  EXPECT_LT(result.views[0].startCorrelation, -0.5);
  EXPECT_GT(result.views[0].similarity, 0.9) << "CC of the inverted radiograph with the DRR at the answer";
  EXPECT_NE(registration->GetResultAsJSON().find("\"inverted\": true"), std::string::npos);
  // As stored, the same radiograph is not inverted.
  registration->RemoveAllViews();
  view.radiograph = truth;
  registration->AddView(view);
  ASSERT_EQ(Refusal([&] { registration->Update(); }), "");
  EXPECT_FALSE(registration->GetResult().views[0].inverted);
  EXPECT_GT(registration->GetResult().views[0].startCorrelation, 0.5);
  // Noise less a fifth of the standardised DRR: a correlation about -0.2, neither clearly inverted nor not.
  double mean = 0, squares = 0;
  for (std::size_t k = 0; k < n; ++k)
  {
    mean += truth->GetBufferPointer()[k];
    squares += double(truth->GetBufferPointer()[k]) * truth->GetBufferPointer()[k];
  }
  mean /= n;
  const double                    sd = std::sqrt(squares / n - mean * mean);
  std::mt19937                    random(7);
  std::normal_distribution<float> noise;
  registration->RemoveAllViews();
  view.radiograph = make([&](float v, std::size_t) { return noise(random) - 0.2f * float((v - mean) / sd); });
  registration->AddView(view);
  const std::string m = Refusal([&] { registration->Update(); });
  EXPECT_NE(m.find("dark.mha: its correlation with the DRR at the initial pose is -0."), std::string::npos) << m;
  EXPECT_NE(m.find("is not clear"), std::string::npos) << m;
}
