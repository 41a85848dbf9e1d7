// libFuzzer target: the DICOM readers, on a temporary file holding the input: RTImageFile's RT Image reader
// (geometry and radiograph), the Spatial Registration reader (frames, matrix, pose), the plain DICOM radiograph reader
// (RadiographReader::Read, as for --mask) and CTVolumeReader on the file and on a series folder holding it. Each read
// either succeeds or throws an itk::ExceptionObject of one line that names the file; anything else (an assertion of
// GDCM's, a signal, a sanitizer report, an allocation past -rss_limit_mb) is a finding.
#include "itkCTVolumeReader.h"
#include "itkRTImageFile.h"
#include "itkRadiographReader.h"
#include "itkSpatialRegistrationFile.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace
{
// Runs `read`; an exception must be one line beginning with `named` (the file, or the folder for the series).
template <typename TRead>
void
Expect(const TRead & read, const std::string & named)
{
  try
  {
    read();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    if (what.rfind(named + ":", 0) != 0 || what.find('\n') != std::string::npos)
    {
      std::fprintf(stderr, "not one line naming %s: %s\n", named.c_str(), what.c_str());
      __builtin_trap();
    }
  }
}
} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  static const std::string folder = "/tmp/lfdrrFuzzDICOM." + std::to_string(::getpid());
  static const bool        made = ::mkdir(folder.c_str(), 0700) == 0 || errno == EEXIST;
  (void)made;
  const std::string path = folder + "/slice.dcm";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  itk::ProjectionGeometry::PointType iso;
  iso.Fill(0.0);
  Expect([&] { itk::RTImageFile::ReadGeometry(path, &iso); }, path);
  Expect([&] { itk::RTImageFile::ReadRadiograph(path, nullptr, &iso); }, path);
  Expect([&] { itk::RadiographReader::Read(path); }, path);
  Expect([&] { itk::RTImageFile::ReadIdentity(path); }, path);
  Expect([&] { itk::SpatialRegistrationFile::Read(path).Pose(iso); }, path);
  Expect([&] { itk::CTVolumeReader::Read(path); }, path);
  Expect([&] { itk::CTVolumeReader::Read(folder); }, folder);
  std::remove(path.c_str());
  return 0;
}
