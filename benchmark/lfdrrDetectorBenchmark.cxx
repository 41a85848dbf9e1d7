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
// Registration of simulated detector images: for each CT volume and each pair of views (AP + lateral, or the
// +45/-45 obliques), N seeded poses within the range; each view's radiograph is plastimatch's exact DRR with the
// detector effects of test/lfdrrDetectorSimulator.h (photons, scatter, blur, beam hardening, couch, collimation,
// Poisson noise), registered from the nominal pose with both views and with each view alone, with each metric, by
// the light field and by the exact ray cast (on fewer poses: slower). The clean plastimatch DRRs give the reference
// rows. With --starts, the capture range protocol instead. The cases, runs and tables are
// itk::RegistrationExperiment's; this front end simulates the radiographs and prints. --help lists the options.
#include "lfdrrDetectorBenchmark.h"

#include "itkPatchGradientCorrelationMeasure.h"
#include "itkPoseErrorMeasures.h"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

using namespace lfdrr;

namespace
{
// "pgcx": the patch gradient correlation with --pgc-params' patch size, sigma and trim fraction (the defaults
// until given), to compare them.
struct PatchParameters
{
  unsigned int patch{ 16 };
  double       sigma{ 1.0 }, trim{ 0.25 };
} patchParameters;

itk::SimilarityMeasure::Pointer
MakePatchMeasure()
{
  auto m = itk::PatchGradientCorrelationMeasure::New();
  m->SetPatchSize(patchParameters.patch);
  m->SetSigma(patchParameters.sigma);
  m->SetTrimFraction(patchParameters.trim);
  return m.GetPointer();
}

void
AddOptions(CLI::App & app, Options & o)
{
  const char * data = std::getenv("LFDRR_DATA_DIR");
  o.data = data ? data : LFDRR_DEFAULT_DATA_DIR;
  auto list = [&app](const char * name, std::vector<std::string> & v, const std::string & help) {
    return app.add_option(name, v, help)->delimiter(',')->capture_default_str();
  };
  app.add_option("--poses", o.poses, "Seeded poses per volume, uniform in the range")->capture_default_str();
  app.add_option("--seed", o.seed, "Seed of the poses and of the detector noise")->capture_default_str();
  list("--volumes", o.volumes, "chest, head, abdomen or CT file names in the data folder");
  list("--pairs", o.pairs, "ap-lateral (gantry 0, 90), oblique (+45, -45)")
    ->check(CLI::IsMember({ "ap-lateral", "oblique" }));
  list("--metrics", o.metrics, "Registered similarity measures (mi, cc, gc) or two joined by '+'")
    ->each([](const std::string & m) { Experiment::ParseMetricList(m); });
  list("--methods", o.methods, "lf (light field, a slab per view), rc (exact ray cast)")
    ->check(CLI::IsMember({ "lf", "rc" }));
  list("--views", o.views, "both (the pair together), single (each view alone)")
    ->check(CLI::IsMember({ "both", "single" }));
  list("--rc-metrics", o.rcMetrics, "The metrics the ray cast runs with (~10 s per registration)");
  app.add_option("--rc-poses", o.rcPoses, "The ray cast runs on the first N poses only")->capture_default_str();
  app.add_flag("--clean,!--no-clean", o.clean, "Also register the clean plastimatch DRRs (light field only)")
    ->capture_default_str();
  app.add_option_function<std::string>(
    "--slab",
    [&o](const std::string & v) {
      char tail;
      if (std::sscanf(v.c_str(), "%ux%ux%ux%u%c", &o.slab[0], &o.slab[1], &o.slab[2], &o.slab[3], &tail) != 4)
        throw CLI::ValidationError("--slab", "not FxFxIxI: " + v);
    },
    "Light slab focal x image samples (default 0x0x256x256: focal chosen by the slab's range)");
  app.add_option("--threads", o.threads, "Threads of the slab and of the DRRs")
    ->capture_default_str()
    ->check(CLI::Range(1u, 1024u));
  app.add_option("--data", o.data, "The CT folder (default LFDRR_DATA_DIR, else the configured one)");
  app.add_option("--output", o.output, "The Markdown tables (default: standard output)");
  app.add_option("--csv", o.csv, "One row per registration");
  app
    .add_option_function<std::vector<double>>(
      "--range",
      [&o](const std::vector<double> & r) {
        if (r.size() != 1 && r.size() != 6)
          throw CLI::ValidationError("--range", "one or six numbers");
        for (int a = 0; a < 6; ++a)
          o.range[a] = r[r.size() == 1 ? 0 : a];
        itk::LightSlabGeometry::VerifyPoseRange(o.range, "--range");
      },
      "Pose range +/- tx,ty,tz,rx,ry,rz of the slabs and the registrations (default 5 each)")
    ->delimiter(',');
  app.add_option("--starts", o.starts, "The capture range protocol (van de Kraats et al. 2005): N starting poses");
  app.add_option_function<std::string>(
    "--start-mtre",
    [&o](const std::string & v) {
      char tail;
      if (std::sscanf(v.c_str(), "%lf:%lf%c", &o.startMTRE[0], &o.startMTRE[1], &tail) != 2 ||
          !(o.startMTRE[0] >= 0 && o.startMTRE[1] > o.startMTRE[0]))
        throw CLI::ValidationError("--start-mtre", "not A:B with 0 <= A < B: " + v);
    },
    "The protocol's initial mTRE interval A:B, mm (default 0:20)");
  app.add_option("--truths", o.truths, "True poses, seeded uniform in half the range; start k goes to truth k mod T")
    ->capture_default_str()
    ->check(CLI::Range(1u, 100000u));
  app.add_option("--rc-starts", o.rcStarts, "The ray cast registers the first N starts only")->capture_default_str();
  app.add_option_function<std::string>(
    "--shrink",
    [&o](const std::string & v) {
      o.schedules.clear();
      std::stringstream in(v);
      for (std::string item; std::getline(in, item, '/');)
      {
        std::vector<unsigned int> factors;
        std::stringstream         items(item == "auto" ? "" : item);
        for (std::string f; std::getline(items, f, ',');)
        {
          if (f.empty() || f.size() > 3 || f.find_first_not_of("0123456789") != std::string::npos)
            throw CLI::ValidationError("--shrink", "not factors F,F,... or auto separated by '/': " + v);
          factors.push_back(static_cast<unsigned int>(std::stoul(f)));
        }
        o.schedules.push_back(factors);
      }
    },
    "The pyramid's factors, coarse to fine, or auto (the default); several separated by '/' are compared, light "
    "field only");
  app
    .add_option("--deform",
                o.deform,
                "breathing: radiographs of the CT deformed as by breathing (chest wall up to --anterior mm "
                "anterior, the lower chest up to --inferior mm inferior, none inside --rigid-box), registered "
                "with the CT as it is")
    ->check(CLI::IsMember({ "breathing" }));
  app
    .add_option_function<std::vector<double>>(
      "--rigid-box",
      [&o](const std::vector<double> & b) {
        if (b.size() != 6)
          throw CLI::ValidationError("--rigid-box", "six numbers X0,Y0,Z0,X1,Y1,Z1 (world mm)");
        for (int i = 0; i < 3; ++i)
          if (!(b[i] < b[i + 3]))
            throw CLI::ValidationError("--rigid-box", "X0,Y0,Z0 must lie below X1,Y1,Z1");
        std::copy(b.begin(), b.end(), o.breathing.rigidBox.begin());
        o.hasRigidBox = true;
      },
      "The box (world mm) the deformation leaves rigid (a bone); the mTRE is then measured over its points")
    ->delimiter(',');
  app.add_option("--anterior", o.breathing.anterior, "Breathing: the largest anterior motion, mm")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 50.0));
  app.add_option("--inferior", o.breathing.inferior, "Breathing: the largest inferior motion, mm")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 50.0));
  o.region.BoxMode = itk::CTRegion::BoxModeEnum::Shadow; // lfdrr's default
  app.add_option("--hu-min", o.region.HUMin, "The part of the CT registered: voxels below this HU do not attenuate");
  app.add_option("--hu-max", o.region.HUMax, "The part of the CT registered: voxels above this HU do not attenuate");
  app.add_option_function<std::string>(
    "--ct-box",
    [&o](const std::string & v) {
      o.region.Box = itk::CTRegion::ParseBox(v, "--ct-box");
      o.region.HasBox = true;
    },
    "X0,Y0,Z0,X1,Y1,Z1: the part of the CT registered (world mm; itk::CTRegion)");
  app.add_option_function<std::string>(
    "--box-mode",
    [&o](const std::string & v) { o.region.BoxMode = itk::CTRegion::ParseBoxMode(v, "--box-mode"); },
    "shadow: the rays integrate the whole (windowed) CT, the box chooses the pixels compared; inside: the box "
    "only (default: shadow, as lfdrr's)");
  app.add_option("--box-taper",
                 o.region.BoxTaper,
                 "MM: with --box-mode inside, the voxels' weight falls smoothly to 0 over MM towards each face");
  app.add_option("--save-images",
                 o.saveImages,
                 "A folder (existing) for each view's radiographs (detector and clean .mha), geometry (.json) and "
                 "the poses (poses.txt)");
  app
    .add_option_function<std::vector<double>>(
      "--pgc-params",
      [](const std::vector<double> & p) {
        if (p.size() != 3 || !(p[0] >= 3 && p[0] <= 4096) || !(p[1] >= 0 && p[1] <= 32) || !(p[2] >= 0 && p[2] < 0.5))
          throw CLI::ValidationError("--pgc-params", "PATCH,SIGMA,TRIM (patch 3-4096, sigma 0-32, trim in [0, 0.5))");
        patchParameters = { static_cast<unsigned int>(p[0]), p[1], p[2] };
      },
      "The metric pgcx's patch size (pixels), Gaussian sigma (pixels) and trim fraction (default 16,1,0.25)")
    ->delimiter(',');
  app.add_flag("--correct", o.correct, "The light field corrected by ray casts through the CT at the pose found (lfc)");
  app.add_option("--corrections", o.corrections, "The ray-cast correction's rounds at most (with --correct)")
    ->capture_default_str()
    ->check(CLI::Range(0u, 20u));
  app
    .add_option("--restarts",
                o.restarts,
                "DEGREES: the registration's local restarts (lfdrr register --restarts): the final measure at full "
                "resolution from the answer turned by +/- DEGREES about each axis through the --ct-box's centre, "
                "the best kept")
    ->check(CLI::Range(0.0, 10.0));
  app.add_option("--restart-passes", o.restartPasses, "Powell passes per restart at most (0: the iterations')")
    ->capture_default_str();
  app.add_option("--restart-step", o.restartStepLength, "Powell's step length in the restarts (mm, degrees)")
    ->capture_default_str();
  app
    .add_option("--restart-tolerance",
                o.restartStepTolerance,
                "Powell's line tolerance in the restarts (0: the registration's step tolerance)")
    ->capture_default_str();
  app
    .add_option("--restart-refinement",
                o.restartRefinement,
                "Refine the best restart with the refinement's step and tolerance (true, false)")
    ->capture_default_str();
  app
    .add_option("--restart-rounds",
                o.restartRounds,
                "Rounds of restarts at most, each from the answer the last kept (lfdrr register --restart-rounds)")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::RegistrationSettings::MaximumRestartRounds));
  app
    .add_option("--restart-steps",
                o.restartSteps,
                "Turns of each round of restarts: +/- DEG, ..., N DEG (lfdrr register --restart-steps)")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::RegistrationSettings::MaximumRestartSteps));
  app.add_option("--restart-axes", o.restartAxes, "The turns started: bit 0 about x, 1 about y, 2 about z (1 to 7)")
    ->capture_default_str()
    ->check(CLI::Range(1u, 7u));
  app
    .add_option_function<std::string>(
      "--start-from",
      [&o](const std::string & v) { o.fromTruth = v == "truth"; },
      "nominal (the default): each pose registered from the nominal pose; truth: from its true pose (where the "
      "measure's own optimum lies)")
    ->check(CLI::IsMember({ "nominal", "truth" }));
  app.add_option("--whole-ct-first",
                 o.wholeCTFirst,
                 "METRIC: register the whole CT first with this measure, then the region from its answer (lfdrr "
                 "register --whole-ct-first; a slab of the whole CT per view too)");
  app.add_option("--view-weights", o.viewWeights, "Each view's weight in the mean of the similarities (two views)")
    ->delimiter(',')
    ->check(CLI::PositiveNumber);
  auto & m = o.model; // the detector model (defaults: test/lfdrrDetectorSimulator.h), to see what each effect costs
  app.add_option("--i0", m.i0, "Photons per unattenuated pixel")->capture_default_str()->check(CLI::Range(1.0, 1e9));
  app.add_option("--spr", m.scatterToPrimary, "Scatter-to-primary ratio")
    ->capture_default_str()
    ->check(CLI::Range(0, 10));
  app.add_option("--blur", m.blurPixels, "Detector blur sigma, pixels")
    ->capture_default_str()
    ->check(CLI::Range(0, 50));
  app.add_option("--beam-hardening", m.beamHardening, "b of p - b p^2")->capture_default_str()->check(CLI::Range(0, 1));
  app.add_option("--collimator", m.collimatorFraction, "Collimated border fraction per side")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 0.2));
  app.add_flag("!--no-couch", m.couch, "No couch top");
  app.add_flag("!--no-noise", m.noise, "Expected counts, no Poisson noise");
}

