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
#include "itkLightSlabFileIO.h"
#include "itkAtomicFileWriter.h"
#include "itkByteSwapper.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include "itkImageFileChecks.h"
#include "itkMappedFile.h"
#include "itkImageFileReader.h"
#include "itkMetaDataObject.h"
#include "itkNrrdImageIO.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace itk
{
namespace
{
constexpr const char * GeometryKey = "LightSlabGeometry";
// The samples begin at a multiple of this in the files we write, so that a mapping of the file is a float array
// (aligned to a cache line).
constexpr std::size_t DataAlignment = 64;

// The NRRD header of a slab's samples (what NrrdImageIO writes for the 4-D float image, with our field), padded
// with a comment so that the raw samples after it begin at a multiple of DataAlignment.
std::string
Header(const LightSlab::DataType & data, const std::string & geometryJSON)
{
  std::ostringstream h;
  h << std::setprecision(17);
  const auto size = data.GetBufferedRegion().GetSize();
  h << "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n"
    << "type: float\ndimension: 4\nspace dimension: 4\nsizes: " << size[0] << " " << size[1] << " " << size[2] << " "
    << size[3] << "\nspace directions:";
  for (unsigned int c = 0; c < 4; ++c)
  {
    h << " (";
    for (unsigned int r = 0; r < 4; ++r)
    {
      h << (r ? "," : "") << data.GetDirection()[r][c] * data.GetSpacing()[c];
    }
    h << ")";
  }
  h << "\nkinds: domain domain domain domain\nendian: "
    << (ByteSwapper<float>::SystemIsLittleEndian() ? "little" : "big") << "\nencoding: raw\nspace origin: ("
    << data.GetOrigin()[0] << "," << data.GetOrigin()[1] << "," << data.GetOrigin()[2] << "," << data.GetOrigin()[3]
    << ")\n"
    << GeometryKey << ":=" << geometryJSON << "\n";
  std::string       header = h.str();
  const std::string comment = "# the samples begin at a multiple of 64 bytes, for memory mapping";
  std::size_t       length = header.size() + comment.size() + 2; // the comment's newline and the blank line
  header += comment + std::string((DataAlignment - length % DataAlignment) % DataAlignment, ' ') + "\n\n";
  return header;
}

// Whether every sample is finite: a vectorised scan on every thread, at the memory's speed.
bool
AllFinite(const float * p, SizeValueType n)
{
  constexpr long long block = 1 << 16;
  const long long     blocks = (static_cast<long long>(n) + block - 1) / block;
  int                 bad = 0;
#pragma omp parallel for reduction(| : bad) schedule(static)
  for (long long b = 0; b < blocks; ++b)
  {
    const float *   q = p + b * block;
    const long long m = std::min<long long>(block, static_cast<long long>(n) - b * block);
    int             local = 0;
    for (long long k = 0; k < m; ++k)
    {
      local |= !(std::fabs(q[k]) <= std::numeric_limits<float>::max());
    }
    bad |= local;
  }
  return bad == 0;
}


// `bytes` bytes at `offset` of a file, read into `out`.
void
ReadSamples(const std::string & fileName, unsigned long long offset, char * out, unsigned long long bytes)
{
  const int fd = ::open(fileName.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
  {
    lfdrrExceptionMacro(fileName << ": cannot read (" << std::strerror(errno) << ")");
  }
  for (unsigned long long done = 0; done < bytes;)
  {
    const ssize_t r = ::pread(fd,
                              out + done,
                              static_cast<std::size_t>(std::min<unsigned long long>(bytes - done, 1ULL << 24)),
                              static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR)
    {
      continue;
    }
    if (r <= 0)
    {
      const int error = r < 0 ? errno : 0;
      ::close(fd);
      lfdrrExceptionMacro(fileName << ": "
                                   << (r < 0 ? std::string("cannot read (") + std::strerror(error) + ")"
                                             : std::string("the light slab file is truncated")));
    }
    done += static_cast<unsigned long long>(r);
  }
  ::close(fd);
}

// The folder of a path, with its slash ("" for a bare name).
std::string
Folder(const std::string & path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// What a slab file's NRRD header says about where and how its samples are stored.
struct NrrdLayout
{
  bool               raw{ false };  // encoding raw
  bool               text{ false }; // encoding ascii, text or txt
  bool               bigEndian{ false };
  std::string        dataFile; // empty: the samples follow the header
  long long          lineSkip{ 0 };
  long long          byteSkip{ 0 };
  unsigned long long headerEnd{ std::string::npos }; // the byte after the blank line that ends the header
};

// The fields NRRD defines (format version 5, teem.sourceforge.net/nrrd/format.html) that ITK's NrrdImageIO reads
// into the 4-D image's grid or that describe the samples without changing where they are: accepted. The slab's
// own geometry is its LightSlabGeometry key/value.
bool
IsDescriptiveNrrdField(const std::string & field)
{
  static const char * const fields[] = { "dimension",
                                         "type",
                                         "sizes",
                                         "spacings",
                                         "thicknesses",
                                         "axis mins",
                                         "axismins",
                                         "axis maxs",
                                         "axismaxs",
                                         "centers",
                                         "centerings",
                                         "labels",
                                         "units",
                                         "kinds",
                                         "content",
                                         "min",
                                         "max",
                                         "old min",
                                         "oldmin",
                                         "old max",
                                         "oldmax",
                                         "sample units",
                                         "sampleunits",
                                         "number",
                                         "space",
                                         "space dimension",
                                         "space units",
                                         "space origin",
                                         "space directions",
                                         "measurement frame" };
  return std::find(std::begin(fields), std::end(fields), field) != std::end(fields);
}

// Parses the header of a slab file: each field NRRD defines is honoured (encoding raw, ascii or gzip; endian;
// line skip; byte skip; a single detached data file) or refused with a line that names it; a field NRRD does
// not define is refused; key/value pairs ("key:=value") and comments are kept or skipped.
NrrdLayout
ParseNrrdHeader(const std::string & head, const std::string & fileName, unsigned long long fileSize)
{
  NrrdLayout  layout;
  std::string encoding;
  std::string endian;
  bool        hasLineSkip = false;
  bool        hasByteSkip = false;
  std::size_t pos = head.find('\n');
  if (pos == std::string::npos)
  {
    lfdrrExceptionMacro(fileName + ": not a light slab (a NRRD file written by lfdrr slab)");
  }
  ++pos;
  for (std::size_t number = 2;; ++number)
  {
    std::size_t eol = head.find('\n', pos);
    if (eol == std::string::npos)
    {
      if (head.size() > ImageFileChecks::MaximumSlabHeaderBytes)
      {
        lfdrrExceptionMacro(fileName << ": the NRRD header is longer than "
                                     << ImageFileChecks::MaximumSlabHeaderBytes / 1024 << " KiB");
      }
      if (pos >= head.size())
      {
        break; // the end of the file ends a detached header
      }
      eol = head.size(); // a last line without its newline
    }
    std::string line = head.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (line.empty())
    {
      layout.headerEnd = pos;
      break;
    }
    if (line[0] == '#')
    {
      continue;
    }
    const auto keyValue = line.find(":=");
    const auto colon = line.find(": ");
    if (keyValue != std::string::npos && (colon == std::string::npos || keyValue < colon))
    {
      continue; // a key/value pair (the slab's geometry is one)
    }
    if (colon == std::string::npos)
    {
      lfdrrExceptionMacro(fileName << ": NRRD header line " << number << " is neither a field nor a key/value: \""
                                   << ImageFileChecks::Excerpt(line) << "\"");
    }
    std::string field = line.substr(0, colon);
    std::transform(field.begin(), field.end(), field.begin(), [](unsigned char c) { return std::tolower(c); });
    const std::string value = TrimWhitespace(line.substr(colon + 2));
    auto              integer = [&](long long & out) {
      char *     end = nullptr;
      const auto v = std::strtoll(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || v < -1 || v > (1LL << 40))
      {
        lfdrrExceptionMacro(fileName << ": the NRRD field '" << field << "' must be a whole number (-1 or more), not \""
                                     << ImageFileChecks::Excerpt(value) << "\"");
      }
      out = v;
    };
    if (field == "encoding")
    {
      encoding = value;
    }
    else if (field == "endian")
    {
      endian = value;
    }
    else if (field == "line skip" || field == "lineskip")
    {
      integer(layout.lineSkip);
      hasLineSkip = layout.lineSkip != 0;
      if (layout.lineSkip < 0)
      {
        lfdrrExceptionMacro(fileName << ": the NRRD field '" << field << "' must not be negative");
      }
    }
    else if (field == "byte skip" || field == "byteskip")
    {
      integer(layout.byteSkip);
      hasByteSkip = layout.byteSkip != 0;
    }
    else if (field == "data file" || field == "datafile")
    {
      // One file is honoured; a list (LIST) or a numbered sequence (a format with %) is not.
      if (value.empty() || value.rfind("LIST", 0) == 0 ||
          (value.find('%') != std::string::npos && value.find_first_of(" \t") != std::string::npos))
      {
        lfdrrExceptionMacro(fileName << ": detached data is not supported (data file: "
                                     << ImageFileChecks::Excerpt(value)
                                     << "): one data file, or the samples after the header");
      }
      layout.dataFile = value;
    }
    else if (field == "block size" || field == "blocksize")
    {
      lfdrrExceptionMacro(fileName << ": the NRRD field '" << field
                                   << "' is not supported (a light slab's samples are floats)");
    }
    else if (!IsDescriptiveNrrdField(field))
    {
      lfdrrExceptionMacro(fileName << ": '" << ImageFileChecks::Excerpt(field) << "' is not a NRRD field (line "
                                   << number << ")");
    }
  }
  if (encoding.empty())
  {
    lfdrrExceptionMacro(fileName + ": the NRRD field 'encoding' is missing");
  }
  layout.raw = encoding == "raw";
  layout.text = encoding == "ascii" || encoding == "text" || encoding == "txt";
  const bool gzip = encoding == "gzip" || encoding == "gz";
  if (!layout.raw && !layout.text && !gzip)
  {
    lfdrrExceptionMacro(fileName << ": the NRRD encoding '" << ImageFileChecks::Excerpt(encoding)
                                 << "' is not supported (raw, ascii or gzip)");
  }
  if (!layout.raw && (hasLineSkip || hasByteSkip || !layout.dataFile.empty()))
  {
    lfdrrExceptionMacro(fileName << ": "
                                 << (!layout.dataFile.empty() ? "detached data is" : "'line skip' and 'byte skip' are")
                                 << " supported with encoding raw only, not " << encoding);
  }
  if (layout.raw)
  {
    if (endian != "little" && endian != "big")
    {
      lfdrrExceptionMacro(
        fileName << ": the NRRD field 'endian' must be little or big for raw float samples"
                 << (endian.empty() ? " (it is missing)" : ", not \"" + ImageFileChecks::Excerpt(endian) + "\""));
    }
    layout.bigEndian = endian == "big";
  }
  (void)fileSize;
  return layout;
}

// `count` lines skipped from byte `from` of a file (NRRD's line skip), all within MaximumSlabHeaderBytes: the
// byte after the last skipped newline.
unsigned long long
SkipLines(const std::string & dataPath, unsigned long long from, long long count, const std::string & fileName)
{
  const int fd = ::open(dataPath.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
  {
    lfdrrExceptionMacro(dataPath << ": cannot read (" << std::strerror(errno) << ")");
  }
  std::string   chunk(ImageFileChecks::MaximumSlabHeaderBytes, '\0');
  const ssize_t got = ::pread(fd, &chunk[0], chunk.size(), static_cast<off_t>(from));
  ::close(fd);
  std::size_t at = 0;
  for (long long k = 0; k < count; ++k)
  {
    const auto eol = got > 0 ? chunk.find('\n', at) : std::string::npos;
    if (eol == std::string::npos || eol >= static_cast<std::size_t>(got))
    {
      lfdrrExceptionMacro(fileName << ": the NRRD line skip of " << count << " lines goes beyond the first "
                                   << ImageFileChecks::MaximumSlabHeaderBytes / 1024 << " KiB of the data");
    }
    at = eol + 1;
  }
  return from + at;
}

// The 4-D image the samples fill, its grid from the header (no buffer).
LightSlab::DataType::Pointer
ImageOf(const ImageIOBase * io)
{
  using DataType = LightSlab::DataType;
  auto                    data = DataType::New();
  DataType::RegionType    region;
  DataType::SpacingType   spacing;
  DataType::PointType     origin;
  DataType::DirectionType direction;
  for (unsigned int d = 0; d < 4; ++d)
  {
    region.SetSize(d, io->GetDimensions(d));
    spacing[d] = io->GetSpacing(d);
    origin[d] = io->GetOrigin(d);
    for (unsigned int r = 0; r < 4; ++r)
    {
      direction[r][d] = io->GetDirection(d)[r];
    }
  }
  data->SetRegions(region);
  data->SetSpacing(spacing);
  data->SetOrigin(origin);
  data->SetDirection(direction);
  return data;
}

// The bytes of samples at each end of a mapped slab kept for MappedFile::HasChanged().
constexpr unsigned long long FingerprintBytes = 4096;
} // namespace

void
LightSlabFileIO::Write(const LightSlab & slab, const std::string & fileName, const StopFunction & stop)
{
  using DataType = LightSlab::DataType;
  const LightSlab::GeometryType * geometry = slab.GetGeometry();
  const DataType *                slabData = slab.GetData();
  if (!geometry || !slabData)
  {
    lfdrrExceptionMacro("the light slab is empty");
  }
  const std::string header = Header(*slabData, geometry->ToJSONString());
  const char *      samples = reinterpret_cast<const char *>(slabData->GetBufferPointer());
  const auto bytes = static_cast<std::streamsize>(slabData->GetBufferedRegion().GetNumberOfPixels() * sizeof(float));
  AtomicFileWriter::Write(fileName, [&](const std::string & temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    for (std::streamsize done = 0; done < bytes && out;)
    {
      if (stop && stop())
      {
        ProcessAborted e(__FILE__, __LINE__);
        e.SetDescription(fileName + ": writing the light slab was stopped");
        throw e;
      }
      const std::streamsize chunk = std::min<std::streamsize>(static_cast<std::streamsize>(ChunkBytes), bytes - done);
      out.write(samples + done, chunk);
      done += chunk;
    }
    out.close();
    if (!out)
    {
      lfdrrExceptionMacro(fileName << ": cannot write the light slab: " << std::strerror(errno));
    }
  });
}

LightSlab::Pointer
LightSlabFileIO::Read(const std::string & fileName, const ProjectionGeometry & geometry)
{
  auto slab = Read(fileName);
  slab->VerifyGeometry(geometry, fileName);
  return slab;
}

LightSlab::Pointer
LightSlabFileIO::Read(const std::string & fileName)
{
  using DataType = LightSlab::DataType;
  using GeometryType = LightSlab::GeometryType;
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    if (errno == ENOENT || errno == ENOTDIR)
    {
      lfdrrExceptionMacro(fileName + ": no such light slab file");
    }
    lfdrrExceptionMacro(fileName << ": cannot read (" << std::strerror(errno) << ")");
  }
  ImageFileChecks::CheckRegularFile(fileName, "light slab file"); // stat only: a FIFO is refused unopened
  // The header, read by this class before ITK's reader sees the file: at most MaximumSlabHeaderBytes, every field
  // honoured or refused.
  const std::string head = ImageFileChecks::ReadHead(fileName, ImageFileChecks::MaximumSlabHeaderBytes + 1);
  if (head.compare(0, 7, "NRRD000") != 0)
  {
    lfdrrExceptionMacro(fileName + ": not a light slab (a NRRD file written by lfdrr slab)");
  }
  const NrrdLayout layout = ParseNrrdHeader(head, fileName, static_cast<unsigned long long>(st.st_size));
  auto             io = NrrdImageIO::New();
  if (!io->CanReadFile(fileName.c_str()))
  {
    lfdrrExceptionMacro(fileName + ": not a light slab (a NRRD file written by lfdrr slab)");
  }
  DataType::Pointer                 data;
  std::string                       json;
  GeometryType::Pointer             geometry;
  std::shared_ptr<const MappedFile> mapping; // where the samples are the file's pages
  std::string                       dataPath = fileName;
  struct stat                       before;
  if (!layout.dataFile.empty())
  {
    // Checked before ITK's reader looks for it (its message is several lines, and it would open a FIFO).
    dataPath = layout.dataFile.front() == '/' ? layout.dataFile : Folder(fileName) + layout.dataFile;
    try
    {
      ImageFileChecks::CheckRegularFile(dataPath, "data file");
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro(fileName << ": its data file " << e.GetDescription());
    }
  }
  try
  {
    io->SetFileName(fileName);
    io->ReadImageInformation();
    if (io->GetNumberOfDimensions() != 4 || io->GetNumberOfComponents() != 1 ||
        io->GetComponentType() != IOComponentEnum::FLOAT)
    {
      lfdrrExceptionMacro(fileName + ": not a light slab (a light slab is a 4-D float image)");
    }
    if (!ExposeMetaData<std::string>(io->GetMetaDataDictionary(), GeometryKey, json))
    {
      lfdrrExceptionMacro(fileName + ": the light slab geometry is missing from the header");
    }
    // The geometry and the sizes are checked before any sample is allocated: a header may claim any size.
    geometry = GeometryType::New();
    geometry->FromJSONString(json, fileName);
    const auto & n = geometry->GetSize();
    if (io->GetDimensions(0) != n[2] || io->GetDimensions(1) != n[3] || io->GetDimensions(2) != n[0] ||
        io->GetDimensions(3) != n[1])
    {
      lfdrrExceptionMacro(fileName << ": the light slab data are " << io->GetDimensions(0) << "x"
                                   << io->GetDimensions(1) << "x" << io->GetDimensions(2) << "x" << io->GetDimensions(3)
                                   << " samples but its geometry says " << n[2] << "x" << n[3] << "x" << n[0] << "x"
                                   << n[1]);
    }
    const unsigned long long samples = io->GetImageSizeInPixels();
    const unsigned long long bytes = io->GetImageSizeInBytes();
    // Where the samples are: after the header's blank line, or in the detached data file; then `line skip`
    // lines and `byte skip` bytes (-1: the samples end the file).
    unsigned long long base = layout.headerEnd;
    if (!layout.dataFile.empty())
    {
      base = 0;
    }
    else if (layout.headerEnd == std::string::npos)
    {
      lfdrrExceptionMacro(fileName + ": the light slab file is truncated (no samples after its header)");
    }
    if (::stat(dataPath.c_str(), &before) != 0)
    {
      lfdrrExceptionMacro(dataPath << ": cannot read (" << std::strerror(errno) << ")");
    }
    const auto size = static_cast<unsigned long long>(before.st_size);
    const bool detached = dataPath != fileName;
    if (layout.lineSkip > 0)
    {
      base = SkipLines(dataPath, base, layout.lineSkip, fileName);
    }
    unsigned long long offset = base + static_cast<unsigned long long>(std::max(0LL, layout.byteSkip));
    if (layout.byteSkip == -1)
    {
      offset = size >= bytes ? size - bytes : 0;
    }
    if (layout.raw && size < offset + bytes)
    {
      lfdrrExceptionMacro(fileName << (detached ? ": its data file " + dataPath : std::string(": the light slab file"))
                                   << " is truncated (" << (size > offset ? size - offset : 0) << " of " << bytes
                                   << " bytes of samples)");
    }
    if (!layout.raw && size < layout.headerEnd + 2 * samples - 1 && layout.text)
    {
      lfdrrExceptionMacro(fileName + ": the light slab file is truncated");
    }
    // Raw samples of this machine's byte order at a float's alignment (every slab we write): mapped, not
    // copied, so that opening costs what the check of the samples costs, and processes share them.
    const bool native = layout.bigEndian == !ByteSwapper<float>::SystemIsLittleEndian();
    if (layout.raw && native && offset % sizeof(float) == 0)
    {
      mapping = MappedFile::Open(dataPath);
    }
    if (mapping)
    {
      // What HasChanged() compares besides the size and time: the header and the first and last samples.
      auto * kept = const_cast<MappedFile *>(mapping.get());
      kept->KeepFingerprint(0, offset);
      kept->KeepFingerprint(offset, FingerprintBytes);
      kept->KeepFingerprint(offset + bytes - std::min<unsigned long long>(bytes, FingerprintBytes), FingerprintBytes);
      mapping->Prefetch(offset, bytes);
      auto container = MappedFile::FloatContainer::New();
      container->SetMapping(mapping, offset, static_cast<SizeValueType>(samples));
      data = ImageOf(io);
      data->SetPixelContainer(container);
    }
    else
    {
      const unsigned long long available = AvailableSystemMemory();
      if (available > 0 && bytes > available)
      {
        lfdrrExceptionMacro(fileName << ": the light slab needs " << bytes / (1024 * 1024) << " MiB but only "
                                     << available / (1024 * 1024) << " MiB are available");
      }
      if (layout.raw)
      {
        // Another byte order, or samples at an odd offset: read, and swapped where the byte order is not ours.
        data = ImageOf(io);
        data->Allocate();
        ReadSamples(dataPath, offset, reinterpret_cast<char *>(data->GetBufferPointer()), bytes);
        if (!native && layout.bigEndian)
        {
          ByteSwapper<float>::SwapRangeFromSystemToBigEndian(data->GetBufferPointer(),
                                                             static_cast<SizeValueType>(samples));
        }
        else if (!native)
        {
          ByteSwapper<float>::SwapRangeFromSystemToLittleEndian(data->GetBufferPointer(),
                                                                static_cast<SizeValueType>(samples));
        }
      }
      else
      {
        auto reader = ImageFileReader<DataType>::New();
        reader->SetImageIO(io);
        reader->SetFileName(fileName);
        reader->Update();
        data = reader->GetOutput();
      }
    }
  }
  catch (const ExceptionObject & e)
  {
    RethrowNamingFile(e, fileName, "cannot read the light slab");
  }
  if (!AllFinite(data->GetBufferPointer(), data->GetBufferedRegion().GetNumberOfPixels()))
  {
    lfdrrExceptionMacro(fileName + ": the light slab holds samples that are not finite");
  }
  if (mapping && mapping->IsDamaged())
  {
    lfdrrExceptionMacro(fileName + ": the light slab file is truncated (it was cut while being read)");
  }
  struct stat after;
  if ((mapping && mapping->HasChanged()) ||
      (!mapping && (::stat(dataPath.c_str(), &after) != 0 || after.st_size != before.st_size ||
                    after.st_mtim.tv_sec != before.st_mtim.tv_sec || after.st_mtim.tv_nsec != before.st_mtim.tv_nsec)))
  {
    lfdrrExceptionMacro(fileName + ": the light slab file changed while it was read (read it again once written)");
  }
  auto slab = LightSlab::New();
  try
  {
    slab->SetGeometryAndData(geometry, data);
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(fileName + ": " + e.GetDescription());
  }
  return slab;
}
} // namespace itk
