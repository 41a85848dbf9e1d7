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
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#if defined(_WIN32)
#  include <process.h>
#else
#  include <unistd.h>
#endif

namespace itk
{
namespace
{
// The temporaries being written, in fixed storage that a host's signal handler may read: a slot is free (0),
// being filled (1) or holds a temporary's path (2).
constexpr unsigned int MaximumTemporaries = 64;
struct TemporarySlot
{
  std::atomic<int> state{ 0 };
  char             path[4096];
};
TemporarySlot g_Temporaries[MaximumTemporaries];
static_assert(std::atomic<int>::is_always_lock_free, "RemoveTemporaries() must be async-signal-safe");

AtomicFileWriter::WriteGuard &
Guard()
{
  static AtomicFileWriter::WriteGuard guard;
  return guard;
}

// Holds the temporary's path in a slot while it is written (none when all are taken: the write goes on, only a
// signal handler would not find it).
class RegisteredTemporary
{
public:
  explicit RegisteredTemporary(const std::string & path)
  {
    for (unsigned int k = 0; k < MaximumTemporaries && path.size() < sizeof(TemporarySlot::path); ++k)
    {
      int free = 0;
      if (g_Temporaries[k].state.compare_exchange_strong(free, 1, std::memory_order_acquire))
      {
        std::memcpy(g_Temporaries[k].path, path.c_str(), path.size() + 1);
        g_Temporaries[k].state.store(2, std::memory_order_release);
        m_Slot = static_cast<int>(k);
        return;
      }
    }
  }
  ~RegisteredTemporary()
  {
    if (m_Slot >= 0)
    {
      g_Temporaries[m_Slot].state.store(0, std::memory_order_release);
    }
  }
  RegisteredTemporary(const RegisteredTemporary &) = delete;
  RegisteredTemporary &
  operator=(const RegisteredTemporary &) = delete;

private:
  int m_Slot{ -1 };
};

// The transaction that lives on this thread, if any.
thread_local AtomicFileWriter::Transaction * t_Transaction = nullptr;

long
ProcessId()
{
#if defined(_WIN32)
  return ::_getpid();
#else
  return static_cast<long>(::getpid());
#endif
}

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

struct AtomicFileWriter::Transaction::Pending
{
  std::string                          temporary;
  std::string                          target;
  std::unique_ptr<RegisteredTemporary> registered;
};

void
AtomicFileWriter::SetWriteGuard(WriteGuard guard)
{
  Guard() = std::move(guard);
}

void
AtomicFileWriter::RemoveTemporaries() noexcept
{
  for (auto & slot : g_Temporaries)
  {
    if (slot.state.load(std::memory_order_acquire) == 2)
    {
#if defined(_WIN32)
      std::remove(slot.path);
#else
      ::unlink(slot.path);
#endif
    }
  }
}

unsigned int
AtomicFileWriter::GetNumberOfTemporaries() noexcept
{
  unsigned int n = 0;
  for (const auto & slot : g_Temporaries)
  {
    n += slot.state.load(std::memory_order_acquire) == 2;
  }
  return n;
}

const std::vector<std::string> &
AtomicFileWriter::DRRExtensions(bool withGeometry)
{
  static const std::vector<std::string> images = { ".mha", ".nrrd", ".nii", ".nii.gz", ".png", ".tif", ".tiff" };
  static const std::vector<std::string> dicom = { ".mha", ".nrrd", ".nii", ".nii.gz", ".png", ".tif", ".tiff", ".dcm" };
  return withGeometry ? dicom : images;
}

const std::vector<std::string> &
AtomicFileWriter::VolumeExtensions()
{
  static const std::vector<std::string> volumes = { ".mha", ".nrrd", ".nii", ".nii.gz" };
  return volumes;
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
  auto              registered = std::make_unique<RegisteredTemporary>(temporary);
  try
  {
    const std::function<void()> call = [&]() { write(temporary); };
    const WriteGuard &          guard = Guard();
    if (guard)
    {
      guard(call);
    }
    else
    {
      call();
    }
    if (t_Transaction)
    {
      // Renamed at the transaction's commit, with the command's other outputs.
      t_Transaction->Keep(
        std::make_unique<Transaction::Pending>(Transaction::Pending{ temporary, path, std::move(registered) }));
      return;
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0)
    {
      lfdrrExceptionMacro(path << ": cannot write (" << std::strerror(errno) << ")");
    }
  }
  catch (const ProcessAborted &)
  {
    std::remove(temporary.c_str());
    throw; // a stop the host asked for, not a failure of the file
  }
  catch (const ExceptionObject & e)
  {
    std::remove(temporary.c_str());
    RethrowNamingFile(e, path, "cannot write");
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    throw;
  }
}

AtomicFileWriter::Transaction::Transaction()
  : m_Outer(t_Transaction)
  , m_Joined(t_Transaction != nullptr)
{
  if (!m_Joined)
  {
    t_Transaction = this;
  }
}

AtomicFileWriter::Transaction::~Transaction()
{
  if (!m_Joined)
  {
    this->Discard();
    t_Transaction = m_Outer;
  }
}

bool
AtomicFileWriter::Transaction::IsActive()
{
  return t_Transaction != nullptr;
}

void
AtomicFileWriter::Transaction::Keep(std::unique_ptr<Pending> pending)
{
  for (auto & p : m_Pending)
  {
    if (p->target == pending->target)
    {
      // The same temporary name, written over: the slot already held keeps it.
      return;
    }
  }
  m_Pending.push_back(std::move(pending));
}

void
AtomicFileWriter::Transaction::Discard() noexcept
{
  for (auto & p : m_Pending)
  {
    std::remove(p->temporary.c_str());
  }
  m_Pending.clear();
}

std::vector<std::string>
AtomicFileWriter::Transaction::GetPendingFiles() const
{
  std::vector<std::string> files;
  for (const auto & p : m_Pending)
  {
    files.push_back(p->target);
  }
  return files;
}

void
AtomicFileWriter::Transaction::Commit()
{
  if (m_Joined)
  {
    return;
  }
  while (!m_Pending.empty())
  {
    const Pending & p = *m_Pending.front();
    if (std::rename(p.temporary.c_str(), p.target.c_str()) != 0)
    {
      const std::string target = p.target, reason = std::strerror(errno);
      this->Discard();
      lfdrrExceptionMacro(target << ": cannot write (" << reason << ")");
    }
    m_Pending.erase(m_Pending.begin());
  }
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
