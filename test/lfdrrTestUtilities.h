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
#ifndef lfdrrTestUtilities_h
#define lfdrrTestUtilities_h

// Helpers shared by the tests: small volumes, the analytic chord of a box, image comparison, running a program.
#include "itkImage.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <grp.h>
#include <limits>
#include <random>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

extern char ** environ;

namespace lfdrr_test
{
// The description of what `f` throws; empty when it throws nothing (which the caller reports as a failure).
inline std::string
Refusal(const std::function<void()> & f)
{
  try
  {
    f();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return {};
}

using VolumeType = itk::Image<float, 3>;
using DRRType = itk::Image<float, 2>;
using PointType = itk::Point<double, 3>;

/** A volume of `size` voxels filled with `background`. */
inline VolumeType::Pointer
MakeVolume(const VolumeType::SizeType & size, const VolumeType::SpacingType & spacing,
           const VolumeType::PointType & origin, const VolumeType::DirectionType & direction, float background = 0.0f)
{
  auto image = VolumeType::New();
  image->SetRegions(VolumeType::RegionType(size));
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  image->FillBuffer(background);
  return image;
}

/** Sets the voxels with index in [lo, hi) (per axis) to `value`. */
inline void
FillBox(VolumeType * image, const int lo[3], const int hi[3], float value)
{
  itk::ImageRegionIteratorWithIndex<VolumeType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & idx = it.GetIndex();
    bool         inside = true;
    for (int d = 0; d < 3; ++d)
    {
      inside = inside && idx[d] >= lo[d] && idx[d] < hi[d];
    }
    if (inside)
    {
      it.Set(value);
    }
  }
}

/** Length (mm) of the half-line from s through p inside the oriented box made of the voxels with index in
 * [lo, hi): the slab method in the box's own frame, whose axes are the image's direction columns. */
inline double
BoxChord(const VolumeType * image, const int lo[3], const int hi[3], const PointType & s, const PointType & p)
{
  const auto & dir = image->GetDirection();
  const auto & sp = image->GetSpacing();
  const auto & org = image->GetOrigin();
  double       tMin = 0.0;
  double       tMax = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    // Coordinate along the a-th image axis (mm), measured from the origin.
    double sa = 0.0;
    double da = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      sa += dir[c][a] * (s[c] - org[c]);
      da += dir[c][a] * (p[c] - s[c]);
    }
    const double low = (lo[a] - 0.5) * sp[a];
    const double high = (hi[a] - 0.5) * sp[a];
    if (da == 0.0)
    {
      if (sa < low || sa >= high)
      {
        return 0.0;
      }
      continue;
    }
    double t0 = (low - sa) / da;
    double t1 = (high - sa) / da;
    if (t0 > t1)
    {
      std::swap(t0, t1);
    }
    tMin = std::max(tMin, t0);
    tMax = std::min(tMax, t1);
  }
  if (!(tMax > tMin))
  {
    return 0.0;
  }
  return (tMax - tMin) * (p - s).GetNorm();
}

