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
#include "itkTrackingStream.h"

#include "itkLightFieldDRRCommon.h"

namespace itk
{
std::vector<std::string>
TrackingStream::ParseLine(std::string line, unsigned int views, unsigned int frameSet, unsigned int lineNumber)
{
  if (!line.empty() && line.back() == '\r')
  {
    line.pop_back();
  }
  if (line.empty())
  {
    return {};
  }
  const auto where = [&]() {
    return "frame set " + std::to_string(frameSet + 1) + " (line " + std::to_string(lineNumber) + " of the stream)";
  };
  if (line.find('\0') != std::string::npos)
  {
    lfdrrExceptionMacro(where() << ": the line holds a NUL byte");
  }
  std::vector<std::string> paths;
  for (std::size_t begin = 0;;)
  {
    const std::size_t end = line.find(Separator, begin);
    paths.push_back(line.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos)
    {
      break;
    }
    begin = end + 1;
  }
  if (paths.size() != views)
  {
    lfdrrExceptionMacro(where() << ": " << paths.size() << (paths.size() == 1 ? " path" : " paths") << " for " << views
                                << (views == 1 ? " view" : " views")
                                << ": give one frame path per view, in the views' order, separated by tabs");
  }
  for (std::size_t k = 0; k < paths.size(); ++k)
  {
    if (paths[k].empty())
    {
      lfdrrExceptionMacro(where() << ": the path of view " << k + 1 << " is empty");
    }
  }
  return paths;
}

bool
TrackingStream::ReadFrameSet(std::istream & in, unsigned int views, unsigned int frameSet, unsigned int & lineNumber,
                             std::vector<std::string> & paths)
{
  for (std::string line; std::getline(in, line);)
  {
    ++lineNumber;
    paths = ParseLine(line, views, frameSet, lineNumber);
    if (!paths.empty())
    {
      return true;
    }
  }
  if (in.bad())
  {
    lfdrrExceptionMacro("the stream: cannot be read after line " << lineNumber);
  }
  paths.clear();
  return false;
}
} // namespace itk
