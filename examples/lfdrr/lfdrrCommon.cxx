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
#include "lfdrrCommon.h"

#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkLightSlabImageFilter.h"
#include "itkRescaleIntensityImageFilter.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>
#include <iostream>
#include <sstream>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace lfdrr {
namespace {
// The temporary file being written, removed by the signal handler if the run is interrupted.
char g_TemporaryPath[4096] = { 0 };
// Where the handler writes: stderr, or its saved copy while WriteAtomically silences the writers' own prints.
volatile std::sig_atomic_t g_MessageFd = 2;

extern "C" void
RemoveTemporaryAndExit(int signal)
{
  if (g_TemporaryPath[0] != '\0')
  {
    ::unlink(g_TemporaryPath);
  }
  const char message[] = "lfdrr: interrupted; no partial file left\n";
  ssize_t    ignored = ::write(g_MessageFd, message, sizeof(message) - 1);
  (void)ignored;
  ::_exit(128 + signal);
}

std::string
Trim(const std::string & s)
{
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

double
ParseNumber(const std::string & token, const std::string & option, const std::string & text)
{
  std::size_t used = 0;
  double      v = 0.0;
  try
  {
    v = std::stod(token, &used);
  }
  catch (const std::exception &)
  {
    used = 0;
  }
  if (used == 0 || used != token.size() || !std::isfinite(v))
  {
    throw Error(option + ": '" + text + "' is not a list of finite numbers");
  }
  return v;
}
// MetaImage's reader only prints a warning for a file cut short; refuse it before reading instead.
void
CheckMetaImageComplete(const std::string & path, const itk::ImageIOBase * io)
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
  const std::string file = Trim(header.substr(eq + 1, eol - eq - 1));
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
  struct stat          st;
  const std::uintmax_t expected = io->GetImageSizeInBytes();
  if (::stat(data.c_str(), &st) != 0)
  {
    throw Error(path + ": its data file '" + data + "' is missing");
  }
  if (static_cast<std::uintmax_t>(st.st_size) < offset + expected)
  {
    throw Error(path + ": the file is truncated (" +
                std::to_string(st.st_size - std::min<std::uintmax_t>(offset, st.st_size)) + " of " +
                std::to_string(expected) + " bytes of voxel data)");
  }
}
} // namespace

std::string
OneLine(const std::string & text)
{
  std::string best;
  std::size_t start = 0;
  while (start <= text.size())
  {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = Trim(text.substr(start, end - start));
    if (!line.empty())
    {
      best = line;
      break;
    }
    start = end + 1;
  }
  return best.empty() ? "unknown error" : best;
}

