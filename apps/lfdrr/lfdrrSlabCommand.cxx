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
// lfdrr slab: computes a light slab from a CT for a projection geometry and a pose range.
#include "lfdrrCommon.h"
#include "lfdrrCTRegionOptions.h"

#include "itkLightSlabImageFilter.h"

#include <iomanip>
#include <iostream>

namespace lfdrr
{
void
AddSlabCommand(CLI::App & app)
{
  struct Options
  {
    std::string ct;
    std::string geometry;
    std::string range = "5,5,5,5,5,5";
    std::string focalSize = "auto";
    std::string imageSize = "256x256";
    double      virtualPlane = 0.0;
    int         threads = 0;
    bool        raw = false;
    double      muWater = 0.02;
    bool        dryRun = false;
    std::string output;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "slab",
    "Compute a light slab: the exact radiological paths of the rays through a grid of focal-plane (u, v) and "
    "virtual-image-plane (s, t) samples, sized so that every ray of every DRR of the geometry for a pose in the "
    "range falls inside it. Written as NRRD with the slab geometry in its header.");
  cmd->add_option("--ct", options->ct, "CT volume (file or DICOM series folder), in HU")->required();
  cmd->add_option("--geometry", options->geometry, "Projection geometry (JSON) of the DRRs to render")->required();
  cmd->add_option("--range", options->range, "Pose range +/- tx,ty,tz,rx,ry,rz (mm, degrees) the slab must cover")
    ->capture_default_str();
  cmd
    ->add_option("--focal-size",
                 options->focalSize,
                 "Focal-plane samples NUxNV, or auto: spacing at most 12 mm, 32 to 64 per side (32x32 for +/-5 mm / "
                 "5 deg, more for wider ranges)")
    ->capture_default_str();
  cmd->add_option("--image-size", options->imageSize, "Virtual-image-plane samples NSxNT")->capture_default_str();
  cmd->add_option("--virtual-plane",
                  options->virtualPlane,
                  "Distance of the virtual image plane from the source, mm (default: through the isocenter)");
  auto * threads = cmd->add_option("--threads", options->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--raw", options->raw, "Sum the stored voxel values instead of converting HU to attenuation");
  cmd->add_option("--mu-water", options->muWater, "Attenuation of water, 1/mm")
    ->capture_default_str()
    ->check(FiniteRange(itk::LightFieldDRRMinimumWaterAttenuation, itk::LightFieldDRRMaximumWaterAttenuation));
  auto region = std::make_shared<CTRegionOptions>();
  region->Add(cmd);
  cmd->add_flag("--dry-run", options->dryRun, "Print the planes, sample spacings and memory; compute nothing");
  cmd->add_option("-o,--output", options->output, "Output slab (.nrrd)")->required();
  cmd->callback([options, threads, region]() {
    CheckOutputPath(options->output, { ".nrrd" }, "--output");
    const auto ctRegion = region->Region(options->ct);
    const auto range = ParseRange(options->range, "--range");
    const bool autoFocal = options->focalSize == "auto";
    const auto focal =
      autoFocal ? std::array<unsigned int, 2>{ { 0, 0 } } : ParseSize(options->focalSize, "--focal-size", 4096);
    const auto image = ParseSize(options->imageSize, "--image-size", 4096);
    if ((!autoFocal && (focal[0] < 2 || focal[1] < 2)) || image[0] < 2 || image[1] < 2)
    {
      throw Error("--focal-size and --image-size need at least 2 samples per side");
    }
    const int nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(options->threads, "--threads") : 0);
    const auto geometry = itk::RadiographReader::ReadGeometry(options->geometry);
    const auto ct = itk::CTVolumeReader::Read(options->ct);
    ForOption("--geometry " + options->geometry,
              [&]() { geometry->VerifyIsocenterInside(ct, options->ct); }); // named here; Fit checks too
    ctRegion.Verify(ct);
    auto slabGeometry = itk::LightSlabGeometry::New();
    slabGeometry->Fit(*geometry, ct, range, focal[0], focal[1], image[0], image[1], options->virtualPlane);
    slabGeometry->SetConvertHUToAttenuation(!options->raw);
    slabGeometry->SetWaterAttenuation(options->muWater);
    const auto available = itk::LightSlab::AvailableMemory();
    if (options->dryRun)
    {
      std::cout << slabGeometry->Describe() << "\nmemory available: " << available / (1024 * 1024) << " MiB"
                << std::endl;
      return;
    }
    auto filter = itk::LightSlabImageFilter<CTImageType>::New();
    filter->SetInput(ct);
    filter->SetSlabGeometry(slabGeometry);
    filter->SetCTRegion(ctRegion);
    filter->SetNumberOfThreads(nThreads);
    ShowProgress(filter, "computing the light slab");
    const auto start = std::chrono::steady_clock::now();
    filter->Update();
    const double ms = MillisecondsSince(start);
    itk::LightSlabFileIO::Write(*filter->GetSlab(), options->output);
    const auto & n = slabGeometry->GetSize();
    std::cout << std::fixed << std::setprecision(2) << "light slab " << n[0] << "x" << n[1] << " x " << n[2] << "x"
              << n[3] << " (" << slabGeometry->GetNumberOfBytes() / (1024.0 * 1024.0) << " MiB) computed in "
              << ms / 1000.0 << " s with " << nThreads << " threads; written to " << options->output << std::endl;
  });
}
} // namespace lfdrr
