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
// lfdrr track: registers a cine, frame set after frame set, each from the last good pose (RegistrationTracker):
// from folders of frames, or (--stream) from frame sets named on standard input as they are acquired.
#include "lfdrrCommon.h"
#include "lfdrrViewOptions.h"

#include "itkRegistrationTracker.h"
#include "itkTrackingStream.h"

#include <iomanip>
#include <iostream>

namespace lfdrr
{
void
AddTrackCommand(CLI::App & app)
{
  struct Options : ViewOptions
  {
    std::string ct;
    std::string metric = itk::RegistrationTracker::DefaultMetricName;
    std::string xrayType = "line-integral";
    double      i0 = 0.0;
    std::string collimator = "on";
    std::string start = "0,0,0,0,0,0";
    std::string range = "5,5,5,5,5,5";
    std::string jump;
    std::string pyramid = "1";
    std::string tolerance = "2,1";
    bool        noPrediction = false;
    bool        stream = false;
    int         threads = 0;
    std::string output;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "track",
    "Track a cine: one folder of frames per view (taken in file-name order, the same count in each), or with --stream "
    "frame sets read from standard input as they come; each frame set registered from the last good pose with "
    "settings for small steps; a frame whose answer jumps, reaches the range's limit or is weak is flagged and the "
    "next one starts from the last good pose. Repeated options pair by order.");
  options->AddXrays(cmd,
                    "A folder of frames of one view (2-D images ITK reads); repeat per view",
                    "Projection geometry (JSON or DICOM RT Image) of each view, in the order of --xray (with "
                    "--stream, of the paths on each line)");
  auto * ct = cmd->add_option("--ct", options->ct, "CT volume: without --slab, track with exact ray-cast DRRs");
  options->AddPerView(cmd);
  cmd->add_flag("--stream",
                options->stream,
                "Read the frame sets from standard input instead of --xray folders: one line per frame set, the "
                "frame file of each view in the order of --geometry separated by a tab (one path per line with one "
                "view; empty lines skipped), each registered as it arrives and its CSV row printed on standard "
                "output (the header first), flushed, until the end of the input");
  cmd
    ->add_option("--xray-type",
                 options->xrayType,
                 "What the frames' pixels are: line-integral (-ln(I/I0)) or intensity (as a detector records them)")
    ->capture_default_str()
    ->check(CLI::IsMember({ "line-integral", "intensity" }));
  cmd->add_option("--i0", options->i0, "With --xray-type intensity: I0; 0 (default) estimates it per frame")
    ->check(FiniteRange(0.0, 1e30));
  cmd->add_option("--collimator", options->collimator, "Find collimated borders and leave them out: on or off")
    ->capture_default_str()
    ->check(CLI::IsMember({ "on", "off" }));
  cmd->add_option("--metric", options->metric, "Similarity: " + MeasureNames() + "; or two joined by '+'")
    ->capture_default_str();
  cmd->add_option("--start-pose", options->start, "The first frame's start tx,ty,tz,rx,ry,rz (mm, degrees)")
    ->capture_default_str();
  cmd->add_option("--range", options->range, "Pose range +/- per axis (mm, degrees); at most the slabs'")
    ->capture_default_str();
  cmd->add_option("--jump",
                  options->jump,
                  "MM,DEGREES: a frame whose answer moves more than this from the last good pose is flagged (default " +
                    std::to_string(itk::RegistrationTracker::DefaultJumpMm).substr(0, 3) + "," +
                    std::to_string(itk::RegistrationTracker::DefaultJumpDegrees).substr(0, 3) + ")");
  cmd->add_option("--pyramid", options->pyramid, "Image pyramid: binning factors coarse to fine ending in 1")
    ->capture_default_str();
  cmd->add_flag("--no-prediction",
                options->noPrediction,
                "Start each frame from the last good pose, not from the constant-velocity prediction of the last two "
                "good frames");
  cmd->add_option("--tolerance", options->tolerance, "Couch correction tolerance MM,DEGREES")->capture_default_str();
  auto * threads = cmd->add_option("--threads", options->threads, "OpenMP threads for the DRRs (default: all cores)");
  cmd->add_option("-o,--output",
                  options->output,
                  "Track (.csv): frame,tx,ty,tz,rx,ry,rz,seconds,status and the couch readout, one row a frame "
                  "(required without --stream; with it, written at the end)");
  cmd->callback([options, threads, ct]() {
    if (options->stream && !options->xrays.empty())
    {
      throw Error("--xray: not with --stream (the frames are named on standard input)");
    }
    if (!options->stream && options->xrays.empty())
    {
      throw Error("--xray: a folder of frames per view is required (or --stream)");
    }
    if (options->stream && options->geometries.empty())
    {
      throw Error("--geometry: one per view is required with --stream");
    }
    const std::size_t views = options->stream ? options->geometries.size() : options->xrays.size();
    options->CheckPaired(views, options->stream ? "--geometry" : "--xray", false);
    if (options->slabOption->count() == 0 && ct->count() == 0)
    {
      throw Error("--slab or --ct is required");
    }
    if (options->output.empty() && !options->stream)
    {
      throw Error("--output: the track (.csv) is required (or --stream: its rows on standard output)");
    }
    if (!options->output.empty())
    {
      CheckOutputPath(options->output, { ".csv" }, "--output");
    }
    std::vector<std::vector<std::string>> frames;
    if (!options->stream)
    {
      frames = ForOption("--xray", [&]() { return itk::RegistrationTracker::ListFrames(options->xrays); });
    }
    const auto range = ParseRange(options->range, "--range");
    const auto start = ParsePose(options->start, "--start-pose");
    ForOption("--start-pose", [&]() { itk::LightSlabGeometry::VerifyPoseInRange(start, range); });
    const auto tolerance = ParseNumbers(options->tolerance, 2, "--tolerance");
    ForOption("--tolerance",
              [&]() { itk::PatientPosition::VerifyTolerance(tolerance[0], tolerance[1], "the tolerance"); });
    auto tracker = itk::RegistrationTracker::New();
    if (!options->jump.empty())
    {
      const auto jump = ParseNumbers(options->jump, 2, "--jump");
      ForOption("--jump", [&]() { tracker->SetJumpThreshold(jump[0], jump[1]); });
    }
    itk::RegistrationSettings settings;
    ForOption("--metric", [&]() {
      itk::RadiographRegistration::ParseMetricName(options->metric, settings.similarity, settings.refinementSimilarity);
    });
    ForOption("--pyramid",
              [&]() { settings.shrinkFactors = itk::RadiographRegistration::ParseShrinkFactors(options->pyramid); });
    if (options->i0 > 0.0 && options->xrayType != "intensity")
    {
      throw Error("--i0: only with --xray-type intensity");
    }
    settings.initialPose = start;
    settings.range = range;
    settings.numberOfThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(options->threads, "--threads") : 0);
    settings.radiograph = itk::RadiographRegistrationEnums::RadiographFromShortName(options->xrayType);
    settings.i0 = options->i0;
    settings.collimator = options->collimator == "on";
    settings.couchToleranceMm = tolerance[0];
    settings.couchToleranceDegrees = tolerance[1];
    // The slabs, masks and the CT are read once, before the first frame.
    std::vector<itk::ProjectionGeometry::Pointer> geometries;
    for (std::size_t k = 0; k < views; ++k)
    {
      itk::RadiographRegistration::View view;
      geometries.push_back(itk::RadiographReader::ReadGeometry(options->geometries[k]));
      view.geometry = geometries.back();
      options->FillView(view, k, range);
      tracker->AddView(view);
    }
    if (!options->ct.empty() && options->slabs.empty())
    {
      tracker->SetCT(itk::CTVolumeReader::Read(options->ct));
    }
    tracker->SetPrediction(!options->noPrediction);
    tracker->SetSettings(itk::RegistrationTracker::MakeTrackingSettings(settings));
    // The next frame set's paths: the folders' f-th files, or the stream's next line (TrackingStream's rule).
    unsigned int lines = 0;
    const auto   next = [&](std::size_t f, std::vector<std::string> & paths) {
      if (options->stream)
      {
        return itk::TrackingStream::ReadFrameSet(
          std::cin, static_cast<unsigned int>(views), static_cast<unsigned int>(f), lines, paths);
      }
      paths.clear();
      for (std::size_t k = 0; k < views && f < frames[0].size(); ++k)
      {
        paths.push_back(frames[k][f]);
      }
      return !paths.empty();
    };
    if (options->stream)
    {
      std::cout << itk::RegistrationTracker::FormatCSV({}) << std::flush;
    }
    // Frame after frame; a frame that cannot be read or registered ends the track, the rows before it kept.
    std::string              failure;
    std::vector<std::string> paths;
    for (std::size_t f = 0; failure.empty(); ++f)
    {
      try
      {
        if (!next(f, paths))
        {
          break;
        }
        std::vector<itk::RegistrationTracker::RadiographType::ConstPointer> set;
        for (std::size_t k = 0; k < views; ++k)
        {
          set.push_back(itk::RegistrationTracker::ReadFrame(paths[k], *geometries[k], k, f));
        }
        const auto & frame = tracker->Track(set, paths);
        for (const auto & reason : frame.reasons)
        {
          std::cerr << "lfdrr track: frame " << f + 1 << ": " << itk::RegistrationTracker::ToName(frame.status) << ": "
                    << reason << std::endl;
        }
        if (options->stream)
        {
          // The frame's row: FormatCSV's, without its header.
          const std::string csv = itk::RegistrationTracker::FormatCSV({ frame });
          std::cout << csv.substr(csv.find('\n') + 1) << std::flush;
        }
      }
      catch (const itk::ExceptionObject & e)
      {
        failure = itk::OneLineDescription(e.GetDescription());
        if (failure.rfind("frame ", 0) != 0)
        {
          failure = "frame " + std::to_string(f + 1) + " (" + (paths.empty() ? "" : paths[0]) + "): " + failure;
        }
      }
    }
    const auto & tracked = tracker->GetFrames();
    if (!options->output.empty())
    {
      itk::AtomicFileWriter::WriteText(options->output, itk::RegistrationTracker::FormatCSV(tracked));
    }
    if (!options->stream)
    {
      // The summary; a stream's standard output holds its CSV alone (each row has its frame's seconds).
      double             total = 0.0;
      itk::SizeValueType drrs = 0;
      for (const auto & f : tracked)
      {
        total += f.seconds;
        drrs += f.evaluations;
      }
      std::cout << std::fixed << std::setprecision(1) << "tracked " << tracked.size() << " frames in " << total * 1000.0
                << " ms (" << (total > 0.0 ? tracked.size() / total : 0.0) << " frames/s), " << drrs
                << " DRRs; written to " << options->output << std::endl;
      std::cout << "latency per frame: median " << itk::RegistrationTracker::SecondsPercentile(tracked, 50) * 1000.0
                << " ms, 95th percentile " << itk::RegistrationTracker::SecondsPercentile(tracked, 95) * 1000.0
                << " ms, max " << itk::RegistrationTracker::SecondsPercentile(tracked, 100) * 1000.0 << " ms"
                << std::endl;
    }
    if (!failure.empty())
    {
      std::cerr << "lfdrr track: error: " << failure << std::endl;
      ExitStatus() = 1;
    }
  });
}
} // namespace lfdrr
