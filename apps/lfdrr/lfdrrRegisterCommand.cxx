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
#include "lfdrrCTRegionOptions.h"
#include "lfdrrPictures.h"
#include "lfdrrViewOptions.h"

#include "itkMarkerRegistration.h"
#include "itkPoseErrorMeasures.h"
#include "itkRTImageFile.h"
#include "itkRegistrationReview.h"
#include "itkSpatialRegistrationFile.h"

#include "itkCommand.h"
#include "itkRadiographRegistration.h"


#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace lfdrr
{
namespace
{
// The review sheet's lines under its rows: what the registration answered and whether it may be acted on.
std::vector<std::string>
ReviewLines(const itk::RadiographRegistration & registration, const std::string & metric)
{
  const auto &       r = registration.GetResult();
  std::ostringstream pose, status;
  pose << std::fixed << std::setprecision(2) << "pose " << r.pose[0] << ", " << r.pose[1] << ", " << r.pose[2]
       << " mm, " << r.pose[3] << ", " << r.pose[4] << ", " << r.pose[5] << " deg (tx, ty, tz, rx, ry, rz) from "
       << r.initialPose[0] << ", " << r.initialPose[1] << ", " << r.initialPose[2] << ", " << r.initialPose[3] << ", "
       << r.initialPose[4] << ", " << r.initialPose[5] << "; " << metric << ", "
       << itk::RadiographRegistrationEnums::ToName(r.method) << ", " << r.evaluations << " DRRs, " << r.seconds << " s";
  status << "status: " << itk::RegistrationResult::ToName(r.status);
  std::vector<std::string> lines{ pose.str(), status.str() };
  for (const auto & reason : r.statusReasons)
  {
    lines.push_back("    " + reason);
  }
  lines.push_back(std::string("couch (") + itk::PatientPosition::ToName(r.couch.position) + "): " + r.couch.Describe());
  return lines;
}
} // namespace

void
AddRegisterCommand(CLI::App & app)
{
  struct Options : ViewOptions
  {
    std::vector<std::string> drrOuts, overlays;
    CTRegionOptions          region;
    std::string              review;
    unsigned int             reviewSquare = 0;
    std::string              ct;
    std::string              metric; // empty: RegistrationSettings::DefaultMetricNameFor the CT region
    std::string              xrayType = "line-integral";
    double                   i0 = 0.0;
    std::string              collimator = "on";
    std::string              init = "0,0,0,0,0,0";
    std::string              initFrom, regOut;
    std::string              range = "5,5,5,5,5,5";
    std::string              tolerance = "2,1";
    std::string              pyramid = "auto";
    int                      threads = 0;
    // The Powell settings and correction rounds, bound to their options; metric, poses and threads are parsed in.
    itk::RadiographRegistration::Settings settings;
    std::string                           output;
    std::string                           truePose;
    std::string                           isocenter;
    std::string                           markers; // auto, a CSV or an RT Structure Set
    std::string                           method;  // intensity, markers, markers+intensity; empty: the default
    double                                markerSize = 0.0;
    double                                markerMaxLength = itk::CTMarkerDetector::DefaultMaximumLengthMm;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "register",
    "Find the pose of the CT from one to eight radiographs at once: Powell's method on the mean of the views' "
    "similarities (MI, CC or gradient correlation) between each radiograph and its DRRs (from a light slab per view, "
    "or ray cast through the CT), within +/- the range of the nominal pose. Repeated options pair by order: the "
    "first --xray with the first --geometry, --slab, --mask and --weight.");
  options
    ->AddXrays(cmd,
               "A radiograph: a 2-D image ITK reads (PNG, TIFF, MHA, DICOM), on its geometry's detector grid; "
               "repeat for more views (at most 8)",
               "Projection geometry (JSON, or a DICOM RT Image) of each --xray, in their order; optional for DICOM RT "
               "Images, which carry theirs")
    ->required();
  auto * ct = cmd->add_option(
    "--ct", options->ct, "CT volume: register with exact ray-cast DRRs; with --slab, correct the light field by them");
  options->AddPerView(cmd);
  options->AddWholeSlabs(cmd);
  auto * slab = options->slabOption;
  options->region.Add(cmd);
  auto * xrayTypeOption =
    cmd
      ->add_option(
        "--xray-type",
        options->xrayType,
        "What the radiographs' pixels are (every view): line-integral (a DRR, -ln(I/I0)) or intensity "
        "(as a detector records them: converted to -ln(I/I0)); for a DICOM RT Image, its Pixel Intensity Relationship "
        "(LIN: intensity, LOG: line-integral) unless given")
      ->capture_default_str()
      ->check(CLI::IsMember({ "line-integral", "intensity" }));
  cmd
    ->add_option("--i0",
                 options->i0,
                 "With --xray-type intensity: the unattenuated intensity I0; 0 (default) estimates it from each "
                 "radiograph (its 99.5th percentile)")
    ->check(FiniteRange(0.0, 1e30));
  cmd
    ->add_option(
      "--collimator", options->collimator, "Find collimated borders and leave them out of the similarity: on or off")
    ->capture_default_str()
    ->check(CLI::IsMember({ "on", "off" }));
  cmd
    ->add_option("--corrections",
                 options->settings.numberOfCorrections,
                 "With --ct and --slab: ray-cast correction rounds, at most")
    ->capture_default_str()
    ->check(CLI::Range(0u, itk::RadiographRegistration::MaximumNumberOfCorrections));
  cmd->add_option(
    "--metric",
    options->metric,
    "Similarity: " + MeasureNames() +
      "; or two joined by '+', the first run's and the refinement's: mi+gc finds the pose with MI's wide basin "
      "and refines it with GC, which ignores what the CT lacks; default: " +
      itk::RegistrationSettings::DefaultMetricName + ", " + itk::RegistrationSettings::RegionDefaultMetricName +
      " with --hu-min, --hu-max, --ct-box or --structure");
  auto * initOption =
    cmd->add_option("--init", options->init, "Initial pose tx,ty,tz,rx,ry,rz (mm, degrees), inside the range")
      ->capture_default_str();
  cmd
    ->add_option("--init-from",
                 options->initFrom,
                 "The initial pose from a DICOM Spatial Registration (REG.dcm, as --reg-out writes) of the CT's frame, "
                 "about the views' isocenter, inside the range (instead of --init)")
    ->excludes(initOption);
  cmd
    ->add_option("--tolerance",
                 options->tolerance,
                 "Couch correction tolerance MM,DEGREES: the correction is within it when every translation and "
                 "rotation is (reported, not acted on)")
    ->capture_default_str();
  cmd->add_option("--range", options->range, "Pose range +/- per axis (mm, degrees); at most the slabs'")
    ->capture_default_str();
  cmd
    ->add_option("--pyramid",
                 options->pyramid,
                 "Image pyramid: binning factors coarse to fine ending in 1 (4,2,1), or auto: none within +/-5 mm / "
                 "5 deg, 4,2,1 beyond")
    ->capture_default_str();
  auto * threads = cmd->add_option("--threads", options->threads, "OpenMP threads for the DRRs (default: all cores)");
  cmd->add_option("--step-tolerance", options->settings.stepTolerance, "Powell's line tolerance, mm or degrees")
    ->capture_default_str()
    ->check(FiniteRange(itk::RadiographRegistration::MinimumStepTolerance,
                        itk::RadiographRegistration::MaximumStepTolerance));
  cmd->add_option("--max-iterations", options->settings.maximumIterations, "Powell iterations at most")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::RadiographRegistration::MaximumIterationsLimit));
  cmd
    ->add_option("--restarts",
                 options->settings.restartDegrees,
                 "DEGREES: local restarts: after the refinement, the final measure at full resolution from the answer "
                 "turned by +/- DEGREES about each axis through the --ct-box's centre (the isocenter without one), "
                 "the best similarity kept; 0 (default): none")
    ->capture_default_str()
    ->check(FiniteRange(0.0, itk::RegistrationSettings::MaximumRestartDegrees));
  cmd
    ->add_option("--restart-rounds",
                 options->settings.restartRounds,
                 "N: rounds of --restarts at most, each from the answer the last one kept, until one keeps none")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::RegistrationSettings::MaximumRestartRounds));
  cmd
    ->add_option("--restart-steps",
                 options->settings.restartSteps,
                 "N: each round of --restarts turns by +/- DEGREES, 2 DEGREES, ..., N DEGREES about each axis (6 N "
                 "starts)")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::RegistrationSettings::MaximumRestartSteps));
  cmd->add_option("--whole-ct-first",
                  options->settings.wholeCTFirst,
                  "METRIC: register the whole CT first with this measure (mi+gc, say; no --hu-min, --hu-max, "
                  "--ct-box; light slabs from --whole-slab), then the region from its answer; default: the region "
                  "alone");
  cmd
    ->add_option("-o,--output",
                 options->output,
                 "Result (.json): pose, metric, method, cost, evaluations, iterations, seconds, views")
    ->required();
  cmd
    ->add_option("--drr-out",
                 options->drrOuts,
                 "Write each view's DRR at the found pose (.png, .mha, ...; .dcm: an RT Image of the CT's study)")
    ->take_all();
  cmd->add_option("--reg-out",
                  options->regOut,
                  "Write the found pose as a DICOM Spatial Registration (.dcm) in the CT's study and frame: the matrix "
                  "from the radiographs' frame to the CT's");
  cmd->add_option("--overlay", options->overlays, "Write each view's radiograph and final DRR as a checkerboard (.png)")
    ->take_all();
  cmd->add_option("--review",
                  options->review,
                  "Write the review sheet (.png): per view the radiograph, the DRRs at the start and at the answer, "
                  "their difference, the DRR's edges on the radiograph and a checkerboard, labelled, with the pose "
                  "and status under them");
  auto * reviewSquare = cmd
                          ->add_option("--review-square",
                                       options->reviewSquare,
                                       "The review's checkerboard squares (detector pixels); default the detector's "
                                       "longer side / 8 (32 on 256x256)")
                          ->check(CLI::Range(1u, 16384u));
  cmd->add_option("--true-pose",
                  options->truePose,
                  "The known pose of a test radiograph: prints and stores the total error xi (percent of the range)");
  cmd->add_flag("--allow-other-patient",
                options->settings.allowOtherPatient,
                "Register radiographs whose DICOM files name another patient (Patient ID, or name and birth date) than "
                "the CT's; refused otherwise");
  cmd->add_option("--isocenter",
                  options->isocenter,
                  "Isocenter X,Y,Z (CT world coordinates, mm) of DICOM RT Images without an Isocenter Position");
  cmd->add_option("--markers",
                  options->markers,
                  "The CT's markers (gold seeds, fiducials): auto (found in the CT: components of 1800 HU or more, "
                  "1-150 mm^3, at most 10 mm long, peaking at 3000 HU or more, inside --ct-box or within 60 mm of the "
                  "isocenter), a CSV of x,y,z (CT world mm, one a line) or an RT Structure Set's points; found "
                  "on each radiograph at their size, paired and solved (with --ct)");
  cmd
    ->add_option("--method",
                 options->method,
                 "What the pose is found from: markers (alone: no slab needed), intensity (DRRs; --markers ignored) "
                 "or markers+intensity (the markers' pose starts the intensity registration: the default with "
                 "--markers)")
    ->check(CLI::IsMember({ "markers", "intensity", "markers+intensity" }));
  cmd
    ->add_option("--marker-size",
                 options->markerSize,
                 "With --markers: the markers' longest extent (mm) searched for on the radiographs; default the CT "
                 "markers' largest where above 3 mm (a gold seed), else 3 mm")
    ->check(FiniteRange(0.1, 50.0));
  cmd
    ->add_option("--marker-max-length",
                 options->markerMaxLength,
                 "With --markers auto: the longest CT marker kept (mm; default 10: a gold seed is 3-5 mm, ECG leads "
                 "longer)")
    ->check(FiniteRange(0.1, 200.0));
  cmd->callback([options, threads, ct, slab, xrayTypeOption, reviewSquare]() {
    const bool byMarkers = !options->markers.empty() && options->method != "intensity";
    if ((options->method == "markers" || options->method == "markers+intensity") && options->markers.empty())
    {
      throw Error("--method " + options->method + ": needs --markers (auto or a file)");
    }
    if (!options->markers.empty() && ct->count() == 0)
    {
      throw Error("--markers: needs --ct (the markers are the CT's)");
    }
    if (ct->count() + slab->count() == 0)
    {
      throw Error("--ct or --slab is required");
    }
    if (options->method == "markers" && !options->drrOuts.empty())
    {
      throw Error("--drr-out: a markers registration (--method markers) renders no DRR");
    }
    if (options->method == "markers" && !options->review.empty())
    {
      throw Error("--review: a markers registration (--method markers) renders no DRR to review");
    }
    if (options->method == "markers" && !options->overlays.empty())
    {
      throw Error("--overlay: a markers registration (--method markers) renders no DRR");
    }
    const std::size_t views = options->xrays.size();
    ViewOptions::CheckCount(views, "--xray");
    for (const auto & x : options->xrays)
    {
      itk::ImageFileChecks::CheckReadableFile(x, "radiograph file"); // before IsDICOM asks what it holds
    }
    // DICOM RT Images carry their geometry: --geometry is then optional (given, it overrides the file's).
    const bool allDICOM = std::all_of(options->xrays.begin(), options->xrays.end(), itk::RTImageFile::IsDICOM);
    options->CheckPaired(views, "--xray", allDICOM);
    ViewOptions::Paired(views, "--xray", options->drrOuts.size(), "--drr-out", true);
    ViewOptions::Paired(views, "--xray", options->overlays.size(), "--overlay", true);
    CheckOutputPath(options->output, { ".json" }, "--output");
    const std::vector<std::string> & images = itk::AtomicFileWriter::DRRExtensions(true);
    for (const auto & path : options->drrOuts)
    {
      CheckOutputPath(path, images, "--drr-out");
    }
    for (const auto & path : options->overlays)
    {
      CheckOutputPath(path, { ".png" }, "--overlay");
    }
    if (!options->review.empty())
    {
      CheckPictureOutput(options->review, "--review");
    }
    else if (reviewSquare->count() > 0)
    {
      throw Error("--review-square: only with --review");
    }
    // Without DICOM radiographs (whose files say their type) the type is the option's, checked at once.
    const bool anyDICOM = std::any_of(options->xrays.begin(), options->xrays.end(), itk::RTImageFile::IsDICOM);
    if (options->i0 > 0.0 && (xrayTypeOption->count() > 0 || !anyDICOM) && options->xrayType != "intensity")
    {
      throw Error("--i0: only with --xray-type intensity");
    }
    if (!options->regOut.empty())
    {
      CheckOutputPath(options->regOut, itk::SpatialRegistrationFile::Extensions(), "--reg-out");
    }
    auto       init = ParsePose(options->init, "--init");
    const auto range = ParseRange(options->range, "--range");
    ForOption("--init", [&]() { itk::LightSlabGeometry::VerifyPoseInRange(init, range); });
    auto       settings = options->settings;
    const auto tolerance = ParseNumbers(options->tolerance, 2, "--tolerance");
    ForOption("--tolerance",
              [&]() { itk::PatientPosition::VerifyTolerance(tolerance[0], tolerance[1], "the tolerance"); });
    settings.couchToleranceMm = tolerance[0];
    settings.couchToleranceDegrees = tolerance[1];
    settings.ctRegion = options->region.Region(options->ct);
    if (options->metric.empty())
    {
      options->metric = itk::RegistrationSettings::DefaultMetricNameFor(settings.ctRegion);
    }
    settings.registrationMethod = options->method;
    settings.markerSizeMm = options->markerSize;
    ForOption("--metric", [&]() {
      itk::RadiographRegistration::ParseMetricName(options->metric, settings.similarity, settings.refinementSimilarity);
    });
    ForOption("--pyramid",
              [&]() { settings.shrinkFactors = itk::RadiographRegistration::ParseShrinkFactors(options->pyramid); });
    std::optional<itk::ProjectionGeometry::PointType> isocenter;
    if (!options->isocenter.empty())
    {
      isocenter = ParsePoint(options->isocenter, "--isocenter");
    }
    const bool known = !options->truePose.empty();
    const auto truth = known ? ParsePose(options->truePose, "--true-pose") : PoseType{};
    const int  nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(options->threads, "--threads") : 0);
    auto                                      registration = itk::RadiographRegistration::New();
    std::vector<itk::RTImageFile::Radiograph> dicomViews; // their files say what their values are
    for (std::size_t k = 0; k < views; ++k)
    {
      itk::RadiographRegistration::View view;
      itk::ProjectionGeometry::Pointer  given; // overrides an RT Image's; DX, CR and other images need it
      if (!options->geometries.empty())
      {
        given = itk::RadiographReader::ReadGeometry(options->geometries[k]);
      }
      const auto xray = ForOption("--xray", [&]() {
        return itk::RadiographReader::ReadView(
          options->xrays[k], given.GetPointer(), isocenter ? &*isocenter : nullptr);
      });
      if (!xray.type.empty())
      {
        dicomViews.push_back(xray);
      }
      view.radiograph = xray.image;
      view.geometry = xray.geometry;
      view.name = options->xrays[k];
      view.identity = xray.identity;
      options->FillView(view, k, range);
      registration->AddView(view);
    }
    if (!options->ct.empty())
    {
      registration->SetCT(itk::CTVolumeReader::Read(options->ct));
      registration->SetCTName(options->ct);
      registration->SetCTIdentity(itk::RTImageFile::ReadIdentity(options->ct));
      if (byMarkers)
      {
        registration->SetCTMarkers(ForOption("--markers", [&]() {
          auto detector = itk::CTMarkerDetector::New(); // auto: the markers inside --ct-box, else about the isocenter
          detector->SetRegistrationRegion(settings.ctRegion, registration->GetView(0).geometry->GetIsocenter());
          detector->SetMaximumLengthMm(options->markerMaxLength);
          return itk::MarkerRegistration::ReadCTMarkers(options->markers,
                                                        registration->GetCT(),
                                                        options->ct,
                                                        registration->GetCTIdentity().frameOfReferenceUID,
                                                        detector);
        }));
      }
    }
    for (std::size_t k = 0; k < options->drrOuts.size(); ++k)
    {
      if (itk::ImageFileChecks::Extension(options->drrOuts[k]) == ".dcm") // refused now, not after the work
      {
        ForOption("--drr-out", [&]() { itk::RTImageFile::Express(*registration->GetView(k).geometry); });
      }
    }
    const auto isocenterOfViews = registration->GetView(0).geometry->GetIsocenter();
    if (!options->initFrom.empty())
    {
      init = ForOption("--init-from", [&]() {
        const auto reg = itk::SpatialRegistrationFile::Read(options->initFrom);
        if (!options->ct.empty())
        {
          reg.VerifyRegisteredFrame(registration->GetCTIdentity().frameOfReferenceUID, "the CT"); // read above
        }
        return reg.Pose(isocenterOfViews);
      });
      ForOption("--init-from", [&]() { itk::LightSlabGeometry::VerifyPoseInRange(init, range); });
    }
    settings.initialPose = init;
    settings.range = range;
    settings.numberOfThreads = nThreads;
    const std::string fileType = ForOption("--xray", [&]() {
      return itk::RTImageFile::CommonType(dicomViews, xrayTypeOption->count() > 0 ? options->xrayType : "");
    });
    const std::string type = fileType.empty() ? options->xrayType : fileType;
    if (options->i0 > 0.0 && type != "intensity")
    {
      throw Error("--i0: only for intensity radiographs (--xray-type intensity, or DICOM with LIN values)");
    }
    settings.radiograph = itk::RadiographRegistrationEnums::RadiographFromShortName(type);
    settings.i0 = options->i0;
    settings.collimator = options->collimator == "on";
    registration->SetSettings(settings);
    auto * optimizer = registration->GetOptimizer();
    optimizer->AddObserver(itk::IterationEvent(), [optimizer](const itk::EventObject &) {
      std::cout << "iteration " << optimizer->GetCurrentIteration() << ": cost " << std::setprecision(6)
                << optimizer->GetCurrentCost() << std::endl;
    });
    registration->Update();
    const auto & pose = registration->GetPose();
    itk::AtomicFileWriter::WriteText(options->output, registration->GetResultAsJSON(known ? &truth : nullptr));
    for (std::size_t k = 0; k < options->drrOuts.size(); ++k)
    {
      itk::AtomicFileWriter::WriteDRR(
        registration->GetViewResult(k).finalDRR, options->drrOuts[k], *registration->GetView(k).geometry, options->ct);
    }
    if (!options->regOut.empty())
    {
      itk::SpatialRegistrationFile::WriteForFiles(
        options->regOut, pose, isocenterOfViews, options->ct, options->xrays, "lfdrr register");
    }
    for (std::size_t k = 0; k < options->overlays.size(); ++k)
    {
      // Radiograph and DRR, each rescaled to [0, 1], in 16-pixel squares.
      using Review = itk::RegistrationReview;
      itk::AtomicFileWriter::WriteDRR(
        Review::Checkerboard(Review::RescaleToUnitRange(registration->GetView(k).radiograph),
                             Review::RescaleToUnitRange(registration->GetViewResult(k).finalDRR),
                             16),
        options->overlays[k]);
    }
    if (!options->review.empty())
    {
      std::vector<itk::RegistrationReview::View> rows;
      for (unsigned int k = 0; k < views; ++k)
      {
        rows.push_back(itk::RegistrationReview::Make(*registration, k, options->reviewSquare));
      }
      WriteReviewSheet(rows, ReviewLines(*registration, options->metric), options->review);
    }
    std::cout << std::fixed << std::setprecision(3) << "pose " << pose[0] << "," << pose[1] << "," << pose[2] << ","
              << pose[3] << "," << pose[4] << "," << pose[5] << " (mm, degrees) found in " << registration->GetSeconds()
              << " s, " << registration->GetNumberOfEvaluations() << " DRRs; written to " << options->output
              << std::endl;
    if (views > 1)
    {
      for (std::size_t k = 0; k < views; ++k)
      {
        const auto & r = registration->GetViewResult(k);
        std::cout << "view " << k + 1 << " (" << options->xrays[k] << "): " << options->metric << " "
                  << std::setprecision(4) << r.similarity << ", " << r.usedPixels << " pixels compared" << std::endl;
      }
    }
    const auto & result = registration->GetResult();
    if (result.wholeCTFirst)
    {
      const auto & w = *result.wholeCTFirst;
      std::cout << std::setprecision(3) << "whole CT first (" << w.metric << "): " << w.pose[0] << "," << w.pose[1]
                << "," << w.pose[2] << "," << w.pose[3] << "," << w.pose[4] << "," << w.pose[5] << ", "
                << itk::RegistrationResult::ToName(w.status) << ", in " << w.seconds << " s, " << w.evaluations
                << " DRRs" << std::endl;
    }
    if (result.markers)
    {
      // What the markers said: how many were paired in each view, the degrees of freedom, the moved ones.
      const auto & m = *result.markers;
      std::cout << std::setprecision(3) << result.registrationMethod << ": " << m.markers.size() << " CT markers";
      for (std::size_t k = 0; k < m.detections.size(); ++k)
      {
        const auto paired = std::count_if(m.markers.begin(),
                                          m.markers.end(),
                                          [k](const itk::MarkerRegistration::Marker & x) { return bool(x.found[k]); });
        std::cout << ", view " << k + 1 << ": " << m.detections[k] << " found, " << paired << " paired";
      }
      std::cout << "; " << m.degreesOfFreedom << " degrees of freedom"
                << (m.degreesOfFreedom == 3 ? " (translations only)" : "") << ", residual " << m.rmsResidual
                << " mm (rms)";
      for (std::size_t k = 0; k < m.markers.size(); ++k)
      {
        if (m.markers[k].moved)
        {
          std::cout << "; marker " << k + 1 << " moved " << m.markers[k].offset << " mm, left out";
        }
      }
      std::cout << std::endl;
    }
    // The couch move as a therapist reads it (the words are the library's).
    std::cout << "couch (" << itk::PatientPosition::ToName(result.couch.position) << "): " << result.couch.Describe()
              << std::endl;
    // An answer at the search range's limit is written, said on stderr and in the exit status: not silently.
    for (const auto & reason : result.statusReasons)
    {
      std::cerr << "lfdrr register: " << itk::RegistrationResult::ToName(result.status) << ": " << reason << std::endl;
    }
    if (result.status == itk::RegistrationResult::Status::AtRangeLimit)
    {
      std::cerr << "lfdrr register: widen --range (and the slabs' range) and register again" << std::endl;
      ExitStatus() = 3;
    }
    else if (result.status == itk::RegistrationResult::Status::Weak)
    {
      std::cerr << "lfdrr register: check the answer before acting on it: re-image, or add a view" << std::endl;
      ExitStatus() = 4;
    }
    if (known)
    {
      std::cout
        << std::setprecision(3) << "true pose " << truth[0] << "," << truth[1] << "," << truth[2] << "," << truth[3]
        << "," << truth[4] << "," << truth[5]
        << "; total error xi = " << itk::PoseErrorMeasures::TotalError(truth, pose, range) << " %; error "
        << pose[0] - truth[0] << "," << pose[1] - truth[1] << "," << pose[2] - truth[2] << " mm, " << pose[3] - truth[3]
        << "," << pose[4] - truth[4] << "," << pose[5] - truth[5] << " degrees; isocenter moved "
        << itk::PoseErrorMeasures::MeanTargetRegistrationError(
             *registration->GetView(0).geometry, truth, pose, { registration->GetView(0).geometry->GetIsocenter() })
        << " mm from where it belongs" << std::endl;
    }
  });
}
} // namespace lfdrr
