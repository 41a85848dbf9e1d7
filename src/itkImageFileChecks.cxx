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
#include "itkImageFileChecks.h"
#include "itkDICOMFileCheck.h"
#include "itkImageIOFactory.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRTImageFile.h"

#include <itksys/SystemTools.hxx>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace itk
{
namespace
{
using itk::TrimWhitespace;

bool
IsReadable(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  return static_cast<bool>(in);
}

// What a file that is not a regular file is, for the message; empty for a regular file.
const char *
KindOfFile(mode_t mode)
{
  if (S_ISREG(mode))
  {
    return "";
  }
  if (S_ISDIR(mode))
  {
    return "a folder";
  }
  if (S_ISFIFO(mode))
  {
    return "a FIFO";
  }
  if (S_ISCHR(mode))
  {
    return "a character device";
  }
  if (S_ISBLK(mode))
  {
    return "a block device";
  }
  if (S_ISSOCK(mode))
  {
    return "a socket";
  }
  return "not a file";
}

std::string
Mebibytes(std::size_t bytes)
{
  return bytes >= (std::size_t{ 1 } << 20) ? std::to_string(bytes >> 20) + " MiB"
                                           : std::to_string(bytes >> 10) + " KiB";
}
} // namespace

void
ImageFileChecks::CheckRegularFile(const std::string & path, const std::string & what)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    if (errno == ENOENT || errno == ENOTDIR)
    {
      lfdrrExceptionMacro(path << ": no such " << what);
    }
    lfdrrExceptionMacro(path << ": cannot read (" << std::strerror(errno) << ")");
  }
  const char * kind = KindOfFile(st.st_mode);
  if (*kind)
  {
    lfdrrExceptionMacro(path << ": not a regular file (" << kind << ")");
  }
}

void
ImageFileChecks::CheckFolderEntries(const std::string & path)
{
  DIR * folder = ::opendir(path.c_str());
  if (!folder)
  {
    return; // the reader says what is wrong with the folder itself
  }
  std::string bad;
  std::string kind;
  while (const dirent * entry = ::readdir(folder))
  {
    const std::string name = entry->d_name;
    if (name == "." || name == "..")
    {
      continue;
    }
    const std::string full = path + (path.empty() || path.back() == '/' ? "" : "/") + name;
    struct stat       st;
    if (::stat(full.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode))
    {
      bad = full;
      kind = KindOfFile(st.st_mode);
      break;
    }
  }
  ::closedir(folder);
  if (!bad.empty())
  {
    lfdrrExceptionMacro(bad << ": not a regular file (" << kind << ") in the folder " << path);
  }
}

std::string
ImageFileChecks::ReadHead(const std::string & path, std::size_t most)
{
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
  {
    lfdrrExceptionMacro(path << ": cannot read (" << std::strerror(errno) << ")");
  }
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
  {
    ::close(fd);
    lfdrrExceptionMacro(path << ": not a regular file");
  }
  std::string head(std::min<std::size_t>(most, static_cast<std::size_t>(st.st_size) + 1), '\0');
  std::size_t got = 0;
  while (got < most)
  {
    if (got == head.size())
    {
      head.resize(std::min(most, std::max<std::size_t>(2 * got, 4096))); // the file grew since fstat
    }
    const ssize_t r = ::read(fd, &head[got], head.size() - got);
    if (r < 0 && errno == EINTR)
    {
      continue;
    }
    if (r < 0)
    {
      const int error = errno;
      ::close(fd);
      lfdrrExceptionMacro(path << ": cannot read (" << std::strerror(error) << ")");
    }
    if (r == 0)
    {
      break;
    }
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  head.resize(got);
  return head;
}

std::string
ImageFileChecks::ReadTextFile(const std::string & path, const std::string & what, std::size_t maximumBytes)
{
  CheckRegularFile(path, what);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && static_cast<unsigned long long>(st.st_size) > maximumBytes)
  {
    lfdrrExceptionMacro(path << ": the " << what << " is larger than " << Mebibytes(maximumBytes) << " (" << st.st_size
                             << " bytes)");
  }
  // Reading stops one byte beyond the bound: a file that grows while it is read cannot exhaust memory.
  std::string text = ReadHead(path, maximumBytes + 1);
  if (text.size() > maximumBytes)
  {
    lfdrrExceptionMacro(path << ": the " << what << " is larger than " << Mebibytes(maximumBytes)
                             << " (it grew while it was read)");
  }
  return text;
}

