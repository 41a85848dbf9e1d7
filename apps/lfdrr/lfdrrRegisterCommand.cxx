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
// lfdrr register: finds the pose of the CT from one radiograph (2D-3D registration).
#include "lfdrrCommon.h"

#include "itkCommand.h"
#include "itkRadiographRegistration.h"


#include <fstream>
#include <iomanip>
#include <iostream>

namespace lfdrr
{
namespace
{
// PR and DRR side by side in a checkerboard of 16-pixel squares, each rescaled to 8 bits.
DRRImageType::Pointer
Checkerboard(const DRRImageType * a, const DRRImageType * b)
{
  auto out = DRRImageType::New();
  out->CopyInformation(a);
  out->SetRegions(a->GetLargestPossibleRegion());
  out->Allocate();
  const auto   size = a->GetLargestPossibleRegion().GetSize();
  const auto   n = size[0] * size[1];
  auto         range = [n](const float * p) { return std::minmax_element(p, p + n); };
  const auto   ra = range(a->GetBufferPointer());
  const auto   rb = range(b->GetBufferPointer());
  const double wa = std::max(1e-12, double(*ra.second - *ra.first)),
               wb = std::max(1e-12, double(*rb.second - *rb.first));
  for (unsigned int j = 0; j < size[1]; ++j)
  {
    for (unsigned int i = 0; i < size[0]; ++i)
    {
      const std::size_t k = j * size[0] + i;
      const bool        first = ((i / 16) + (j / 16)) % 2 == 0;
      out->GetBufferPointer()[k] = static_cast<float>(first ? (a->GetBufferPointer()[k] - *ra.first) / wa
                                                            : (b->GetBufferPointer()[k] - *rb.first) / wb);
    }
  }
  return out;
}
} // namespace

void
AddRegisterCommand(CLI::App & app)
{
  struct Options
  {
    std::string xray;
    std::string geometry;
    std::string ct;
    std::string slab;
    std::string metric = "mi";
    std::string init = "0,0,0,0,0,0";
    std::string range = "5,5,5,5,5,5";
    int         threads = 0;
    // The Powell settings and correction rounds, bound to their options; metric, poses and threads are parsed in.
    itk::RadiographRegistration::Settings settings;
    std::string                           output;
    std::string                           drrOut;
    std::string                           overlay;
    std::string                           truePose;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "register",
    "Find the pose of the CT from one radiograph: Powell's method on MI or CC between the radiograph and DRRs "
    "(from a light slab, or ray cast through the CT), within +/- the range of the nominal pose.");
  cmd
    ->add_option("--xray",
                 options->xray,
                 "The radiograph: a 2-D image ITK reads (PNG, TIFF, MHA, DICOM), on the "
                 "geometry's detector grid")
    ->required();
  cmd->add_option("--geometry", options->geometry, "Projection geometry of the radiograph (JSON)")->required();
  auto * ct = cmd->add_option(
    "--ct", options->ct, "CT volume: register with exact ray-cast DRRs; with --slab, correct the light field by them");
  auto * slab = cmd->add_option("--slab", options->slab, "Light slab (.nrrd): register with light-field DRRs");
  cmd
    ->add_option("--corrections",
                 options->settings.numberOfCorrections,
                 "With --ct and --slab: ray-cast correction rounds, at most")
    ->capture_default_str()
    ->check(CLI::Range(0u, 20u));
  cmd->add_option("--metric", options->metric, "Similarity: mi (mutual information) or cc (correlation coefficient)")
    ->capture_default_str()
    ->check(CLI::IsMember({ "mi", "cc" }));
  cmd->add_option("--init", options->init, "Initial pose tx,ty,tz,rx,ry,rz (mm, degrees), inside the range")
    ->capture_default_str();
  cmd->add_option("--range", options->range, "Pose range +/- per axis (mm, degrees); at most the slab's")
    ->capture_default_str();
  auto * threads = cmd->add_option("--threads", options->threads, "OpenMP threads for the DRRs (default: all cores)");
  cmd->add_option("--step-tolerance", options->settings.stepTolerance, "Powell's line tolerance, mm or degrees")
    ->capture_default_str()
    ->check(FiniteRange(1e-6, 10.0));
  cmd->add_option("--max-iterations", options->settings.maximumIterations, "Powell iterations at most")
    ->capture_default_str()
    ->check(CLI::Range(1u, 10000u));
  cmd
    ->add_option(
      "-o,--output", options->output, "Result (.json): pose, metric, method, cost, evaluations, iterations, seconds")
    ->required();
  cmd->add_option("--drr-out", options->drrOut, "Write the DRR at the found pose (.png, .mha, ...)");
  cmd->add_option("--overlay", options->overlay, "Write the radiograph and the final DRR as a checkerboard (.png)");
  cmd->add_option("--true-pose",
                  options->truePose,
                  "The known pose of a test radiograph: prints and stores the total error xi (percent of the range)");
  cmd->callback([options, threads, ct, slab]() {
    if (ct->count() + slab->count() == 0)
    {
      throw Error("--ct or --slab is required");
    }
    CheckOutputPath(options->output, { ".json" }, "--output");
    const std::vector<std::string> images = { ".mha", ".nrrd", ".nii", ".nii.gz", ".png", ".tif", ".tiff" };
    if (!options->drrOut.empty())
    {
      CheckOutputPath(options->drrOut, images, "--drr-out");
    }
    if (!options->overlay.empty())
    {
      CheckOutputPath(options->overlay, { ".png" }, "--overlay");
    }
    const auto init = ParsePose(options->init, "--init");
    const auto range = ParseRange(options->range, "--range");
    ForOption("--init", [&]() { itk::LightSlabGeometry::VerifyPoseInRange(init, range); });
    const bool known = !options->truePose.empty();
    const auto truth = known ? ParsePose(options->truePose, "--true-pose") : PoseType{};
    const int  nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(options->threads, "--threads") : 0);
    const auto geometry = itk::ProjectionGeometry::Read(options->geometry);
    const auto radiograph = itk::RadiographReader::Read(options->xray);
    itk::RadiographReader::CheckForGeometry(radiograph, *geometry, options->xray);
    auto registration = itk::RadiographRegistration::New();
    registration->SetGeometry(geometry);
    registration->SetRadiograph(radiograph);
    if (!options->slab.empty())
    {
      const auto s = itk::LightSlab::Read(options->slab, *geometry);
      ForOption("--range", [&]() { s->GetGeometry()->VerifyRange(range); });
      registration->SetSlab(s);
      registration->SetSlabName(options->slab);
    }
    if (!options->ct.empty())
    {
      registration->SetCT(itk::CTVolumeReader::Read(options->ct));
      registration->SetCTName(options->ct);
    }
    auto settings = options->settings;
    settings.similarity = itk::DRRImageToImageMetricEnums::FromShortName(options->metric);
    settings.initialPose = init;
    settings.range = range;
    settings.numberOfThreads = nThreads;
    registration->SetSettings(settings);
    auto * optimizer = registration->GetOptimizer();
    optimizer->AddObserver(itk::IterationEvent(), [optimizer](const itk::EventObject &) {
      std::cout << "iteration " << optimizer->GetCurrentIteration() << ": cost " << std::setprecision(6)
                << optimizer->GetCurrentCost() << std::endl;
    });
    registration->Update();
    const auto & pose = registration->GetPose();
    itk::AtomicFileWriter::WriteText(options->output, registration->GetResultAsJSON(known ? &truth : nullptr));
    if (!options->drrOut.empty())
    {
      itk::AtomicFileWriter::WriteDRR(registration->GetFinalDRR(), options->drrOut);
    }
    if (!options->overlay.empty())
    {
      itk::AtomicFileWriter::WriteDRR(Checkerboard(radiograph, registration->GetFinalDRR()), options->overlay);
    }
    std::cout << std::fixed << std::setprecision(3) << "pose " << pose[0] << "," << pose[1] << "," << pose[2] << ","
              << pose[3] << "," << pose[4] << "," << pose[5] << " (mm, degrees) found in " << registration->GetSeconds()
              << " s, " << registration->GetNumberOfEvaluations() << " DRRs; written to " << options->output
              << std::endl;
    if (known)
    {
      std::cout << "true pose " << truth[0] << "," << truth[1] << "," << truth[2] << "," << truth[3] << "," << truth[4]
                << "," << truth[5]
                << "; total error xi = " << itk::RadiographRegistration::TotalError(truth, pose, range) << " %"
                << std::endl;
    }
  });
}
} // namespace lfdrr