std::string
VolumeFile(const std::string & name)
{
  static const std::map<std::string, std::string> files{ { "chest", "chest_ct_1p5mm.nii.gz" },
                                                         { "head", "head_ct_headsq.mha" },
                                                         { "abdomen", "abdomen_ct_3mm.nii.gz" } };
  const auto                                      it = files.find(name);
  return it == files.end() ? name : it->second;
}

// The experiment's conditions, above the tables.
void
Describe(std::ostream & out, const Options & o)
{
  const lfdrr::DetectorModel & m = o.model;
  out << "Detector model (test/lfdrrDetectorSimulator.h): I0 " << m.i0 << " photons, SPR " << m.scatterToPrimary
      << " (Gaussian " << m.scatterSigma << " mm), blur " << m.blurPixels << " px, beam hardening p - "
      << m.beamHardening << " p², couch " << m.couchThickness << " mm × " << m.couchAttenuation << " /mm"
      << (m.couch ? "" : " (off)") << ", collimated borders " << 100 * m.collimatorFraction << " % (transmission "
      << m.collimatorTransmission << ")" << (m.noise ? ", Poisson noise" : ", no noise")
      << ". Radiographs start from plastimatch `drr -i exact`. ";
  if (!o.deform.empty())
  {
    const auto & b = o.breathing.rigidBox;
    out << "They are of the CT deformed by breathing (lfdrr::BreathingCT, seed " << o.seed << "): up to "
        << o.breathing.anterior << " mm anterior at the anterior face, " << o.breathing.inferior
        << " mm inferior at the inferior face, none in the rigid box [" << b[0] << ", " << b[3] << "] × [" << b[1]
        << ", " << b[4] << "] × [" << b[2] << ", " << b[5] << "] mm, rising over " << o.breathing.decay
        << " mm; the registration uses the CT as it is. ";
  }
  if (o.hasRigidBox)
    out << "mTRE over a 5×5×5 grid of the rigid box. ";
  if (o.region.IsSet())
    out << "Registered: " << o.region.Describe() << ". ";
  if (o.fromTruth)
    out << "Each pose registered from its true pose. ";
  if (o.viewWeights.size() >= 2)
    out << "View weights " << o.viewWeights[0] << ", " << o.viewWeights[1] << ". ";
  if (o.correct)
    out << "Light field corrected by ray casts (at most " << o.corrections << " rounds). ";
  const std::string range = "±" + Fixed(o.range[0], 0) + " mm / ±" + Fixed(o.range[3], 0) + "°";
  if (o.starts)
  {
    out << o.truths << " true poses (seed " << o.seed << ") uniform in half the range " << range << "; " << o.starts
        << " starts, initial mTRE spread over " << Fixed(o.startMTRE[0], 0) << "–" << Fixed(o.startMTRE[1], 0)
        << " mm (itk::CaptureRangeProtocol); success: final mTRE < 2 mm and < 1 mm; ray cast on " << o.rcStarts
        << " evenly spread starts. ";
  }
  else
  {
    out << o.poses << " poses (seed " << o.seed << ") uniform in " << range << ", registered from the nominal pose. ";
  }
  out << "256² detector at 1 mm, SAD 1000, SID 1500; I0 estimated, collimated borders detected; " << o.threads
      << " threads.";
  if (Contains(o.methods, "rc") && !o.starts)
  {
    std::string metrics;
    for (const auto & r : o.rcMetrics)
      metrics += (metrics.empty() ? "" : ", ") + r;
    out << " Ray cast rows: only " << metrics << ", only the first " << std::min(o.rcPoses, o.poses) << " poses.";
  }
  if (o.clean && !o.starts)
  {
    out << " \"clean\" rows: the same poses on plastimatch's DRRs as line integrals, no detector effects, light field "
           "only.";
  }
  out << "\n";
}
} // namespace

