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
// libFuzzer target: the option parsers of lfdrr (lfdrrCommon.h). The first byte picks the parser, the rest
// is the option's text; each parser either throws lfdrr::Error or returns values within its contract.
#include "lfdrrCommon.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace
{
void
Require(bool condition)
{
  if (!condition)
  {
    __builtin_trap();
  }
}
} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  const std::string text(reinterpret_cast<const char *>(data) + 1, size - 1);
  try
  {
    switch (data[0] % 7)
    {
      case 0:
        for (double v : lfdrr::ParsePose(text, "--pose"))
        {
          Require(std::isfinite(v));
        }
        break;
      case 1:
        for (double v : lfdrr::ParseRange(text, "--range"))
        {
          Require(v > 0.0 && v <= 90.0);
        }
        break;
      case 2: {
        const std::size_t count = 1 + data[0] / 7 % 8;
        const auto        values = lfdrr::ParseNumbers(text, count, "--numbers");
        Require(values.size() == count);
        for (double v : values)
        {
          Require(std::isfinite(v));
        }
        break;
      }
      case 3:
        for (unsigned int v : lfdrr::ParseSize(text, "--size", 4096))
        {
          Require(v >= 1 && v <= 4096);
        }
        break;
      case 4: {
        const std::string ext = itk::ImageFileChecks::Extension(text);
        Require(ext.empty() || ext[0] == '.');
        break;
      }
      case 5:
        Require(!itk::OneLineDescription(text).empty());
        break;
      default: {
        // A thread count as CLI11 would hand it over: any int.
        const int threads = static_cast<int>(std::strtol(text.c_str(), nullptr, 10));
        Require(lfdrr::CheckThreads(threads, "--threads") == threads);
        break;
      }
    }
  }
  catch (const lfdrr::Error &)
  {}
  return 0;
}
