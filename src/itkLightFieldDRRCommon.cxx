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
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <limits>
#include <thread>
#ifdef _OPENMP
#  include <omp.h>
#endif

namespace itk
{
int
LightFieldDRRNumberOfThreads(int requested)
{
  if (requested < 0 || requested > LightFieldDRRMaximumNumberOfThreads)
  {
    lfdrrExceptionMacro("the thread count must be from 1 to " << LightFieldDRRMaximumNumberOfThreads
                                                              << " (0: all processors), not " << requested);
  }
  if (requested > 0)
  {
    return requested;
  }
#ifdef _OPENMP
  return omp_get_num_procs();
#else
  return std::max(1u, std::thread::hardware_concurrency());
#endif
}

void
LightFieldDRRVerifyThreadCount(int threads)
{
  if (threads < 1 || threads > LightFieldDRRMaximumNumberOfThreads)
  {
    lfdrrExceptionMacro("the thread count must be from 1 to " << LightFieldDRRMaximumNumberOfThreads << ", not "
                                                              << threads);
  }
}

void
RethrowNamingFile(const ExceptionObject & e, const std::string & path, const std::string & what)
{
  const std::string d = OneLineDescription(e.GetDescription());
  if (d.rfind(path + ":", 0) == 0)
  {
    throw e;
  }
  lfdrrExceptionMacro(path << ": " << what << ": " << d);
}

double
LightFieldDRRMedian(std::vector<double> values)
{
  if (values.empty())
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto upper = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), upper, values.end());
  if (values.size() % 2 == 1)
  {
    return *upper;
  }
  return 0.5 * (*std::max_element(values.begin(), upper) + *upper);
}

std::string
EscapeControlCharacters(const std::string & text)
{
  static const char hex[] = "0123456789abcdef";
  std::string       out;
  out.reserve(text.size());
  for (const char c : text)
  {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f)
    {
      out += c;
    }
    else if (c == '\n')
    {
      out += "\\n";
    }
    else if (c == '\r')
    {
      out += "\\r";
    }
    else if (c == '\t')
    {
      out += "\\t";
    }
    else
    {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  return out;
}

std::string
TrimWhitespace(const std::string & s)
{
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string
OneLineDescription(const std::string & text)
{
  std::size_t start = 0;
  while (start < text.size())
  {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::size_t b = text.find_first_not_of(" \t\r", start);
    if (b != std::string::npos && b < end)
    {
      const std::size_t e = text.find_last_not_of(" \t\r", end - 1);
      return text.substr(b, e - b + 1);
    }
    start = end + 1;
  }
  return "unknown error";
}
} // namespace itk