std::string
ImageFileChecks::Excerpt(const std::string & text, std::size_t maximumCharacters)
{
  std::string out;
  std::size_t characters = 0;
  for (std::size_t k = 0; k < text.size(); ++k)
  {
    const auto c = static_cast<unsigned char>(text[k]);
    const bool continuation = (c & 0xC0) == 0x80;
    if (!continuation)
    {
      if (characters == maximumCharacters)
      {
        return out + "\u2026";
      }
      ++characters;
    }
    out += c < 0x20 || c == 0x7F ? '?' : static_cast<char>(c);
  }
  return out;
}

std::string
ImageFileChecks::Extension(const std::string & path)
{
  std::string lower = itksys::SystemTools::GetFilenameName(path);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower.size() > 7 && lower.compare(lower.size() - 7, 7, ".nii.gz") == 0)
  {
    return ".nii.gz";
  }
  const auto dot = lower.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? std::string() : lower.substr(dot);
}

void
ImageFileChecks::CheckReadableFile(const std::string & path, const std::string & what)
{
  // PathExists (stat), not FileExists (access, which fails for an unreadable file too).
  if (!itksys::SystemTools::PathExists(path) || itksys::SystemTools::FileIsDirectory(path))
  {
    lfdrrExceptionMacro(path << ": no such " << what);
  }
  CheckRegularFile(path, what); // before the open below: a FIFO with no writer would block it
  if (!IsReadable(path))
  {
    lfdrrExceptionMacro(path << ": cannot read (" << std::strerror(errno) << ")");
  }
  if (itksys::SystemTools::FileLength(path) == 0)
  {
    lfdrrExceptionMacro(path << ": the file is empty");
  }
}

