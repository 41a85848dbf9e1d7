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
#ifndef lfdrrCTRegionOptions_h
#define lfdrrCTRegionOptions_h

#include "itkCTRegion.h"
#include "itkRTStructureSetFile.h"

#include <CLI/CLI.hpp>
#include <limits>
#include <memory>
#include <string>

namespace lfdrr
{
/** The options of the part of the CT used (itk::CTRegion), shared by drr, slab and register: they only parse;
 * the library checks (CTRegion::Verify). */
struct CTRegionOptions
{
  double      huMin{ -std::numeric_limits<double>::infinity() };
  double      huMax{ std::numeric_limits<double>::infinity() };
  std::string box;
  std::string boxMode{ "shadow" };
  double      boxTaper{ 0.0 };
  std::string structure; //!< RTSTRUCT.dcm:NAME, the box about the structure's contours instead of --ct-box
  double      margin{ itk::RTStructureSetFile::DefaultMargin };

  void
  Add(CLI::App * cmd)
  {
    cmd->add_option("--hu-min", huMin, "Voxels below this value (HU) do not attenuate (e.g. 200: bone only)");
    cmd->add_option("--hu-max", huMax, "Voxels above this value (HU) do not attenuate");
    auto * boxOption = cmd->add_option(
      "--ct-box", box, "X0,Y0,Z0,X1,Y1,Z1: the part of the CT used (world mm, the CT's frame; voxel centres inside)");
    auto * structureOption =
      cmd
        ->add_option("--structure",
                     structure,
                     "RTSTRUCT.dcm:NAME: the --ct-box about the contours of the structure NAME of a DICOM RT Structure "
                     "Set (of the CT's Frame of Reference where both name one), --margin mm wider on every side")
        ->excludes(boxOption);
    cmd->add_option("--margin", margin, "mm added on every side of --structure's box")
      ->capture_default_str()
      ->needs(structureOption);
    cmd
      ->add_option("--box-mode",
                   boxMode,
                   "shadow (default): rays integrate the whole (windowed) CT, the box chooses the pixels compared; "
                   "inside: rays integrate the box only")
      ->capture_default_str();
    cmd
      ->add_option("--box-taper",
                   boxTaper,
                   "MM: with --box-mode inside, each voxel's weight falls smoothly from 1 to 0 over the last MM "
                   "before the box's faces, so that the faces cut no edge into the DRR (0: a hard cut)")
      ->capture_default_str();
  }

  /** The region the options give, --structure's box read with the Frame of Reference of the CT at `ctPath` (none
   * checked where empty or not DICOM); throws one line naming the option or the file (CTRegion::Verify,
   * RTStructureSetFile::ReadBoxForCT). */
  itk::CTRegion
  Region(const std::string & ctPath = "") const
  {
    itk::CTRegion region;
    region.HUMin = huMin;
    region.HUMax = huMax;
    if (!box.empty())
    {
      region.HasBox = true;
      region.Box = itk::CTRegion::ParseBox(box, "--ct-box");
    }
    if (!structure.empty())
    {
      const auto [file, name] = itk::RTStructureSetFile::SplitFileAndName(structure, "--structure");
      region.HasBox = true;
      region.Box = itk::RTStructureSetFile::ReadBoxForCT(file, name, margin, ctPath).ToArray();
    }
    region.BoxMode = itk::CTRegion::ParseBoxMode(boxMode, "--box-mode");
    region.BoxTaper = boxTaper;
    region.Verify();
    return region;
  }
};
} // namespace lfdrr

#endif
