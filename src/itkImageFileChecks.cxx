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
#include "itkImageIOFactory.h"
#include "itkLightFieldDRRCommon.h"

#include <itksys/SystemTools.hxx>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>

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
} // namespace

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
  if (!IsReadable(path))
  {
    lfdrrExceptionMacro(path << ": cannot read (" << std::strerror(errno) << ")");
  }
  if (itksys::SystemTools::FileLength(path) == 0)
  {
    lfdrrExceptionMacro(path << ": the file is empty");
  }
}

ImageIOBase::Pointer
ImageFileChecks::CreateReadImageIO(const std::string & path)
{
  auto io = ImageIOFactory::CreateImageIO(path.c_str(), ImageIOFactory::IOFileModeEnum::ReadMode);
  if (!io)
  {
    lfdrrExceptionMacro(path << ": not an image in a format ITK reads");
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