namespace
{
// Whether the file begins as a DICOM data set without the Part-10 header does (an old ACR-NEMA file): its first
// element of group 0008 or 0002, little endian.
bool
StartsLikeADataSet(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  unsigned char head[2] = { 0, 0 };
  return in.read(reinterpret_cast<char *>(head), 2) && head[1] == 0 && (head[0] == 0x08 || head[0] == 0x02);
}

// libpng ends the process (abort()) on a damaged chunk, where ITK 5.2's PNGImageIO set no point to return to: a PNG
// file's chunks are checked before ITK reads it, as the PNG specification lays them out (the signature, then
// chunks of a 4-byte length, a type of four letters, the data and a CRC-32 of the type and data; IHDR first, of
// 13 bytes; IEND last).
void
CheckPNGChunks(const std::string & path)
{
  std::ifstream                    in(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto                             refuse = [&path](const std::string & why) {
    lfdrrExceptionMacro(path << ": not a valid PNG file (" << why << ")");
  };
  static const unsigned char signature[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
  if (bytes.size() < 8 || !std::equal(signature, signature + 8, bytes.begin()))
  {
    refuse("no PNG signature");
  }
  std::uint32_t table[256];
  for (std::uint32_t n = 0; n < 256; ++n)
  {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k)
    {
      c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    table[n] = c;
  }
  auto word = [&bytes](std::size_t at) {
    return (std::uint32_t{ bytes[at] } << 24) | (std::uint32_t{ bytes[at + 1] } << 16) |
           (std::uint32_t{ bytes[at + 2] } << 8) | std::uint32_t{ bytes[at + 3] };
  };
  std::size_t at = 8;
  for (bool first = true;; first = false)
  {
    if (bytes.size() - at < 12)
    {
      refuse("a chunk is cut short");
    }
    const std::uint32_t length = word(at);
    if (length > 0x7fffffffu || bytes.size() - at - 12 < length)
    {
      refuse("a chunk runs past the end of the file");
    }
    std::string type;
    for (std::size_t k = 0; k < 4; ++k)
    {
      const unsigned char c = bytes[at + 4 + k];
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z')))
      {
        refuse("a chunk's type is not four letters");
      }
      type += static_cast<char>(c);
    }
    if (first && (type != "IHDR" || length != 13))
    {
      refuse("the first chunk is not a 13-byte IHDR");
    }
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t k = at + 4; k < at + 8 + length; ++k)
    {
      crc = table[(crc ^ bytes[k]) & 0xffu] ^ (crc >> 8);
    }
    if ((crc ^ 0xffffffffu) != word(at + 8 + length))
    {
      refuse("the CRC of its " + type + " chunk does not match");
    }
    if (type == "IEND")
    {
      return;
    }
    at += 12 + length;
  }
}
} // namespace

ImageIOBase::Pointer
ImageFileChecks::CreateReadImageIO(const std::string & path)
{
  // GDCM parses a file to say whether it can read it, and asserts (ending the process) on a damaged one: a
  // Part-10 file is checked before GDCM sees it, and any other file is offered to every image IO but GDCM's (the
  // module reads DICOM only as Part-10 files).
  ImageIOBase::Pointer io;
  if (RTImageFile::IsDICOM(path))
  {
    DICOMFileCheck::Check(path);
    io = ImageIOFactory::CreateImageIO(path.c_str(), ImageIOFactory::IOFileModeEnum::ReadMode);
  }
  else
  {
    for (auto & candidate : ObjectFactoryBase::CreateAllInstance("itkImageIOBase"))
    {
      auto * imageIO = dynamic_cast<ImageIOBase *>(candidate.GetPointer());
      if (imageIO && std::string(imageIO->GetNameOfClass()) != "GDCMImageIO" && imageIO->CanReadFile(path.c_str()))
      {
        io = imageIO;
        break;
      }
    }
  }
  if (!io)
  {
    const std::string ext = Extension(path);
    if (ext.empty() || ext == ".dcm" || ext == ".dicom" || ext == ".ima" || StartsLikeADataSet(path))
    {
      DICOMFileCheck::Check(path); // says what a DICOM file without the Part-10 header lacks
    }
    lfdrrExceptionMacro(path << ": not an image in a format ITK reads");
  }
  if (std::string(io->GetNameOfClass()) == "PNGImageIO")
  {
    CheckPNGChunks(path);
  }
  io->SetFileName(path);
  io->ReadImageInformation();
  return io;
}

void
ImageFileChecks::CheckMetaImageComplete(const std::string & path, const ImageIOBase * io)
{
  const std::string ext = Extension(path);
  if (ext != ".mha" && ext != ".mhd")
  {
    return;
  }
  std::ifstream in(path, std::ios::binary);
  std::string   header(65536, '\0');
  in.read(&header[0], static_cast<std::streamsize>(header.size()));
  header.resize(static_cast<std::size_t>(in.gcount()));
  const auto key = header.find("ElementDataFile");
  const auto eol = key == std::string::npos ? std::string::npos : header.find('\n', key);
  if (eol == std::string::npos || std::regex_search(header.substr(0, key), std::regex("CompressedData *= *True")))
  {
    return;
  }
  const auto        eq = header.find('=', key);
  const std::string file = TrimWhitespace(header.substr(eq + 1, eol - eq - 1));
  std::string       data = path;
  std::uintmax_t    offset = 0;
  if (file == "LOCAL")
  {
    offset = eol + 1;
  }
  else if (file.find_first_of(" %") == std::string::npos && file != "LIST")
  {
    const auto slash = path.find_last_of('/');
    data = (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + file;
  }
  else
  {
    return;
  }
  const std::uintmax_t expected = io->GetImageSizeInBytes();
  if (!itksys::SystemTools::PathExists(data))
  {
    lfdrrExceptionMacro(path << ": its data file '" << data << "' is missing");
  }
  CheckRegularFile(data, "data file");
  const std::uintmax_t length = itksys::SystemTools::FileLength(data);
  if (length < offset + expected)
  {
    lfdrrExceptionMacro(path << ": the file is truncated (" << length - std::min<std::uintmax_t>(offset, length)
                             << " of " << expected << " bytes of voxel data)");
  }
}

void
ImageFileChecks::CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions)
{
  const std::string ext = Extension(path);
  if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end())
  {
    std::string list;
    for (const auto & e : extensions)
    {
      list += (list.empty() ? "" : ", ") + e;
    }
    lfdrrExceptionMacro("'" << path << "' must end in one of " << list);
  }
  const auto        slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (!itksys::SystemTools::FileIsDirectory(folder))
  {
    lfdrrExceptionMacro("the folder '" << folder << "' does not exist");
  }
  if (!itksys::SystemTools::TestFileAccess(folder, itksys::TEST_FILE_WRITE))
  {
    lfdrrExceptionMacro("the folder '" << folder << "' is not writable");
  }
}
} // namespace itk
