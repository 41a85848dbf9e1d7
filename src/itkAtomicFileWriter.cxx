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
#include "itkAtomicFileWriter.h"
#include "itkRTImageFile.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRescaleIntensityImageFilter.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#if defined(_WIN32)
#  include <process.h>
#else
#  include <fcntl.h>
#  include <unistd.h>
#endif

namespace itk
{
namespace
{
// The temporary being written, removed by the signal handler; fixed storage, as a handler may not allocate.
char g_TemporaryPath[4096] = { 0 };
char g_Message[256] = "interrupted; no partial file left\n";
// Where the handler writes: stderr, or its saved copy while the writers' own prints are silenced.
volatile std::sig_atomic_t g_MessageFd = 2;

extern "C" void
RemoveTemporaryAndExit(int signal)
{
#if !defined(_WIN32)
  if (g_TemporaryPath[0] != '\0')
  {
    ::unlink(g_TemporaryPath);
  }
  const ssize_t ignored = ::write(g_MessageFd, g_Message, std::strlen(g_Message));
  (void)ignored;
  ::_exit(128 + signal);
#else
  std::remove(g_TemporaryPath);
  std::_Exit(128 + signal);
#endif
}

long
ProcessId()
{
#if defined(_WIN32)
  return ::_getpid();
#else
  return static_cast<long>(::getpid());
#endif
}

// Silences stderr (ITK's writers print their own lines on a failed write) until restored.
class SilencedStandardError
{
public:
  SilencedStandardError()
  {
    std::cerr.flush();
    std::fflush(stderr);
#if !defined(_WIN32)
    m_Saved = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (m_Saved >= 0 && null >= 0)
    {
      g_MessageFd = m_Saved;
      ::dup2(null, 2);
    }
    if (null >= 0)
    {
      ::close(null);
    }
#endif
  }
  ~SilencedStandardError()
  {
    std::cerr.flush();
    std::fflush(stderr);
#if !defined(_WIN32)
    if (m_Saved >= 0)
    {
      ::dup2(m_Saved, 2);
      g_MessageFd = 2;
      ::close(m_Saved);
    }
#endif
  }

private:
  int m_Saved{ -1 };
};

// Reads the temporary back and compares it with what was to be written.
template <typename TImage>
void
CheckWritten(const TImage * image, const std::string & temporary, const std::string & path)
{
  bool                     complete = true;
  typename TImage::Pointer back;
  try
  {
    const auto io = ImageFileChecks::CreateReadImageIO(temporary);
    ImageFileChecks::CheckMetaImageComplete(temporary, io);
    back = ReadImage<TImage>(temporary);
  }
  catch (const ExceptionObject &)
  {
    complete = false;
  }
  const auto n = image->GetBufferedRegion().GetNumberOfPixels();
  if (!complete || back->GetLargestPossibleRegion().GetSize() != image->GetLargestPossibleRegion().GetSize() ||
      !std::equal(image->GetBufferPointer(), image->GetBufferPointer() + n, back->GetBufferPointer()))
  {
    lfdrrExceptionMacro(path << ": cannot write (the file came out incomplete: disk full or too large?)");
  }
}
} // namespace

void
AtomicFileWriter::InstallSignalHandlers(const std::string & program)
{
  const std::string message = program + ": interrupted; no partial file left\n";
  std::snprintf(g_Message, sizeof(g_Message), "%s", message.c_str());
  std::signal(SIGINT, RemoveTemporaryAndExit);
  std::signal(SIGTERM, RemoveTemporaryAndExit);
#if defined(SIGXFSZ)
  std::signal(SIGXFSZ, SIG_IGN);
#endif
}

void
AtomicFileWriter::Write(const std::string & path, const WriteFunction & write)
{
  const auto        slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::string ext = ImageFileChecks::Extension(name);
  const std::string stem = name.substr(0, name.size() - ext.size());
  const std::string temporary = folder + "." + stem + ".tmp" + std::to_string(ProcessId()) + ext;
  if (temporary.size() >= sizeof(g_TemporaryPath))
  {
    lfdrrExceptionMacro(path << ": the path is too long");
  }
  std::strcpy(g_TemporaryPath, temporary.c_str());
  auto previousInt = std::signal(SIGINT, RemoveTemporaryAndExit);
  auto previousTerm = std::signal(SIGTERM, RemoveTemporaryAndExit);
  auto restore = [&]() {
    std::signal(SIGINT, previousInt);
    std::signal(SIGTERM, previousTerm);
    g_TemporaryPath[0] = '\0';
  };
  try
  {
    {
      SilencedStandardError silenced;
      write(temporary);
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0)
    {
      lfdrrExceptionMacro(path << ": cannot write (" << std::strerror(errno) << ")");
    }
  }
  catch (const ExceptionObject & e)
  {
    std::remove(temporary.c_str());
    restore();
    RethrowNamingFile(e, path, "cannot write");
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    restore();
    throw;
  }
  restore();
}

void
AtomicFileWriter::WriteText(const std::string & path, const std::string & text)
{
  Write(path, [&](const std::string & temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (out.fail())
    {
      lfdrrExceptionMacro(path << ": cannot write");
    }
  });
}

void
AtomicFileWriter::WriteDRR(const Image<float, 2> * image, const std::string & path)
{
  using DRRType = Image<float, 2>;
  const std::string ext = ImageFileChecks::Extension(path);
  Write(path, [&](const std::string & temporary) {
    if (ext == ".png" || ext == ".tif" || ext == ".tiff")
    {
      auto rescale = [&](auto pixel) {
        using PixelType = decltype(pixel);
        using ViewType = Image<PixelType, 2>;
        auto filter = RescaleIntensityImageFilter<DRRType, ViewType>::New();
        filter->SetInput(image);
        filter->SetOutputMinimum(0);
        filter->SetOutputMaximum(std::numeric_limits<PixelType>::max());
        filter->Update();
        WriteImage(filter->GetOutput(), temporary);
        CheckWritten(filter->GetOutput(), temporary, path);
      };
      if (ext == ".png")
      {
        rescale(static_cast<unsigned char>(0));
      }
      else
      {
        rescale(static_cast<unsigned short>(0));
      }
    }
    else
    {
      WriteImage(image, temporary, ext == ".nii.gz");
      CheckWritten(image, temporary, path);
    }
  });
}

void
AtomicFileWriter::WriteDRR(const Image<float, 2> * image, const std::string & path, const ProjectionGeometry & geometry,
                           const std::string & ctPath)
{
  if (ImageFileChecks::Extension(path) != ".dcm")
  {
    WriteDRR(image, path);
    return;
  }
  const RTImageFile::Identity identity = ctPath.empty() ? RTImageFile::Identity{} : RTImageFile::ReadIdentity(ctPath);
  RTImageFile::Express(geometry); // refused before any file is made
  Write(path, [&](const std::string & temporary) { RTImageFile::Write(image, geometry, temporary, identity); });
}

void
AtomicFileWriter::WriteVolume(const Image<short, 3> * image, const std::string & path)
{
  Write(path, [&](const std::string & temporary) {
    WriteImage(image, temporary, true);
    CheckWritten(image, temporary, path);
  });
}

void
AtomicFileWriter::WriteVolume(const Image<float, 3> * image, const std::string & path)
{
  const bool compress = path.size() >= 7 && path.compare(path.size() - 7, 7, ".nii.gz") == 0;
  Write(path, [&](const std::string & temporary) {
    WriteImage(image, temporary, compress);
    CheckWritten(image, temporary, path);
  });
}
} // namespace itk
