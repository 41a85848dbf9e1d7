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
#include "itkPlastimatchProjector.h"
#include "itkLightFieldDRRCommon.h"

#include <itksys/Process.h>
#include <itksys/SystemTools.hxx>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>

namespace itk
{
namespace
{
// printf-style formatting of numbers into one argument (the C locale's '.' unless the program changed it, as
// the former snprintf of the whole command line).
template <typename... TValues>
std::string
Format(const char * format, TValues... values)
{
  const int length = std::snprintf(nullptr, 0, format, values...);
  if (length <= 0)
  {
    return std::string();
  }
  std::string text(static_cast<std::size_t>(length) + 1, '\0');
  std::snprintf(&text[0], text.size(), format, values...);
  text.resize(static_cast<std::size_t>(length));
  return text;
}

struct ProcessDeleter
{
  void
  operator()(itksysProcess * process) const
  {
    itksysProcess_Delete(process);
  }
};
} // namespace

std::string
PlastimatchProjector::FindExecutable()
{
  return itksys::SystemTools::FindProgram("plastimatch");
}

bool
PlastimatchProjector::IsAvailable()
{
  return !FindExecutable().empty();
}

std::vector<std::string>
PlastimatchProjector::Arguments(const std::string & ctPath, const ProjectionGeometry & geometry, const PoseType & pose,
                                const std::string & outputPrefix)
{
  // plastimatch's geometry (isocenter, detector normal towards the source, up vector) moved by the inverse of
  // the CT motion: the same DRR as the CT moved by the pose.
  const auto   inverse = geometry.MakePoseTransform(pose)->GetInverseTransform();
  const auto   toSource = geometry.GetSourcePoint() - geometry.GetIsocenter();
  const double sad = toSource.GetNorm();
  const double sid = (geometry.GetDetectorCenter() - geometry.GetSourcePoint()).GetNorm();
  const auto   iso = inverse->TransformPoint(geometry.GetIsocenter());
  const auto   nrm = inverse->TransformVector(toSource / sad);
  const auto   up = inverse->TransformVector(-geometry.GetDetectorV());
  const auto & n = geometry.GetDetectorSize();
  const auto & sp = geometry.GetDetectorSpacing();

  // plastimatch's option parser takes any argument starting with '-' for an option; "./" makes such a name a
  // plain operand naming the same file. Option values (negative coordinates, the prefix) are taken as values
  // whatever their first character.
  const std::string ct = !ctPath.empty() && ctPath[0] == '-' ? "./" + ctPath : ctPath;
  return { "drr",
           "-i",
           "exact",
           "-t",
           "raw",
           "-r",
           Format("%u %u", static_cast<unsigned>(n[0]), static_cast<unsigned>(n[1])),
           "-z",
           Format("%.6f %.6f", n[0] * sp[0], n[1] * sp[1]),
           "--sad",
           Format("%.6f", sad),
           "--sid",
           Format("%.6f", sid),
           "-o",
           Format("%.6f %.6f %.6f", iso[0], iso[1], iso[2]),
           "--nrm",
           Format("%.9f %.9f %.9f", nrm[0], nrm[1], nrm[2]),
           "--vup",
           Format("%.9f %.9f %.9f", up[0], up[1], up[2]),
           "-O",
           outputPrefix,
           ct };
}

PlastimatchProjector::ImageType::Pointer
PlastimatchProjector::Render(const std::string & ctPath, const ProjectionGeometry & geometry, const PoseType & pose,
                             const std::string & workFolder)
{
  const std::string program = FindExecutable();
  const auto &      n = geometry.GetDetectorSize();
  if (program.empty() || n[0] == 0 || n[1] == 0)
  {
    return nullptr;
  }
  const std::string output = workFolder + "/pm_0000.raw";
  // An output left by an earlier render in this folder must not pass for this one's: plastimatch exits 0
  // without writing anything when it cannot read the CT.
  std::error_code ignored;
  std::filesystem::remove(output, ignored);

  std::vector<std::string> arguments = Arguments(ctPath, geometry, pose, workFolder + "/pm_");
  arguments.insert(arguments.begin(), program);
  std::vector<const char *> argv;
  argv.reserve(arguments.size() + 1);
  for (const auto & a : arguments)
  {
    argv.push_back(a.c_str());
  }
  argv.push_back(nullptr);

  // The program itself, from this argument vector (execvp of the full path): no shell. Its stdout and stderr
  // are pipes to this process (not shared with ours), read and discarded.
  std::unique_ptr<itksysProcess, ProcessDeleter> process(itksysProcess_New());
  if (!process || !itksysProcess_SetCommand(process.get(), argv.data()))
  {
    return nullptr;
  }
  itksysProcess_SetPipeShared(process.get(), itksysProcess_Pipe_STDOUT, 0);
  itksysProcess_SetPipeShared(process.get(), itksysProcess_Pipe_STDERR, 0);
  itksysProcess_Execute(process.get());
  char * data = nullptr;
  int    length = 0;
  while (itksysProcess_WaitForData(process.get(), &data, &length, nullptr) > 0)
  {}
  itksysProcess_WaitForExit(process.get(), nullptr);
  if (itksysProcess_GetState(process.get()) != itksysProcess_State_Exited ||
      itksysProcess_GetExitValue(process.get()) != 0)
  {
    return nullptr;
  }

  // <prefix>0000.raw: NU x NV native float32, row 0 first, its column c and row r our pixel (c, r).
  const std::uintmax_t expected = std::uintmax_t(n[0]) * n[1] * sizeof(float);
  std::error_code      error;
  const auto           size = std::filesystem::file_size(output, error);
  if (error || size != expected)
  {
    return nullptr;
  }
  // The detector grid of the geometry (size, spacing, centred origin, identity direction), as the DRR filters'
  // outputs, rather than the bare size with unit spacing: the pixels are the same.
  auto image = ImageType::New();
  geometry.SetDetectorGridOf(image.GetPointer());
  image->SetRegions(image->GetLargestPossibleRegion());
  image->Allocate();
  std::ifstream in(output, std::ios::binary);
  in.read(reinterpret_cast<char *>(image->GetBufferPointer()), static_cast<std::streamsize>(expected));
  if (!in || in.gcount() != static_cast<std::streamsize>(expected))
  {
    return nullptr;
  }
  return image;
}

std::string
PlastimatchProjector::MakeWorkFolder()
{
  std::error_code error;
  const auto      base = std::filesystem::temp_directory_path(error);
  if (error)
  {
    // The folder that temp_directory_path() tried: the first of these variables set, else /tmp.
    std::string tried = "/tmp";
    for (const char * variable : { "TMPDIR", "TMP", "TEMP", "TEMPDIR" })
    {
      if (const char * value = std::getenv(variable))
      {
        tried = value;
        break;
      }
    }
    lfdrrExceptionMacro(tried << ": cannot use it as the temporary folder: " << error.message());
  }
  const std::string pattern = (base / "lfdrr-plastimatch-XXXXXX").string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  if (::mkdtemp(name.data()) == nullptr) // mode 0700
  {
    const int cause = errno;
    lfdrrExceptionMacro(pattern << ": cannot create a temporary folder: " << std::generic_category().message(cause));
  }
  return std::string(name.data());
}

void
PlastimatchProjector::RemoveWorkFolder(const std::string & folder)
{
  if (folder.empty())
  {
    return;
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
}
} // namespace itk
