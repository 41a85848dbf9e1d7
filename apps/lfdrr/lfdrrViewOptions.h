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
#ifndef lfdrrViewOptions_h
#define lfdrrViewOptions_h

#include "lfdrrCommon.h"

#include "itkLightSlabFileIO.h"
#include "itkRadiographPreparation.h"
#include "itkRadiographReader.h"
#include "itkRadiographRegistration.h"

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace lfdrr
{
/** The options of the views, one per view and paired by order, shared by register and track: --xray, --geometry
 * (AddXrays: what an --xray is differs) and --slab, --mask, --roi, --weight (AddPerView), --whole-slab (AddWholeSlabs).
 * They only parse and pair; the library reads and checks. */
struct ViewOptions
{
  std::vector<std::string> xrays, geometries, slabs, wholeSlabs, masks, rois;
  std::vector<double>      weights;
  CLI::Option *            slabOption{ nullptr };

  /** --xray and --geometry, described by the command; returns --xray. */
  CLI::Option *
  AddXrays(CLI::App * cmd, const std::string & xray, const std::string & geometry)
  {
    auto * option = cmd->add_option("--xray", xrays, xray)->take_all();
    cmd->add_option("--geometry", geometries, geometry)->take_all();
    return option;
  }

  void
  AddPerView(CLI::App * cmd)
  {
    slabOption = cmd->add_option("--slab", slabs, "Light slab (.nrrd) of each view: light-field DRRs")->take_all();
    cmd
      ->add_option(
        "--mask",
        masks,
        "Mask of each view (a 2-D image on its detector grid): non-zero pixels are compared, zero ones left out")
      ->take_all();
    cmd
      ->add_option(
        "--roi", rois, "Region of each view compared, in pixels: a rectangle x0,y0,x1,y1 or a polygon x,y;x,y;x,y")
      ->take_all();
    cmd->add_option("--weight", weights, "Weight of each view in the mean of the similarities (default 1)")
      ->take_all()
      ->check(FiniteRange(1e-6, 1e6));
  }

  /** --whole-slab (register: the slabs of the first registration, --whole-ct-first). */
  void
  AddWholeSlabs(CLI::App * cmd)
  {
    cmd
      ->add_option("--whole-slab",
                   wholeSlabs,
                   "Light slab (.nrrd) of the whole CT (no --hu-min, --hu-max, --ct-box) of each view: the DRRs of "
                   "the first registration (--whole-ct-first)")
      ->take_all();
  }

  /** Refuses more views than a registration takes (CheckCount) and per-view options given neither once per view nor
   * (where optional) not at all; `geometryOptional`: --geometry may be left out (DICOM RT Images carry theirs). */
  void
  CheckPaired(std::size_t views, const std::string & viewOption, bool geometryOptional) const
  {
    CheckCount(views, viewOption);
    Paired(views, viewOption, geometries.size(), "--geometry", geometryOptional);
    Paired(views, viewOption, slabs.size(), "--slab", true);
    Paired(views, viewOption, wholeSlabs.size(), "--whole-slab", true);
    Paired(views, viewOption, masks.size(), "--mask", true);
    Paired(views, viewOption, rois.size(), "--roi", true);
    Paired(views, viewOption, weights.size(), "--weight", true);
  }

  /** View k's slab (checked against `range`), mask, region and weight, where given. */
  void
  FillView(itk::RadiographRegistration::View & view, std::size_t k,
           const itk::ProjectionGeometry::PoseType & range) const
  {
    if (!masks.empty())
    {
      view.mask = itk::RadiographReader::ReadMask(masks[k]);
      view.maskName = masks[k];
    }
    if (!rois.empty())
    {
      view.roi = itk::RadiographPreparation::ParseROI(rois[k], "--roi");
    }
    if (!weights.empty())
    {
      view.weight = weights[k];
    }
    const auto read = [&](const std::string & file) {
      const auto s = itk::LightSlabFileIO::Read(file, *view.geometry);
      ForOption("--range", [&]() { s->GetGeometry()->VerifyRange(range); });
      return s;
    };
    if (!slabs.empty())
    {
      view.slab = read(slabs[k]);
      view.slabName = slabs[k];
    }
    if (!wholeSlabs.empty())
    {
      view.wholeSlab = read(wholeSlabs[k]);
      view.wholeSlabName = wholeSlabs[k];
    }
  }

  /** At most as many views as a registration takes. */
  static void
  CheckCount(std::size_t views, const std::string & viewOption)
  {
    const auto maximum = itk::RadiographRegistration::MultiViewMetricType::MaximumNumberOfViews;
    if (views > maximum)
    {
      throw Error(viewOption + ": at most " + std::to_string(maximum) + " views, not " + std::to_string(views));
    }
  }

  /** `given` of `option` for `views` views: one per view, or (optional) none. */
  static void
  Paired(std::size_t views, const std::string & viewOption, std::size_t given, const std::string & option,
         bool optional)
  {
    if (given != views && !(optional && given == 0))
    {
      throw Error(option + ": given " + std::to_string(given) + " times for " + std::to_string(views) + " " +
                  viewOption + "; repeated options pair by order, one per view" + (optional ? " (or none)" : ""));
    }
  }
};
} // namespace lfdrr

#endif