int
main(int argc, char * argv[])
{
  itk::SimilarityMeasure::RegisterMeasure("pgcx", "pgc with --pgc-params", &MakePatchMeasure);
  Options  options;
  CLI::App app("Registration of simulated detector images (plastimatch DRRs through a detector model)");
  AddOptions(app, options);
  try
  {
    app.parse(argc, argv);
    if (!options.deform.empty() && !options.hasRigidBox)
      throw CLI::ValidationError("--deform", "needs --rigid-box, the bone that does not move");
    options.breathing.seed = options.seed;
    options.region.Verify();
  }
  catch (const CLI::ParseError & e)
  {
    return app.exit(e) == 0 ? 0 : 2;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "lfdrrDetectorBenchmark: " << e.GetDescription() << std::endl;
    return 2;
  }
  catch (const std::exception & e) // a number the callbacks could not read
  {
    std::cerr << "lfdrrDetectorBenchmark: " << e.what() << std::endl;
    return 2;
  }
  if (!itk::PlastimatchProjector::IsAvailable())
  {
    std::cerr << "lfdrrDetectorBenchmark: plastimatch is not installed (apt-get install plastimatch): the "
                 "radiographs start from its exact DRR"
              << std::endl;
    return 1;
  }
  Run           run{ options, {} };
  std::ofstream outFile;
  if (!options.output.empty())
    outFile.open(options.output);
  if (!options.csv.empty())
    run.csv.open(options.csv);
  if ((!options.output.empty() && !outFile) || (!options.csv.empty() && !run.csv))
  {
    std::cerr << "lfdrrDetectorBenchmark: " << (outFile ? options.csv : options.output) << ": cannot write"
              << std::endl;
    return 1;
  }
  if (run.csv.is_open())
    Experiment::WriteCSVHeader(run.csv, CSVColumns);
  std::ostream & out = options.output.empty() ? std::cout : outFile;
  Describe(out, options);
  try
  {
    for (std::size_t vi = 0; vi < options.volumes.size(); ++vi)
    {
      Record labels;
      labels.volume = VolumeFile(options.volumes[vi]);
      const std::string path = options.data + "/" + labels.volume;
      std::cerr << "reading " << path << std::endl;
      const auto ct = itk::CTVolumeReader::Read(path);
      const auto targets = options.hasRigidBox ? lfdrr::BoxTargetPoints(options.breathing.rigidBox)
                                               : itk::PoseErrorMeasures::TargetPoints(ct);
      // The radiographs' poses: random in the range, or (capture range) the true poses, in half of it.
      auto half = options.range;
      for (auto & h : half)
        h *= 0.5;
      const auto poses = options.starts ? Experiment::SamplePoses(options.seed, options.truths, half)
                                        : Experiment::SamplePoses(options.seed, options.poses, options.range);
      for (const auto & pair : options.pairs)
      {
        labels.pair = pair;
        const bool   ap = pair == "ap-lateral";
        const double gantries[2] = { ap ? 0.0 : 45.0, ap ? 90.0 : -45.0 };
        ViewData     data[2];
        data[0].name = ap ? "AP" : "+45";
        data[1].name = ap ? "lateral" : "-45";
        const std::string    slabTimes = SimulateViews(run, data, gantries, path, ct, poses, vi);
        std::vector<ViewSet> sets;
        if (Contains(options.views, "both"))
          sets.push_back({ &data[0], &data[1] });
        if (Contains(options.views, "single"))
          sets.insert(sets.end(), { { &data[0] }, { &data[1] } });
        if (options.starts)
        {
          labels.radiographs = "detector";
          RunCaptureRange(run, labels, sets, ct, targets, poses, out, slabTimes);
          continue;
        }
        out << "\n#### " << labels.volume << ", " << data[0].name << " + " << data[1].name << " (gantry " << gantries[0]
            << "°, " << gantries[1] << "°)";
        if (Contains(options.methods, "lf"))
          out << ": slab " << options.slab[0] << "×" << options.slab[1] << " × " << options.slab[2] << "×"
              << options.slab[3] << " per view (" << slabTimes << ")";
        out << "\n\n";
        RunPoses(run, labels, sets, ct, targets, poses, out);
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "lfdrrDetectorBenchmark: " << e.GetDescription() << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "lfdrrDetectorBenchmark: " << e.what() << std::endl;
    return 1;
  }
  std::cerr << "done in " << Fixed(run.Seconds(), 0) << " s" << std::endl;
  return 0;
}
