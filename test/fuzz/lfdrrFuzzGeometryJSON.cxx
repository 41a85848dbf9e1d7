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
// libFuzzer target: the geometry JSON reader. Any text is either refused with an ITK exception or gives a
// geometry that validates and survives a round trip through its own JSON.
#include "itkProjectionGeometry.h"

#include <cstdint>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  auto              geometry = itk::ProjectionGeometry::New();
  try
  {
    geometry->FromJSONString(text, "fuzz.json");
  }
  catch (const itk::ExceptionObject &)
  {
    return 0;
  }
  // Accepted: it must validate, and write JSON that reads back.
  geometry->Validate();
  auto again = itk::ProjectionGeometry::New();
  again->FromJSONString(geometry->ToJSONString(), "round trip");
  return 0;
}
