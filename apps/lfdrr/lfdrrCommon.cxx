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
#include "itkSimilarityMeasure.h"

#include "itkImageFileChecks.h"
#include "itkLightSlabImageFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace lfdrr
{
namespace
{
using itk::TrimWhitespace;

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
} // namespace

std::vector<double>
ParseNumbers(const std::string & text, std::size_t count, const std::string & option)
{
  std::vector<double> values;
  std::size_t         start = 0;
  for (;;)
  {
    const std::size_t comma = text.find(',', start);
    values.push_back(ParseNumber(TrimWhitespace(text.substr(start, comma - start)), option, text));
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

int &
ExitStatus()
{
  static int status = 0;
  return status;
}

PoseType
ParsePose(const std::string & text, const std::string & option)
{
  const auto v = ParseNumbers(text, 6, option);
  return { v[0], v[1], v[2], v[3], v[4], v[5] };
}

itk::ProjectionGeometry::PointType
ParsePoint(const std::string & text, const std::string & option)
{
  const auto                         v = ParseNumbers(text, 3, option);
  itk::ProjectionGeometry::PointType p;
  std::copy(v.begin(), v.end(), p.Begin());
  return p;
}

PoseType
ParseRange(const std::string & text, const std::string & option)
{
  const auto range = ParsePose(text, option);
  try
  {
    itk::LightSlabGeometry::VerifyPoseRange(range, option);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(itk::OneLineDescription(e.GetDescription()));
  }
  return range;
}

std::array<unsigned int, 2>
ParseSize(const std::string & text, const std::string & option, unsigned int maximum)
{
  const auto x = text.find_first_of("xX");
  auto       whole = [&](const std::string & token) {
    const std::string t = TrimWhitespace(token);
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
  ForOption(option, [threads]() { itk::LightFieldDRRVerifyThreadCount(threads); });
  return threads;
}

void
CheckOutputPath(const std::string & path, const std::vector<std::string> & extensions, const std::string & option)
{
  ForOption(option, [&]() { itk::ImageFileChecks::CheckOutputPath(path, extensions); });
}

itk::LightSlab::Pointer
ComputeSlab(const CTImageType * ct, const itk::ProjectionGeometry & geometry, const PoseType & range,
            const std::array<unsigned int, 4> & size, int threads)
{
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(geometry, ct, range, size[0], size[1], size[2], size[3]);
  auto filter = itk::LightSlabImageFilter<CTImageType>::New();
  filter->SetInput(ct);
  filter->SetSlabGeometry(slabGeometry);
  filter->SetNumberOfThreads(threads);
  ShowProgress(filter, "computing the light slab");
  filter->Update();
  return filter->GetSlab();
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
  for (int k = 0; k < repeat; ++k)
  {
    filter->Modified();
    const auto start = std::chrono::steady_clock::now();
    filter->Update();
    times.push_back(MillisecondsSince(start));
  }
  return times;
}

double
MillisecondsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string
MeasureNames()
{
  const auto  names = itk::SimilarityMeasure::GetRegisteredNames();
  std::string text;
  for (std::size_t k = 0; k < names.size(); ++k)
  {
    text += (k == 0                  ? ""
             : k + 1 == names.size() ? " or "
                                     : ", ") +
            names[k] + " (" + itk::SimilarityMeasure::GetDescription(names[k]) + ")";
  }
  return text;
}
} // namespace lfdrr