std::vector<double>
ParseNumbers(const std::string & text, std::size_t count, const std::string & option)
{
  std::vector<double> values;
  std::size_t         start = 0;
  for (;;)
  {
    const std::size_t comma = text.find(',', start);
    values.push_back(ParseNumber(Trim(text.substr(start, comma - start)), option, text));
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  if (values.size() != count)
  {
    throw Error(option + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                std::to_string(values.size()) + " in '" + text + "'");
  }
  return values;
}

PoseType
ParsePose(const std::string & text, const std::string & option)
{
  const auto v = ParseNumbers(text, 6, option);
  return { v[0], v[1], v[2], v[3], v[4], v[5] };
}

PoseType
ParseRange(const std::string & text, const std::string & option)
{
  const auto range = ParsePose(text, option);
  for (double e : range)
  {
    if (!(e > 0.0) || e > 90.0)
    {
      throw Error(option + ": each value must be above 0 and at most 90 (mm, degrees)");
    }
  }
  return range;
}

std::array<unsigned int, 2>
ParseSize(const std::string & text, const std::string & option, unsigned int maximum)
{
  const auto x = text.find_first_of("xX");
  auto       whole = [&](const std::string & token) {
    const std::string t = Trim(token);
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
    {
      throw Error(option + ": '" + text + "' is not a size NUxNV of whole numbers");
    }
    const unsigned long v = std::stoul(t);
    if (v < 1 || v > maximum)
    {
      throw Error(option + ": each side of '" + text + "' must be from 1 to " + std::to_string(maximum));
    }
    return static_cast<unsigned int>(v);
  };
  if (x == std::string::npos)
  {
    throw Error(option + ": '" + text + "' is not a size NUxNV of whole numbers");
  }
  return { whole(text.substr(0, x)), whole(text.substr(x + 1)) };
}

int
CheckThreads(int threads, const std::string & option)
{
  if (threads < 1 || threads > 1024)
  {
    throw Error(option + ": the thread count must be from 1 to 1024, not " + std::to_string(threads));
  }
  return threads;
}

CTImageType::Pointer
ReadCT(const std::string & path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    throw Error(path + ": no such file or folder");
  }
  CTImageType::Pointer image;
  try
  {
    if (S_ISDIR(st.st_mode))
    {
      auto names = itk::GDCMSeriesFileNames::New();
      names->SetDirectory(path);
      const auto & uids = names->GetSeriesUIDs();
      if (uids.empty())
      {
        throw Error(path + ": no DICOM series in this folder");
      }
      auto reader = itk::ImageSeriesReader<CTImageType>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(names->GetFileNames(uids.front()));
      reader->Update();
      image = reader->GetOutput();
    }
    else
    {
      if (::access(path.c_str(), R_OK) != 0)
      {
        throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
      }
      if (st.st_size == 0)
      {
        throw Error(path + ": the file is empty");
      }
      auto io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
      if (!io)
      {
        throw Error(path + ": not an image in a format ITK reads");
      }
      io->SetFileName(path);
      io->ReadImageInformation();
      if (io->GetNumberOfDimensions() != 3)
      {
        throw Error(path + ": a 3-D CT is needed, this image is " + std::to_string(io->GetNumberOfDimensions()) + "-D");
      }
      if (io->GetNumberOfComponents() != 1)
      {
        throw Error(path + ": unsupported pixel type (" + std::to_string(io->GetNumberOfComponents()) +
                    " components per voxel); a scalar CT is needed");
      }
      // ITK's reader would turn a negative spacing into a flipped axis and stop at a zero one with a long
      // message: refuse both from the header.
      for (unsigned int d = 0; d < 3; ++d)
      {
        if (!(io->GetSpacing(d) > 0.0) || !std::isfinite(io->GetSpacing(d)))
        {
          throw Error(path + ": the voxel spacing must be positive and finite");
        }
      }
      CheckMetaImageComplete(path, io);
      auto reader = itk::ImageFileReader<CTImageType>::New();
      reader->SetImageIO(io);
      reader->SetFileName(path);
      reader->Update();
      image = reader->GetOutput();
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(path + ": cannot read the CT: " + OneLine(e.GetDescription()));
  }

  CheckCT(image, path);
  return image;
}

void
CheckCT(const CTImageType * image, const std::string & name)
{
  const auto & size = image->GetLargestPossibleRegion().GetSize();
  if (size[0] == 0 || size[1] == 0 || size[2] == 0)
  {
    throw Error(name + ": the CT holds no voxels");
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (!(image->GetSpacing()[d] > 0.0) || !std::isfinite(image->GetSpacing()[d]))
    {
      throw Error(name + ": the voxel spacing must be positive and finite");
    }
    if (!std::isfinite(image->GetOrigin()[d]))
    {
      throw Error(name + ": the origin must be finite");
    }
  }
  CheckDirection(image->GetDirection(), name);
  const float * p = image->GetBufferPointer();
  const auto    n = image->GetBufferedRegion().GetNumberOfPixels();
  const auto    bad = std::count_if(p, p + n, [](float v) { return !std::isfinite(v); });
  if (bad > 0)
  {
    throw Error(name + ": " + std::to_string(bad) + " voxels are NaN or infinite");
  }
}

void
CheckDirection(const CTImageType::DirectionType & dir, const std::string & name)
{
  for (unsigned int a = 0; a < 3; ++a)
  {
    for (unsigned int b = 0; b < 3; ++b)
    {
      double dot = 0.0;
      for (unsigned int r = 0; r < 3; ++r)
      {
        dot += dir[r][a] * dir[r][b];
      }
      if (!(std::abs(dot - (a == b ? 1.0 : 0.0)) < 1e-4))
      {
        throw Error(name + ": the direction matrix is not orthonormal");
      }
    }
  }
}

std::array<itk::Point<double, 3>, 8>
Corners(const CTImageType * image)
{
  std::array<itk::Point<double, 3>, 8> corners;
  const auto &                         region = image->GetLargestPossibleRegion();
  for (int k = 0; k < 8; ++k)
  {
    itk::ContinuousIndex<double, 3> c;
    for (int d = 0; d < 3; ++d)
    {
      c[d] = region.GetIndex()[d] + ((k >> d) & 1 ? region.GetSize()[d] - 0.5 : -0.5);
    }
    image->TransformContinuousIndexToPhysicalPoint(c, corners[k]);
  }
  return corners;
}

void
CheckSourceOutsideCT(const CTImageType * ct, const itk::ProjectionGeometry & geometry)
{
  itk::ContinuousIndex<double, 3> index;
  ct->TransformPhysicalPointToContinuousIndex(geometry.GetSourcePoint(), index);
  const auto & region = ct->GetLargestPossibleRegion();
  bool         inside = true;
  for (unsigned int d = 0; d < 3; ++d)
  {
    inside = inside && index[d] >= region.GetIndex()[d] - 0.5 &&
             index[d] <= region.GetIndex()[d] + static_cast<double>(region.GetSize()[d]) - 0.5;
  }
  if (inside)
  {
    throw Error("the source lies inside the CT volume; move it outside the CT");
  }
}

itk::ProjectionGeometry::Pointer
ReadGeometry(const std::string & path)
{
  auto geometry = itk::ProjectionGeometry::New();
  try
  {
    geometry->ReadJSON(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(OneLine(e.GetDescription()));
  }
  return geometry;
}

itk::LightSlab::Pointer
ReadSlab(const std::string & path, const itk::ProjectionGeometry & geometry)
{
  itk::LightSlab::Pointer slab;
  try
  {
    slab = itk::LightSlab::Read(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(OneLine(e.GetDescription()));
  }
  CheckSlabForGeometry(*slab, path, geometry);
  return slab;
}

void
CheckSlabForGeometry(const itk::LightSlab &          slab,
                     const std::string &             slabName,
                     const itk::ProjectionGeometry & geometry)
{
  const auto & sg = *slab.GetGeometry();
  auto         normal = geometry.GetDetectorCenter() - geometry.GetSourcePoint();
  normal.Normalize();
  if ((sg.GetSource() - geometry.GetSourcePoint()).GetNorm() > 1e-6 || (sg.GetNormal() - normal).GetNorm() > 1e-9)
  {
    throw Error(slabName + ": the light slab was computed for another geometry (its source or beam axis differ)");
  }
}

void
CheckSlabFromCT(const itk::LightSlab & slab,
                const std::string &    slabPath,
                const CTImageType *    ct,
                const std::string &    ctPath)
{
  const std::string recorded = slab.GetGeometry()->GetCTFingerprint();
  if (recorded.empty())
  {
    return;
  }
  const std::string actual = itk::LightSlabImageFilter<CTImageType>::CTFingerprint(ct);
  if (recorded != actual)
  {
    const std::string recordedSize = recorded.substr(0, recorded.find(' '));
    const std::string actualSize = actual.substr(0, actual.find(' '));
    throw Error(slabPath + ": the light slab was computed from another CT (" +
                (recordedSize == actualSize ? "of the same size, other voxels" : recordedSize + " voxels") +
                "), not from " + ctPath + " (" + actualSize + ")");
  }
}

itk::LightSlab::Pointer
ComputeSlab(const CTImageType *                 ct,
            const itk::ProjectionGeometry &     geometry,
            const PoseType &                    range,
            const std::array<unsigned int, 4> & size,
            int                                 threads)
{
  CheckSourceOutsideCT(ct, geometry);
  auto slabGeometry = itk::LightSlabGeometry::New();
  try
  {
    slabGeometry->Fit(geometry, Corners(ct), range, size[0], size[1], size[2], size[3]);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(OneLine(e.GetDescription()));
  }
  auto filter = itk::LightSlabImageFilter<CTImageType>::New();
  filter->SetInput(ct);
  filter->SetSlabGeometry(slabGeometry);
  filter->SetNumberOfThreads(threads);
  ShowProgress(filter, "computing the light slab");
  TimedUpdates(filter, 1);
  return filter->GetSlab();
}

void
CheckPoseInRange(const PoseType & pose, const std::array<double, 6> & range, const std::string & option)
{
  static const char * names[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
  for (int k = 0; k < 6; ++k)
  {
    if (std::abs(pose[k]) > range[k] + 1e-9)
    {
      std::ostringstream os;
      os << option << ": " << names[k] << " = " << pose[k] << " lies outside the light slab's range +/-" << range[k];
      throw Error(os.str());
    }
  }
}

DRRImageType::Pointer
ReadRadiograph(const std::string & path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
  {
    throw Error(path + ": no such radiograph file");
  }
  if (::access(path.c_str(), R_OK) != 0)
  {
    throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  }
  if (st.st_size == 0)
  {
    throw Error(path + ": the file is empty");
  }
  try
  {
    auto io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io)
    {
      throw Error(path + ": not an image in a format ITK reads");
    }
    io->SetFileName(path);
    io->ReadImageInformation();
    const bool flat3D = io->GetNumberOfDimensions() == 3 && io->GetDimensions(2) == 1;
    if (io->GetNumberOfDimensions() != 2 && !flat3D)
    {
      throw Error(path + ": a radiograph must be 2-D, this image is " + std::to_string(io->GetNumberOfDimensions()) +
                  "-D");
    }
    if (io->GetNumberOfComponents() != 1)
    {
      throw Error(path + ": unsupported pixel type (" + std::to_string(io->GetNumberOfComponents()) +
                  " components per pixel); a grey-level radiograph is needed");
    }
    CheckMetaImageComplete(path, io);
    auto          image = itk::ReadImage<DRRImageType>(path);
    const float * p = image->GetBufferPointer();
    const auto    n = image->GetBufferedRegion().GetNumberOfPixels();
    if (std::any_of(p, p + n, [](float v) { return !std::isfinite(v); }))
    {
      throw Error(path + ": the radiograph holds NaN or infinite pixels");
    }
    return image;
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(path + ": cannot read the radiograph: " + OneLine(e.GetDescription()));
  }
}

std::string
Extension(const std::string & path)
{
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const auto        slash = lower.find_last_of('/');
  const std::string name = slash == std::string::npos ? lower : lower.substr(slash + 1);
  if (name.size() > 7 && name.compare(name.size() - 7, 7, ".nii.gz") == 0)
  {
    return ".nii.gz";
  }
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? std::string() : name.substr(dot);
}

void
CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions, const std::string & option)
{
  const std::string ext = Extension(path);
  if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end())
  {
    std::string list;
    for (const auto & e : extensions)
    {
      list += (list.empty() ? "" : ", ") + e;
    }
    throw Error(option + ": '" + path + "' must end in one of " + list);
  }
  const auto        slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct stat       st;
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    throw Error(option + ": the folder '" + folder + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0)
  {
    throw Error(option + ": the folder '" + folder + "' is not writable");
  }
}

void
InstallSignalHandlers()
{
  std::signal(SIGINT, RemoveTemporaryAndExit);
  std::signal(SIGTERM, RemoveTemporaryAndExit);
  std::signal(SIGXFSZ, SIG_IGN);
}

void
WriteAtomically(const std::string & path, const std::function<void(const std::string &)> & write)
{
  const auto        slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::string ext = Extension(name);
  const std::string stem = name.substr(0, name.size() - ext.size());
  // The temporary keeps the extension, so that ITK picks the same writer.
  const std::string temporary = folder + "." + stem + ".tmp" + std::to_string(::getpid()) + ext;
  if (temporary.size() >= sizeof(g_TemporaryPath))
  {
    throw Error(path + ": the path is too long");
  }
  std::strcpy(g_TemporaryPath, temporary.c_str());
  auto previousInt = std::signal(SIGINT, RemoveTemporaryAndExit);
  auto previousTerm = std::signal(SIGTERM, RemoveTemporaryAndExit);
  // ITK's writers (MetaIO, NIfTI, libtiff) print their own lines on a failed write; lfdrr reports one line.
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
  auto restore = [&]() {
    std::cerr.flush();
    std::fflush(stderr);
    if (saved >= 0)
    {
      ::dup2(saved, 2);
      g_MessageFd = 2;
      ::close(saved);
    }
    std::signal(SIGINT, previousInt);
    std::signal(SIGTERM, previousTerm);
    g_TemporaryPath[0] = '\0';
  };
  try
  {
    write(temporary);
    if (std::rename(temporary.c_str(), path.c_str()) != 0)
    {
      throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    ::unlink(temporary.c_str());
    restore();
    throw Error(path + ": cannot write: " + OneLine(e.GetDescription()));
  }
  catch (...)
  {
    ::unlink(temporary.c_str());
    restore();
    throw;
  }
  restore();
}

namespace {
// ITK's MetaImage, NIfTI and PNG writers print a failed write (a full disk, a file-size limit) and return as
// if all went well: the temporary is read back and compared before it may replace the target.
template <typename TImage>
void
CheckWritten(const TImage * image, const std::string & temporary, const std::string & path)
{
  const std::string        incomplete = path + ": cannot write (the file came out incomplete: disk full or too large?)";
  typename TImage::Pointer back;
  try
  {
    auto io = itk::ImageIOFactory::CreateImageIO(temporary.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io)
    {
      throw Error(incomplete);
    }
    io->SetFileName(temporary);
    io->ReadImageInformation();
    CheckMetaImageComplete(temporary, io);
    back = itk::ReadImage<TImage>(temporary);
  }
  catch (const itk::ExceptionObject &)
  {
    throw Error(incomplete);
  }
  catch (const Error &)
  {
    throw Error(incomplete);
  }
  const auto n = image->GetBufferedRegion().GetNumberOfPixels();
  if (back->GetLargestPossibleRegion().GetSize() != image->GetLargestPossibleRegion().GetSize() ||
      !std::equal(image->GetBufferPointer(), image->GetBufferPointer() + n, back->GetBufferPointer()))
  {
    throw Error(incomplete);
  }
}
} // namespace

void
WriteDRR(const DRRImageType * image, const std::string & path)
{
  const std::string ext = Extension(path);
  WriteAtomically(path, [&](const std::string & temporary) {
    if (ext == ".png" || ext == ".tif" || ext == ".tiff")
    {
      auto rescale = [&](auto pixel) {
        using PixelType = decltype(pixel);
        using ViewType = itk::Image<PixelType, 2>;
        auto filter = itk::RescaleIntensityImageFilter<DRRImageType, ViewType>::New();
        filter->SetInput(image);
        filter->SetOutputMinimum(0);
        filter->SetOutputMaximum(std::numeric_limits<PixelType>::max());
        filter->Update();
        itk::WriteImage(filter->GetOutput(), temporary);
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
      itk::WriteImage(image, temporary, ext == ".nii.gz");
      CheckWritten(image, temporary, path);
    }
  });
}

void
WriteVolume(const itk::Image<short, 3> * image, const std::string & path)
{
  WriteAtomically(path, [&](const std::string & temporary) {
    itk::WriteImage(image, temporary, true);
    CheckWritten(image, temporary, path);
  });
}

void
ShowProgress(itk::ProcessObject * filter, const std::string & label)
{
  if (!::isatty(2))
  {
    return;
  }
  filter->AddObserver(itk::ProgressEvent(), [filter, label](const itk::EventObject &) {
    const int percent = static_cast<int>(100.0f * filter->GetProgress());
    std::fprintf(stderr, "\r%s: %3d%%%s", label.c_str(), percent, percent >= 100 ? "\n" : "");
  });
}

std::vector<double>
TimedUpdates(itk::ProcessObject * filter, int repeat)
{
  std::vector<double> times;
  try
  {
    for (int k = 0; k < repeat; ++k)
    {
      filter->Modified();
      const auto start = std::chrono::steady_clock::now();
      filter->Update();
      times.push_back(MillisecondsSince(start));
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(OneLine(e.GetDescription()));
  }
  return times;
}

double
MillisecondsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double
Median(std::vector<double> values)
{
  if (values.empty())
  {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}
} // namespace lfdrr
