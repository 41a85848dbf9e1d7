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
// The detector benchmark's registrations (lfdrrDetectorBenchmark.h): a case per view set, metric, method and pose
// or start, run by itk::RegistrationExperiment, with progress on stderr and a CSV row as each ends.
#include "lfdrrDetectorBenchmark.h"

#include "itkLightSlabImageFilter.h"

#include <algorithm>
#include <iostream>
#include <sstream>

namespace lfdrr
{
namespace
{
using S = Experiment::Statistic;
using F = Experiment::Field;
const std::vector<Experiment::TableColumn> TableColumns{ { "radiographs", S::Radiographs },
                                                         { "views", S::Views },
                                                         { "metric", S::Metric },
                                                         { "method", S::Method },
                                                         { "cases", S::Cases },
                                                         { "median ξ (%)", S::MedianXi },
                                                         { "max ξ (%)", S::MaximumXi },
                                                         { "median mTRE (mm)", S::MedianMTRE },
                                                         { "max mTRE (mm)", S::MaximumMTRE },
                                                         { "median time (s)", S::MedianSeconds },
                                                         { "median DRRs", S::MedianEvaluations },
                                                         { "ξ < 2 %", S::Accurate },
                                                         { "success (ξ < 10 %)", S::Successes } };
// A different noise stream for every volume, pose and view, fixed by the seed (SplitMix64's finaliser).
std::uint64_t
NoiseSeed(unsigned int seed, std::size_t volume, std::size_t pose, std::size_t view)
{
  std::uint64_t z = (std::uint64_t(seed) << 32) ^ (volume << 24) ^ (pose << 8) ^ view;
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
} // namespace

const std::vector<Experiment::CSVColumn> CSVColumns{ { "volume", F::Volume },
                                                     { "pair", F::Pair },
                                                     { "radiographs", F::Radiographs },
                                                     { "views", F::Views },
                                                     { "metric", F::Metric },
                                                     { "method", F::Method },
                                                     { "pose", F::Pose },
                                                     { "true_", F::Exact },
                                                     { "found_", F::Found },
                                                     { "xi_percent", F::Xi },
                                                     { "mtre_mm", F::MTRE },
                                                     { "seconds", F::Seconds },
                                                     { "drrs", F::Evaluations },
                                                     { "iterations", F::Iterations },
                                                     { "similarity", F::Similarity },
                                                     { "i0", F::I0 },
                                                     { "borders", F::Borders },
                                                     { "error", F::Error },
                                                     { "initial_mtre_mm", F::InitialMTRE },
                                                     { "status", F::Status },
                                                     { "whole_ct_first_", F::WholeCTFirst } };


bool
Contains(const std::vector<std::string> & list, const std::string & item)
{
  return std::find(list.begin(), list.end(), item) != list.end();
}

Record
Run::Register(Record labels, const ViewSet & set, const CTType * ct,
              const std::vector<ProjectionGeometry::PointType> & targets, const PoseType & truth, bool rayCast,
              const std::string & where, const PoseType & initial, const std::vector<unsigned int> & shrink)
{
  const bool       detector = labels.radiographs == "detector";
  Experiment::Case c;
  c.settings.numberOfThreads = options.threads;
  c.settings.radiograph =
    detector ? RadiographRegistration::RadiographEnum::Intensity : RadiographRegistration::RadiographEnum::LineIntegral;
  c.settings.i0 = 0.0;              // estimated from each radiograph
  c.settings.collimator = detector; // the clean DRRs have no collimated borders
  c.settings.range = options.range;
  c.settings.initialPose = initial;
  c.settings.shrinkFactors = shrink;
  c.settings.ctRegion = options.region;
  c.settings.wholeCTFirst = options.wholeCTFirst;
  for (const auto * v : set)
  {
    RadiographRegistration::View view;
    const std::size_t            k = c.views.size();
    if (set.size() > 1 && k < options.viewWeights.size())
      view.weight = options.viewWeights[k];
    view.radiograph = detector ? v->detector[labels.pose] : v->clean[labels.pose];
    view.geometry = v->geometry;
    view.slab = v->slab;
    view.wholeSlab = v->wholeSlab;
    view.name = v->name;
    view.slabName = v->name + " slab";
    view.wholeSlabName = v->name + " whole CT's slab";
    c.views.push_back(view);
  }
  Experiment::SetMethodAndMetric(c, rayCast ? "rc" : options.correct ? "lfc" : "lf", labels.metric, ct);
  c.settings.numberOfCorrections = options.corrections;
  c.settings.restartDegrees = options.restarts;
  c.settings.restartRounds = options.restartRounds;
  c.settings.restartSteps = options.restartSteps;
  if (options.restarts > 0.0)
  {
    const Options & o = options;
    c.configure = [&o](RadiographRegistration & registration) {
      registration.SetRestartPasses(o.restartPasses);
      registration.SetRestartStepLength(o.restartStepLength);
      registration.SetRestartStepTolerance(o.restartStepTolerance);
      registration.SetRestartRefinement(o.restartRefinement);
      registration.SetRestartAxes(o.restartAxes);
    };
  }
  c.exact = truth;
  c.targets = targets;
  Record r = Experiment::Register(c, Experiment::Refusals::Record);
  r.CopyLabelsFrom(labels);
  std::cerr << "[" << where << "] " << r.radiographs << " " << r.views << " " << r.metric << " " << r.method << ": "
            << Experiment::Summary(r) << " (" << Fixed(Seconds(), 0) << " s)" << std::endl;
  if (csv.is_open())
  {
    Experiment::WriteCSVRow(csv, r, CSVColumns, Experiment::NotANumber::Printed);
    csv.flush();
  }
  return r;
}

namespace
{
std::string
Name(const ViewSet & set)
{
  return set.size() == 2 ? set[0]->name + " + " + set[1]->name : set[0]->name;
}

} // namespace

// The capture range protocol on one volume and pair: the starts, each registered with every view set, metric
// and method (the ray cast on an evenly spread subset, all views, the first pyramid), a table of bins for each.
void
RunCaptureRange(Run & run, Record labels, const std::vector<ViewSet> & sets, const CTType * ct,
                const std::vector<ProjectionGeometry::PointType> & targets, const std::vector<PoseType> & truths,
                std::ostream & out, const std::string & slabInfo)
{
  const Options & o = run.options;
  auto            protocol = itk::CaptureRangeProtocol::New();
  protocol->SetGeometry(sets.front().front()->geometry);
  protocol->SetTargetPoints(targets);
  protocol->SetRange(o.range);
  protocol->SetLowestInitialMTRE(o.startMTRE[0]);
  protocol->SetHighestInitialMTRE(o.startMTRE[1]);
  protocol->SetSeed(o.seed);
  const auto starts = Experiment::SampleStarts(*protocol, truths, o.starts);
  out << "\n#### " << labels.volume << ", " << labels.pair << ": capture range, " << o.starts
      << " starts (initial mTRE " << Fixed(o.startMTRE[0], 0) << "–" << Fixed(o.startMTRE[1], 0) << " mm) around "
      << truths.size() << " true poses; range ±" << Fixed(o.range[0], 0) << " mm / ±" << Fixed(o.range[3], 0) << "°"
      << (slabInfo.empty() ? "" : "; slabs " + slabInfo) << "\n";
  std::vector<Record> records;
  for (const auto & set : sets)
  {
    const bool all = set.size() == sets.front().size(); // the pyramids and the ray cast: all views at once
    labels.views = Name(set);
    for (const auto & metric : o.metrics)
    {
      labels.metric = metric;
      for (const std::string method : { "lf", "rc" })
      {
        if (!Contains(o.methods, method) || (method == "rc" && (!Contains(o.rcMetrics, metric) || !all)))
          continue;
        for (const auto & schedule : o.schedules)
        {
          if (&schedule != &o.schedules.front() && (method == "rc" || !all))
            continue;
          std::string pyramid = schedule.empty() ? "pyramid auto" : "pyramid";
          for (unsigned f : schedule)
            pyramid += (pyramid == "pyramid" ? " " : "-") + std::to_string(f);
          labels.method = (method == "rc" ? "ray cast (" : "light field (") + pyramid + ")"; // no comma: a CSV field
          const unsigned int count = method == "rc" ? std::min(o.rcStarts, o.starts) : o.starts;
          for (unsigned int i = 0; i < count; ++i)
          {
            const auto & from = starts[(std::uint64_t(i) * o.starts) / count]; // spread evenly over all starts
            labels.pose = static_cast<unsigned int>(from.truth);
            labels.initialMTRE = from.initialMTRE;
            const std::string where =
              labels.volume + " " + labels.pair + " start " + std::to_string(i + 1) + "/" + std::to_string(count);
            records.push_back(
              run.Register(labels, set, ct, targets, truths[from.truth], method == "rc", where, from.pose, schedule));
          }
        }
      }
    }
  }
  Experiment::WriteCaptureRange(out, *protocol, Experiment::Aggregate(records));
  out.flush();
}

// Random poses registered from the nominal pose: every view set, metric and method on the detector images (the ray
// cast with its metrics on the first poses), the light field on the clean DRRs; one table.
void
RunPoses(Run & run, Record labels, const std::vector<ViewSet> & sets, const CTType * ct,
         const std::vector<ProjectionGeometry::PointType> & targets, const std::vector<PoseType> & poses,
         std::ostream & out)
{
  const Options &     o = run.options;
  std::vector<Record> records;
  for (const std::string radiographs : { "detector", "clean" })
  {
    labels.radiographs = radiographs;
    for (const auto & set : sets)
    {
      labels.views = Name(set);
      for (const auto & metric : o.metrics)
      {
        labels.metric = metric;
        for (const std::string method : { "lf", "rc" })
        {
          const bool rc = method == "rc";
          if (!Contains(o.methods, method) || (rc && (radiographs == "clean" || !Contains(o.rcMetrics, metric))) ||
              (radiographs == "clean" && !o.clean))
            continue;
          for (const auto & schedule : o.schedules) // --shrink: the light field with each pyramid
          {
            if (&schedule != &o.schedules.front() && rc)
              continue;
            labels.method = rc ? "ray cast" : "light field";
            if (o.schedules.size() > 1 || !schedule.empty())
            {
              std::string pyramid = schedule.empty() ? " (pyramid auto" : " (pyramid";
              for (unsigned f : schedule)
                pyramid += (pyramid == " (pyramid" ? " " : "-") + std::to_string(f);
              labels.method += pyramid + ")";
            }
            const unsigned int count = rc ? std::min(o.rcPoses, o.poses) : o.poses;
            for (labels.pose = 0; labels.pose < count; ++labels.pose)
            {
              const std::string where = labels.volume + " " + labels.pair + " pose " + std::to_string(labels.pose + 1) +
                                        "/" + std::to_string(count);
              const PoseType from = o.fromTruth ? poses[labels.pose] : PoseType{};
              records.push_back(run.Register(labels, set, ct, targets, poses[labels.pose], rc, where, from, schedule));
            }
          }
        }
      }
    }
  }
  Experiment::WriteMarkdown(out, Experiment::Aggregate(records), TableColumns);
  out.flush();
}

// One pair of views: light slabs for the range and, at each pose, plastimatch's DRR and the detector's image.
std::string
SimulateViews(Run & run, ViewData (&views)[2], const double (&gantries)[2], const std::string & path, const CTType * ct,
              const std::vector<PoseType> & poses, std::size_t volume)
{
  const Options &   o = run.options;
  const std::string work = itk::PlastimatchProjector::MakeWorkFolder();
  const auto        removeWork = std::unique_ptr<const std::string, void (*)(const std::string *)>(
    &work, [](const std::string * w) { itk::PlastimatchProjector::RemoveWorkFolder(*w); });
  lfdrr::DetectorModel placed = o.model;
  placed.couchTop = lfdrr::CouchTopBelow(ct);
  std::string slabs;
  // The radiographs' CT: the deformed one (--deform), written for plastimatch, else the CT itself.
  std::string     renderPath = path;
  CTType::Pointer deformed;
  if (o.deform == "breathing")
  {
    deformed = lfdrr::BreathingCT(ct, o.breathing);
    renderPath = work + "/ct_breathing.mha";
    itk::WriteImage(deformed, renderPath);
  }
  const CTType * renderCT = deformed ? deformed.GetPointer() : ct;
  for (int v = 0; v < 2; ++v)
  {
    views[v].geometry = ProjectionGeometry::FromConventional(
      1000, 1500, gantries[v], itk::CTVolumeReader::Center(ct), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
    if (Contains(o.methods, "lf"))
    {
      const auto t0 = run.Seconds();
      auto       geometry = itk::LightSlabGeometry::New();
      geometry->Fit(*views[v].geometry, ct, o.range, o.slab[0], o.slab[1], o.slab[2], o.slab[3]);
      const auto slabOf = [&](const itk::CTRegion & region) {
        auto filter = itk::LightSlabImageFilter<CTType>::New();
        filter->SetInput(ct);
        filter->SetSlabGeometry(geometry);
        filter->SetCTRegion(region);
        filter->SetNumberOfThreads(o.threads);
        filter->Update();
        return itk::LightSlab::ConstPointer(filter->GetSlab());
      };
      views[v].slab = slabOf(o.region);
      if (!o.wholeCTFirst.empty())
      {
        views[v].wholeSlab = slabOf(itk::CTRegion());
      }
      slabs += (v ? ", " : "") + Fixed(run.Seconds() - t0, 1) + " s";
      if (o.starts)
      {
        const auto & n = geometry->GetSize();
        const auto   psnr = Experiment::LightFieldPSNR(
          ct, views[v].geometry, views[v].slab, Experiment::SamplePoses(o.seed + 1000, 10, o.range), o.threads);
        slabs += " (" + std::to_string(n[0]) + "×" + std::to_string(n[1]) + " × " + std::to_string(n[2]) + "×" +
                 std::to_string(n[3]) + ", " + Fixed(geometry->GetNumberOfBytes() / 1048576.0, 0) +
                 " MiB; PSNR against the ray cast at 10 poses in the range: min " + Fixed(psnr.first, 1) +
                 " dB, mean " + Fixed(psnr.second, 1) + " dB)";
      }
      std::cerr << path << " " << views[v].name << ": slab in " << run.Seconds() - t0 << " s" << std::endl;
    }
    for (unsigned int k = 0; k < poses.size(); ++k)
    {
      views[v].clean.push_back(lfdrr::RenderPlastimatch(renderPath, renderCT, *views[v].geometry, poses[k], work));
      const auto seed = NoiseSeed(o.seed, volume, k, static_cast<std::size_t>(std::lround(gantries[v] + 360.0)));
      views[v].detector.push_back(lfdrr::SimulateDetector(views[v].clean.back(), *views[v].geometry, placed, seed));
      if (!o.saveImages.empty())
      {
        const std::string stem = o.saveImages + "/" + views[v].name + "_" + std::to_string(k);
        itk::WriteImage(views[v].detector.back(), stem + "_detector.mha");
        itk::WriteImage(views[v].clean.back(), stem + "_clean.mha");
      }
    }
    if (!o.saveImages.empty())
    {
      views[v].geometry->WriteJSON(o.saveImages + "/" + views[v].name + ".json");
      std::ofstream posesFile(o.saveImages + "/poses.txt");
      for (const auto & p : poses)
      {
        for (unsigned int a = 0; a < 6; ++a)
          posesFile << p[a] << (a < 5 ? "," : "\n");
      }
    }
    std::cerr << path << " " << views[v].name << ": " << poses.size() << " radiographs simulated" << std::endl;
  }
  return slabs;
}
} // namespace lfdrr