/** Normalised cross-correlation (the CC of docs/CONVENTIONS.md §6) of two images of the same size. */
template <typename TImage>
double
NCC(const TImage * a, const TImage * b)
{
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  const auto * pa = a->GetBufferPointer();
  const auto * pb = b->GetBufferPointer();
  double       ma = 0, mb = 0;
  for (size_t k = 0; k < n; ++k)
  {
    ma += pa[k];
    mb += pb[k];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t k = 0; k < n; ++k)
  {
    sab += (pa[k] - ma) * (pb[k] - mb);
    saa += (pa[k] - ma) * (pa[k] - ma);
    sbb += (pb[k] - mb) * (pb[k] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/** The folder of the real CT volumes: LFDRR_DATA_DIR, else the configured default. */
inline std::string
DataDir()
{
  if (const char * env = std::getenv("LFDRR_DATA_DIR"))
  {
    return env;
  }
#ifdef LFDRR_DEFAULT_DATA_DIR
  return LFDRR_DEFAULT_DATA_DIR;
#else
  return "../shared/data";
#endif
}

/** True under CI, where missing data must fail rather than skip. */
inline bool
UnderCI()
{
  const char * ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

/** The path of a data file in `var`, or a failure (under CI) or a skip (elsewhere) when it is missing. */
#define LFDRR_REQUIRE_DATA(var, name)                                                                                  \
  const std::string var = lfdrr_test::DataDir() + "/" + (name);                                                        \
  {                                                                                                                    \
    struct stat st_;                                                                                                   \
    if (::stat(var.c_str(), &st_) != 0)                                                                                \
    {                                                                                                                  \
      if (lfdrr_test::UnderCI())                                                                                       \
      {                                                                                                                \
        FAIL() << "missing test data " << var << " (set LFDRR_DATA_DIR)";                                              \
      }                                                                                                                \
      GTEST_SKIP() << "missing test data " << var;                                                                     \
    }                                                                                                                  \
  }

/** What a collimated detector counts of line integrals p: `photons` exp(-p) times `transmission` in bands of the
 * given widths (left, right, top, bottom), Poisson noise (seeded), then a Gaussian blur of `sigma` pixels
 * (separable, truncated at 4 sigma, clamped at the image edges). The collimator tests' simple detector; the
 * registration test bench's fuller one is lfdrrDetectorSimulator.h. */
inline DRRType::Pointer
CollimatedCounts(const DRRType * p, const std::array<unsigned int, 4> & bands, double transmission, double photons,
                 double sigma, unsigned int seed)
{
  const unsigned int  nu = p->GetBufferedRegion().GetSize(0), nv = p->GetBufferedRegion().GetSize(1);
  std::mt19937        rng(seed);
  std::vector<double> counts(nu * nv);
  for (unsigned int j = 0; j < nv; ++j)
  {
    for (unsigned int i = 0; i < nu; ++i)
    {
      const bool   band = i < bands[0] || i >= nu - bands[1] || j < bands[2] || j >= nv - bands[3];
      const double mean = photons * std::exp(-p->GetBufferPointer()[i + j * nu]) * (band ? transmission : 1.0);
      counts[i + j * nu] = std::poisson_distribution<int>(mean)(rng);
    }
  }
  const int           radius = static_cast<int>(std::ceil(4 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  double              sum = 0;
  for (int k = -radius; k <= radius; ++k)
  {
    sum += kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  }
  for (auto & w : kernel)
  {
    w /= sum;
  }
  auto blur = [&](std::vector<double> & image, bool alongRows) {
    std::vector<double> out(image.size(), 0.0);
    for (int j = 0; j < static_cast<int>(nv); ++j)
    {
      for (int i = 0; i < static_cast<int>(nu); ++i)
      {
        for (int k = -radius; k <= radius; ++k)
        {
          const int ii = alongRows ? std::min(std::max(i + k, 0), static_cast<int>(nu) - 1) : i;
          const int jj = alongRows ? j : std::min(std::max(j + k, 0), static_cast<int>(nv) - 1);
          out[i + j * nu] += kernel[k + radius] * image[ii + jj * nu];
        }
      }
    }
    image = out;
  };
  blur(counts, true);
  blur(counts, false);
  auto image = DRRType::New();
  image->CopyInformation(p);
  image->SetRegions(p->GetBufferedRegion());
  image->Allocate();
  std::copy(counts.begin(), counts.end(), image->GetBufferPointer());
  return image;
}

/** `count` poses (tx, ty, tz mm, rx, ry, rz degrees) with components drawn uniformly from +/-`range`, seeded. */
inline std::vector<std::array<double, 6>>
RandomPoses(unsigned int seed, int count, double range)
{
  std::mt19937                           rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::array<double, 6>>     poses(count);
  for (auto & pose : poses)
  {
    for (auto & p : pose)
    {
      p = range * unit(rng);
    }
  }
  return poses;
}

/** Output folder for test files. */
inline std::string
OutputDir()
{
  const char * dir = std::getenv("ITK_TEST_OUTPUT_DIR");
  return dir ? dir : ".";
}

/** How RunProgram runs a program, beyond its argument vector. */
struct RunOptions
{
  /** The program's working folder ("": this process's). */
  std::string directory;
  /** Files that take its standard output and error (opened in `directory`; "": /dev/null). */
  std::string stdoutPath;
  std::string stderrPath;
  /** The file its standard input reads (opened in `directory`; "": /dev/null). */
  std::string stdinPath;
  /** Variables set (or replaced) in its environment, the rest being this process's. */
  std::vector<std::pair<std::string, std::string>> environment;
  /** A program and its options that run the argument vector (e.g. { "xvfb-run", "-a" }): they come before it. */
  std::vector<std::string> launcher;
  /** Its file-size limit in bytes (RLIMIT_FSIZE), with SIGXFSZ at its default action; negative: unchanged. */
  long long fileSizeLimitBytes = -1;
  /** Run as this user and group, with no supplementary groups (needs root); negative: as this process. */
  int asUser = -1;
  /** Killed with SIGKILL (status 137) after this many seconds; 0: never. */
  int timeoutSeconds = 0;
};

/** Where a program is found as execvp would find it: `name` itself if it holds a '/', else the first executable
 * file of that name in PATH; "" if there is none. */
inline std::string
FindProgram(const std::string & name)
{
  if (name.find('/') != std::string::npos)
  {
    return name;
  }
  const char *      path = std::getenv("PATH");
  const std::string folders = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t       begin = 0;
  for (;;)
  {
    const std::size_t end = std::min(folders.find(':', begin), folders.size());
    const std::string folder = end > begin ? folders.substr(begin, end - begin) : ".";
    const std::string candidate = folder + "/" + name;
    struct stat       info;
    if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
    {
      return candidate;
    }
    if (end == folders.size())
    {
      return {};
    }
    begin = end + 1;
  }
}

/** Runs `argv` (argv[0] found by FindProgram) with no shell between: fork and execve of the vector, so that no
 * word is ever parsed. Returns its exit status, 128 + the signal that ended it, or 127 when it cannot be found or
 * started (as a shell would say), 126 when its folder, files, limit or user cannot be set up. */
inline int
RunProgram(const std::vector<std::string> & argv, const RunOptions & options = {})
{
  std::vector<std::string> words = options.launcher;
  words.insert(words.end(), argv.begin(), argv.end());
  if (words.empty())
  {
    return 127;
  }
  const std::string program = FindProgram(words[0]);
  if (program.empty())
  {
    return 127;
  }
  // Everything the child needs is made here: between fork and exec it makes system calls only.
  std::vector<char *> args;
  for (auto & w : words)
  {
    args.push_back(const_cast<char *>(w.c_str()));
  }
  args.push_back(nullptr);
  std::vector<std::string> variables;
  for (char ** e = environ; e != nullptr && *e != nullptr; ++e)
  {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    if (std::none_of(
          options.environment.begin(), options.environment.end(), [&name](const auto & v) { return v.first == name; }))
    {
      variables.push_back(entry);
    }
  }
  for (const auto & v : options.environment)
  {
    variables.push_back(v.first + "=" + v.second);
  }
  std::vector<char *> env;
  for (auto & v : variables)
  {
    env.push_back(const_cast<char *>(v.c_str()));
  }
  env.push_back(nullptr);
  const std::string out = options.stdoutPath.empty() ? "/dev/null" : options.stdoutPath;
  const std::string err = options.stderrPath.empty() ? "/dev/null" : options.stderrPath;
  const std::string input = options.stdinPath.empty() ? "/dev/null" : options.stdinPath;

  const pid_t pid = ::fork();
  if (pid < 0)
  {
    return 127;
  }
  if (pid == 0)
  {
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    // The default action, so that a program that must ignore SIGXFSZ is seen to do so itself.
    ::signal(SIGXFSZ, SIG_DFL);
    if (!options.directory.empty() && ::chdir(options.directory.c_str()) != 0)
    {
      ::_exit(126);
    }
    const int in = ::open(input.c_str(), O_RDONLY);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (in < 0 || o < 0 || e < 0 || ::dup2(in, 0) < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0)
    {
      ::_exit(126);
    }
    if (options.fileSizeLimitBytes >= 0)
    {
      const rlimit limit{ static_cast<rlim_t>(options.fileSizeLimitBytes),
                          static_cast<rlim_t>(options.fileSizeLimitBytes) };
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0)
      {
        ::_exit(126);
      }
    }
    if (options.asUser >= 0 && (::setgroups(0, nullptr) != 0 || ::setgid(static_cast<gid_t>(options.asUser)) != 0 ||
                                ::setuid(static_cast<uid_t>(options.asUser)) != 0))
    {
      ::_exit(126);
    }
    ::execve(program.c_str(), args.data(), env.data());
    ::_exit(127);
  }
  int        status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(options.timeoutSeconds);
  for (;;)
  {
    const pid_t done = ::waitpid(pid, &status, options.timeoutSeconds > 0 ? WNOHANG : 0);
    if (done == pid)
    {
      break;
    }
    if (done < 0 && errno != EINTR)
    {
      return 127;
    }
    if (done == 0)
    {
      if (std::chrono::steady_clock::now() >= deadline)
      {
        ::kill(pid, SIGKILL);
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
        {}
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
} // namespace lfdrr_test

#endif
