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
#ifndef lightfielddrrCTRegion_h
#define lightfielddrrCTRegion_h

#include "itkCTRegion.h"
#include "lightfielddrrPython.h"

#include <optional>
#include <string>
#include <vector>

namespace lightfielddrr
{
/** The CT region of the keyword arguments hu_min, hu_max, ct_box (six numbers x0, y0, z0, x1, y1, z1; mm) and
 * box_mode ("shadow" or "inside") and box_taper (mm), as the tool's --hu-min, --hu-max, --ct-box, --box-mode and
 * --box-taper; the library checks them (itk::CTRegion::Verify, whose messages name the tool's options). */
inline itk::CTRegion
MakeCTRegion(const std::optional<double> & huMin, const std::optional<double> & huMax,
             const std::optional<std::vector<double>> & box, const std::string & boxMode, double boxTaper = 0.0)
{
  itk::CTRegion region;
  if (huMin)
  {
    region.HUMin = *huMin;
  }
  if (huMax)
  {
    region.HUMax = *huMax;
  }
  if (box)
  {
    if (box->size() != 6)
    {
      throw Error("ct_box: expected 6 numbers (x0, y0, z0, x1, y1, z1; mm), got " + std::to_string(box->size()));
    }
    region.HasBox = true;
    std::copy(box->begin(), box->end(), region.Box.begin());
  }
  region.BoxMode = itk::CTRegion::ParseBoxMode(boxMode, "box_mode");
  region.BoxTaper = boxTaper;
  region.Verify();
  return region;
}
} // namespace lightfielddrr

#endif
