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
// lfdrr drr: renders a DRR from a CT by exact ray casting.
#include "lfdrrCommon.h"
#include "lfdrrCTRegionOptions.h"

#include "itkDRRBatchImageSource.h"
#include "itkLightFieldImageFilter.h"
#include "itkRTImageFile.h"
#include "itkRayCastDRRImageFilter.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <iostream>

namespace lfdrr
{
namespace
{
void
PrintTimes(const std::vector<double> & times, const itk::ProjectionGeometry & geometry, bool serial, int threads,
           const std::string & what, const std::string & output)
{
  const auto & size = geometry.GetDetectorSize();
  std::cout << std::fixed << std::setprecision(2) << "rendered " << size[0] << "x" << size[1] << " DRR " << what << " ("
            << (serial ? std::string("serial") : std::to_string(threads) + " threads") << ") in " << times.front()
            << " ms; written to " << output << std::endl;
  if (times.size() > 1)
  {
    const std::vector<double> steady(times.begin() + 1, times.end());
    double                    mean = 0, sq = 0;
    for (double t : steady)
    {
      mean += t / steady.size();
    }
    for (double t : steady)
    {
      sq += (t - mean) * (t - mean) / steady.size();
    }
    std::cout << "median render time: " << std::setprecision(3) << itk::LightFieldDRRMedian(steady) << " ms"
              << std::endl;
    std::cout << "mean render time: " << mean << " ms (sd " << std::sqrt(sq) << " ms, " << steady.size() << " renders)"
              << std::endl;
  }
}

void
WarnRaysOutside(itk::SizeValueType rays)
{
  if (rays > 0)
  {
    std::cerr << "lfdrr drr: warning: " << rays
              << " rays left the light slab; their pixels are 0 (was the slab computed for this detector?)"
              << std::endl;
  }
}

// The DRRs of every pose of the CSV, one slice each, by `projector`; timed for the rendering alone.
void
RenderBatch(itk::DRRBatchImageSource::ProjectorType * projector, const std::string & posesFile,
            const std::string & output)
{
  auto batch = itk::DRRBatchImageSource::New();
  batch->SetProjector(projector);
  batch->SetPoses(itk::DRRBatchImageSource::ReadPoses(posesFile));
  batch->SetStackCopies(itk::AtomicFileWriter::ReadBackCopies); // the stack is written and read back
  ShowProgress(batch, "rendering " + std::to_string(batch->GetPoses().size()) + " DRRs");
  batch->Update();
  WarnRaysOutside(batch->GetNumberOfRaysOutside());
  itk::AtomicFileWriter::WriteVolume(batch->GetOutput(), output);
  const double ms = 1000.0 * batch->GetRenderSeconds();
  const auto   n = batch->GetPoses().size();
  std::cout << std::fixed << std::setprecision(2) << "rendered " << n << " DRRs in " << ms << " ms ("
            << std::setprecision(0) << (ms > 0 ? 1000.0 * n / ms : 0.0) << " DRRs/s); written to " << output
            << std::endl;
  const auto & size = batch->GetOutput()->GetLargestPossibleRegion().GetSize();
  std::cout << std::setprecision(2) << "the stack (" << size[0] * size[1] * size[2] * 4.0 / 1048576.0
            << " MiB) was allocated in " << 1000.0 * batch->GetAllocationSeconds() << " ms" << std::endl;
}

void
RenderFromSlab(const std::string & path, const itk::ProjectionGeometry::Pointer & geometry, const PoseType & pose,
               int threads, bool serial, int repeat, const std::string & output, const itk::CTRegion & region)
{
  const auto slab = itk::LightSlabFileIO::Read(path, *geometry);
  slab->GetGeometry()->VerifyCTRegion(region, path, "--hu-min, --hu-max and --ct-box");
  ForOption("--pose", [&]() { slab->GetGeometry()->VerifyPose(pose); });
  auto filter = itk::LightFieldImageFilter<DRRImageType>::New();
  filter->SetInput(slab);
  filter->SetGeometry(geometry);
  filter->SetPose(pose);
  filter->SetNumberOfThreads(threads);
  filter->SetSerial(serial);
  const auto times = TimedUpdates(filter, repeat);
  WarnRaysOutside(filter->GetNumberOfRaysOutside());
  itk::AtomicFileWriter::WriteDRR(filter->GetOutput(), output, *geometry, "");
  PrintTimes(times, *geometry, serial, threads, "from the light slab", output);
}
} // namespace

void
AddDRRCommand(CLI::App & app)
{
  struct Options
  {
    std::string              ct;
    std::vector<std::string> slabs;
    std::vector<std::string> geometries;
    std::vector<std::string> outputs;
    std::string              pose = "0,0,0,0,0,0";
    std::string              poses;
    int                      threads = 0;
    bool                     serial = false;
    bool                     raw = false;
    double                   muWater = 0.02;
    int                      repeat = 1;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "drr",
    "Render a DRR: for each detector pixel, the radiological path of the ray from the source to the pixel "
    "centre through the CT moved by the pose; exact (Siddon-Jacobs) from a CT, or interpolated from a light "
    "slab (see 'lfdrr slab').");
  auto * ctOption =
    cmd->add_option("--ct", options->ct, "CT volume (MHA, NRRD, NIfTI, ... or a DICOM series folder), in HU");
  auto * slabOption =
    cmd->add_option("--slab", options->slabs, "Light slab (.nrrd) to render from instead of a CT; one per --geometry");
  ctOption->excludes(slabOption);
  cmd
    ->add_option("--geometry",
                 options->geometries,
                 "Projection geometry (JSON, see 'lfdrr geometry'); repeat it for several views of one pose, each "
                 "with its own --output (and --slab), paired by order")
    ->required();
  auto * poseOption =
    cmd
      ->add_option("--pose",
                   options->pose,
                   "Pose of the CT tx,ty,tz,rx,ry,rz (mm, degrees; rotation Rz*Ry*Rx about the isocenter)")
      ->capture_default_str();
  auto * posesOption = cmd->add_option(
    "--poses",
    options->poses,
    "CSV of poses tx,ty,tz,rx,ry,rz, one per line (a header line allowed): one 3-D image, slice k the DRR of pose k "
    "(output .mha/.nrrd/.nii/.nii.gz); prints 'rendered N DRRs in T ms (R DRRs/s)'");
  auto * threads = cmd->add_option("--threads", options->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--serial", options->serial, "Render on one thread without OpenMP (the paper's RC)");
  cmd->add_flag("--raw", options->raw, "Sum the stored voxel values instead of converting HU to attenuation");
  auto region = std::make_shared<CTRegionOptions>();
  region->Add(cmd);
  cmd->add_option("--mu-water", options->muWater, "Attenuation of water, 1/mm, for mu = mu_water (1 + HU/1000)")
    ->capture_default_str()
    ->check(FiniteRange(itk::LightFieldDRRMinimumWaterAttenuation, itk::LightFieldDRRMaximumWaterAttenuation));
  cmd
    ->add_option(
      "--repeat", options->repeat, "Render N times in-process and print 'median render time: <ms> ms' (benchmarking)")
    ->capture_default_str()
    ->check(CLI::Range(1, 100000));
  cmd
    ->add_option("-o,--output",
                 options->outputs,
                 "Output DRR: .mha/.nrrd/.nii/.nii.gz hold the float path integrals; .dcm a DICOM RT Image of them "
                 "(16-bit with rescale slope and intercept, the geometry in its tags); .png/.tif a rescaled view; one "
                 "per --geometry")
    ->required();
  cmd->callback([options, threads, ctOption, slabOption, posesOption, poseOption, region]() {
    const auto ctRegion = region->Region(options->ct);
    if ((ctOption->count() > 0) == (slabOption->count() > 0))
    {
      throw Error("--ct or --slab is required");
    }
    const bool batch = posesOption->count() > 0;
    if (batch && poseOption->count() > 0)
    {
      throw Error("--poses: give the poses in the file or one --pose, not both");
    }
    if (batch && (options->repeat != 1 || options->serial))
    {
      throw Error("--poses: renders each pose once, one per thread (no --repeat, no --serial)");
    }
    const std::size_t views = options->geometries.size();
    auto              paired = [views](std::size_t given, const std::string & option) {
      if (given != views)
      {
        throw Error(option + ": given " + std::to_string(given) + " times for " + std::to_string(views) +
                    " --geometry; repeated options pair by order, one per view");
      }
    };
    paired(options->outputs.size(), "--output");
    if (slabOption->count() > 0)
    {
      paired(options->slabs.size(), "--slab");
    }
    const std::vector<std::string> formats =
      batch ? itk::AtomicFileWriter::VolumeExtensions() : itk::AtomicFileWriter::DRRExtensions(true);
    for (std::size_t k = 0; k < views; ++k)
    {
      CheckOutputPath(options->outputs[k], formats, "--output");
      for (std::size_t j = 0; j < k; ++j)
      {
        if (options->outputs[j] == options->outputs[k])
        {
          throw Error("--output: views " + std::to_string(j + 1) + " and " + std::to_string(k + 1) +
                      " are both written to " + options->outputs[k] + "; give each view its own file");
        }
      }
    }
    const auto pose = ParsePose(options->pose, "--pose");
    const int  nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(options->threads, "--threads") : 0);
    std::vector<itk::ProjectionGeometry::Pointer> geometries;
    std::vector<const itk::ProjectionGeometry *>  list;
    for (const auto & path : options->geometries)
    {
      geometries.push_back(itk::RadiographReader::ReadGeometry(path));
      list.push_back(geometries.back().GetPointer());
    }
    ForOption("--geometry", [&]() { itk::ProjectionGeometry::VerifyViews(list); });
    for (std::size_t k = 0; k < views; ++k)
    {
      if (itk::ImageFileChecks::Extension(options->outputs[k]) == ".dcm")
      {
        ForOption("--output " + options->outputs[k], [&]() { itk::RTImageFile::Express(*geometries[k]); });
      }
    }
    if (!options->slabs.empty())
    {
      for (std::size_t k = 0; k < views; ++k)
      {
        if (batch)
        {
          auto       filter = itk::LightFieldImageFilter<DRRImageType>::New();
          const auto slab = itk::LightSlabFileIO::Read(options->slabs[k], *geometries[k]);
          slab->GetGeometry()->VerifyCTRegion(ctRegion, options->slabs[k], "--hu-min, --hu-max and --ct-box");
          filter->SetInput(slab);
          filter->SetGeometry(geometries[k]);
          filter->SetNumberOfThreads(nThreads);
          RenderBatch(filter, options->poses, options->outputs[k]);
        }
        else
        {
          RenderFromSlab(options->slabs[k],
                         geometries[k],
                         pose,
                         nThreads,
                         options->serial,
                         options->repeat,
                         options->outputs[k],
                         ctRegion);
        }
      }
      return;
    }
    const auto ct = itk::CTVolumeReader::Read(options->ct);
    ctRegion.Verify(ct);
    for (std::size_t k = 0; k < views; ++k)
    {
      ForOption("--geometry " + options->geometries[k],
                [&]() { geometries[k]->VerifyIsocenterInside(ct, options->ct); }); // named here; the filter checks too
    }

    // One filter for every view: the CT's weights are computed once.
    auto filter = itk::RayCastDRRImageFilter<CTImageType, DRRImageType>::New();
    filter->SetInput(ct);
    filter->SetPose(pose);
    filter->SetNumberOfThreads(nThreads);
    filter->SetSerial(options->serial);
    filter->SetConvertHUToAttenuation(!options->raw);
    filter->SetWaterAttenuation(options->muWater);
    filter->SetSumStoredValues(options->raw);
    filter->SetCTRegion(ctRegion);
    for (std::size_t k = 0; k < views; ++k)
    {
      filter->SetGeometry(geometries[k]);
      if (batch)
      {
        RenderBatch(filter, options->poses, options->outputs[k]);
        continue;
      }
      filter->RemoveAllObservers();
      ShowProgress(filter, views > 1 ? "rendering view " + std::to_string(k + 1) : std::string("rendering"));
      const auto times = TimedUpdates(filter, options->repeat);
      itk::AtomicFileWriter::WriteDRR(filter->GetOutput(), options->outputs[k], *geometries[k], options->ct);
      PrintTimes(times, *geometries[k], options->serial, nThreads, "by ray casting", options->outputs[k]);
    }
  });
}
} // namespace lfdrr
