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
// lfdrr evaluate: the paper's Table 3, automated: registrations from radiographs rendered at known poses.
#include "lfdrrCommon.h"
#include "lfdrrPictures.h"

#include "itkCaptureRangeProtocol.h"
#include "itkPlastimatchProjector.h"
#include "itkPoseErrorMeasures.h"
#include "itkRegistrationExperiment.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <random>
#include <sstream>

namespace lfdrr
{
namespace
{
using Experiment = itk::RegistrationExperiment;
using S = Experiment::Statistic;
using F = Experiment::Field;

// The table and the CSV as `lfdrr evaluate` has always written them (the method's column is headed "DRRs").
const std::vector<Experiment::TableColumn> TableColumns{ { "radiograph", S::Radiographs },
                                                         { "views", S::Views },
                                                         { "metric", S::Metric },
                                                         { "DRRs", S::Method },
                                                         { "cases", S::Cases },
                                                         { "median xi (%)", S::MedianXi },
                                                         { "max xi (%)", S::MaximumXi },
                                                         { "success (xi < 10 %)", S::Successes },
                                                         { "mean abs error tx, ty, tz (mm)",
                                                           S::MeanAbsoluteTranslation },
                                                         { "rx, ry, rz (deg)", S::MeanAbsoluteRotation },
                                                         { "median mTRE (mm)", S::MedianMTRE },
                                                         { "median time (s)", S::MedianSeconds },
                                                         { "median DRRs", S::MedianEvaluations } };
const std::vector<Experiment::CSVColumn>   CSVColumns{
  { "pose", F::Pose },       { "renderer", F::Radiographs },    { "views", F::Views },
  { "metric", F::Metric },   { "method", F::Method },           { "exact_", F::Exact },
  { "found_", F::Found },    { "xi_percent", F::Xi },           { "mtre_mm", F::MTRE },
  { "seconds", F::Seconds }, { "evaluations", F::Evaluations }, { "initial_mtre_mm", F::InitialMTRE }
};
} // namespace

void
AddEvaluateCommand(CLI::App & app)
{
  struct Options
  {
    std::vector<std::string> geometries, slabs;
    std::string              ct, output, csv, plot;
    int                      poses = 20;
    unsigned                 seed = 1;
    std::string              range = "5,5,5,5,5,5";
    double                   noise = 0.0;
    std::string              metrics = "mi,cc";
    std::string              methods = "lf,rc";
    std::string              plastimatch = "auto";
    int                      threads = 0;
    unsigned                 corrections = 4;
    unsigned                 starts = 0;
    std::string              startMTRE = "0:20";
  };
  auto   o = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "evaluate",
    "The paper's Table 3: radiographs rendered at seeded random poses within +/- the range (and two on its "
    "boundary), by our ray caster and, where installed, by plastimatch; each registered from the nominal pose "
    "with every metric and method, with every view (--geometry repeated) at once and with each view alone; a "
    "Markdown summary (xi, per-axis errors, mTRE, success rate, time, DRRs) and a CSV of every registration. "
    "With --starts, the capture range protocol of van de Kraats et al. (2005) instead: --poses true poses in "
    "+/- half the range, N starting poses at initial mTRE spread over --start-mtre (start k from true pose k mod "
    "--poses), and per 2 mm bin of initial mTRE the success rate (final mTRE < 2 mm and < 1 mm), median final "
    "mTRE, time and DRRs, and the capture range (>= 95 % per bin).");
  cmd->add_option("--ct", o->ct, "CT volume (file or DICOM folder)")->required();
  cmd
    ->add_option("--geometry",
                 o->geometries,
                 "Projection geometry (JSON); repeat for several views (at most 8), registered jointly and alone")
    ->required()
    ->take_all();
  cmd
    ->add_option("--slab",
                 o->slabs,
                 "Light slab of each --geometry, in their order, for the light-field rows (default: computed for the "
                 "range, focal size auto x 256x256)")
    ->take_all();
  cmd->add_option("--poses", o->poses, "Random poses")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->seed, "Seed of the random poses and noise")->capture_default_str();
  cmd->add_option("--range", o->range, "Pose range +/- (mm, degrees)")->capture_default_str();
  cmd
    ->add_option("--starts",
                 o->starts,
                 "The capture range protocol: this many starting poses (0: off; registrations from the nominal pose)")
    ->capture_default_str()
    ->check(CLI::Range(0u, 100000u));
  cmd->add_option("--start-mtre", o->startMTRE, "The protocol's initial mTRE interval A:B (mm), 0 <= A < B")
    ->capture_default_str();
  cmd->add_option("--noise", o->noise, "Gaussian noise added to each radiograph, sd as a fraction of its range")
    ->capture_default_str()
    ->check(FiniteRange(0.0, 1.0));
  cmd->add_option("--metrics", o->metrics, "Comma-separated: " + MeasureNames() + ", or two joined by '+' (mi+gc)")
    ->capture_default_str();
  cmd
    ->add_option("--methods",
                 o->methods,
                 "Comma-separated: lf (light field), lfc (light field corrected by exact ray casts), rc (ray cast)")
    ->capture_default_str();
  cmd->add_option("--corrections", o->corrections, "Ray-cast correction rounds of the lfc method, at most")
    ->capture_default_str()
    ->check(CLI::Range(1u, 20u));
  cmd->add_option("--plastimatch", o->plastimatch, "Also render radiographs with plastimatch: auto, on or off")
    ->capture_default_str()
    ->check(CLI::IsMember({ "auto", "on", "off" }));
  auto * threads = cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_option("-o,--output", o->output, "Markdown summary (.md)")->required();
  cmd->add_option("--csv", o->csv, "CSV of every registration (.csv)");
  cmd->add_option("--plot",
                  o->plot,
                  "Also draw xi per case and the median times, or with --starts the success rate against the initial "
                  "mTRE, with VTK (.png; needs an X display)");
  cmd->callback([o, threads]() {
    CheckOutputPath(o->output, { ".md" }, "--output");
    if (!o->plot.empty())
    {
      CheckPictureOutput(o->plot, "--plot");
    }
    if (!o->csv.empty())
    {
      CheckOutputPath(o->csv, { ".csv" }, "--csv");
    }
    auto split = [](const std::string & text, const std::vector<std::string> & allowed, const std::string & option) {
      std::vector<std::string> out;
      std::stringstream        in(text);
      std::string              item;
      while (std::getline(in, item, ','))
      {
        if (std::find(allowed.begin(), allowed.end(), item) == allowed.end())
        {
          throw Error(option + ": '" + item + "' is not one of the choices");
        }
        out.push_back(item);
      }
      return out;
    };
    const auto metrics =
      ForOption("--metrics", [&]() { return itk::RegistrationExperiment::ParseMetricList(o->metrics); });
    const std::size_t nViews = o->geometries.size();
    if (nViews > itk::RadiographRegistration::MultiViewMetricType::MaximumNumberOfViews)
    {
      throw Error("--geometry: at most " +
                  std::to_string(itk::RadiographRegistration::MultiViewMetricType::MaximumNumberOfViews) +
                  " views, not " + std::to_string(nViews));
    }
    if (!o->slabs.empty() && o->slabs.size() != nViews)
    {
      throw Error("--slab: given " + std::to_string(o->slabs.size()) + " times for " + std::to_string(nViews) +
                  " --geometry; one per view, in their order (or none)");
    }
    const auto methods = split(o->methods, { "lf", "lfc", "rc" }, "--methods");
    const auto range = ParseRange(o->range, "--range");
    const auto interval =
      ParseNumbers(o->startMTRE.find(':') == std::string::npos ? std::string("x")
                                                               : o->startMTRE.substr(0, o->startMTRE.find(':')) + "," +
                                                                   o->startMTRE.substr(o->startMTRE.find(':') + 1),
                   2,
                   "--start-mtre");
    if (!(interval[0] >= 0.0 && interval[1] > interval[0]))
    {
      throw Error("--start-mtre: needs A:B with 0 <= A < B (mm), not " + o->startMTRE);
    }
    const int nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(o->threads, "--threads") : 0);
    std::vector<itk::ProjectionGeometry::Pointer> geometries;
    for (const auto & path : o->geometries)
    {
      geometries.push_back(itk::RadiographReader::ReadGeometry(path));
    }
    const auto                           ct = itk::CTVolumeReader::Read(o->ct);
    std::vector<itk::LightSlab::Pointer> slabs(nViews);
    if (std::find_if(methods.begin(), methods.end(), [](const std::string & m) { return m != "rc"; }) != methods.end())
    {
      for (std::size_t v = 0; v < nViews; ++v)
      {
        if (!o->slabs.empty())
        {
          slabs[v] = itk::LightSlabFileIO::Read(o->slabs[v], *geometries[v]);
          slabs[v]->VerifyCT(ct.GetPointer(), o->slabs[v], o->ct);
        }
        else
        {
          slabs[v] = ComputeSlab(ct, *geometries[v], range, { { 0, 0, 256, 256 } }, nThreads);
        }
      }
    }
    // The radiographs' poses: seeded random ones, and two on the box's boundary. The capture range protocol's
    // true poses lie in half the range, leaving room for the starts around them. The noise draws on from the seed.
    std::mt19937 rng(o->seed);
    PoseType     sampled = range;
    std::for_each(sampled.begin(), sampled.end(), [&o](double & r) { r *= o->starts ? 0.5 : 1.0; });
    auto poses = Experiment::SamplePoses(rng, static_cast<unsigned int>(o->poses), sampled);
    if (!o->starts)
    {
      poses.push_back({ { range[0], -0.5 * range[1], 0.3 * range[2], -range[3], 0.2 * range[4], 0.5 * range[5] } });
      poses.push_back({ { -0.4 * range[0], 0.6 * range[1], -range[2], 0.3 * range[3], range[4], -range[5] } });
    }
    const auto points = itk::PoseErrorMeasures::TargetPoints(ct);
    auto       protocol = itk::CaptureRangeProtocol::New();
    protocol->SetGeometry(geometries[0]);
    protocol->SetTargetPoints(points);
    protocol->SetRange(range);
    protocol->SetLowestInitialMTRE(interval[0]);
    protocol->SetHighestInitialMTRE(interval[1]);
    protocol->SetSeed(o->seed);
    // Per true pose, its starts (start j from pose j mod --poses, at the j-th initial mTRE), or the nominal pose.
    std::vector<std::vector<Experiment::Start>> starts(poses.size());
    for (const auto & start : Experiment::SampleStarts(*protocol, poses, o->starts))
    {
      starts[start.truth].push_back(start);
    }
    for (std::size_t k = 0; k < poses.size() && !o->starts; ++k)
    {
      starts[k].push_back({ k, std::nan(""), PoseType{ { 0, 0, 0, 0, 0, 0 } } });
    }
    bool        plastimatch = o->plastimatch != "off" && itk::PlastimatchProjector::IsAvailable();
    std::string skipped;
    if (plastimatch && !ct->GetDirection().GetVnlMatrix().is_identity(1e-9))
    {
      plastimatch = false; // it ignores the direction matrix
      skipped = "plastimatch skipped: it ignores this CT's non-identity direction matrix";
    }
    if (o->plastimatch == "on" && !plastimatch)
    {
      throw Error("--plastimatch on: plastimatch is not installed or cannot render this CT");
    }
    const std::string folder = plastimatch ? itk::PlastimatchProjector::MakeWorkFolder() : std::string();

    // Every view at once and (with several) each alone, with every metric and method, from every start.
    Experiment::Plan plan;
    if (nViews > 1)
    {
      std::vector<std::size_t> all(nViews);
      std::iota(all.begin(), all.end(), 0);
      plan.viewSets.emplace_back("joint", all);
    }
    for (std::size_t v = 0; v < nViews; ++v)
    {
      plan.viewSets.emplace_back(nViews > 1 ? "view " + std::to_string(v + 1) : std::string("one"),
                                 std::vector<std::size_t>{ v });
    }
    plan.metrics = metrics;
    plan.methods = methods;
    plan.ct = ct; // the ray caster, or the light field's correction
    plan.common.settings.range = range;
    plan.common.settings.numberOfThreads = nThreads;
    plan.common.settings.numberOfCorrections = o->corrections;
    plan.common.poseGeometry = geometries[0];
    plan.common.targets = points;
    auto progress = [&poses](const Experiment::Record & row) {
      std::cout << "pose " << row.pose + 1 << "/" << poses.size() << " " << row.radiographs << " " << row.views << " "
                << row.metric << " " << row.method << ": " << Experiment::Summary(row) << std::endl;
    };
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::vector<Experiment::Record>  records;
    for (std::size_t k = 0; k < poses.size(); ++k)
    {
      // Each renderer's radiographs of every view at this pose.
      std::vector<std::pair<std::string, std::vector<DRRImageType::Pointer>>> radiographs{
        { "lfdrr", Experiment::RenderRadiographs(ct, geometries, poses[k], nThreads) }
      };
      if (plastimatch)
      {
        std::vector<DRRImageType::Pointer> rendered;
        for (const auto & geometry : geometries)
        {
          if (auto pm = itk::PlastimatchProjector::Render(o->ct, *geometry, poses[k], folder))
          {
            rendered.push_back(pm);
          }
        }
        if (rendered.size() == nViews)
        {
          radiographs.emplace_back("plastimatch", rendered);
        }
      }
      for (auto & [renderer, images] : radiographs)
      {
        std::vector<itk::RadiographRegistration::View> views(nViews);
        for (std::size_t v = 0; v < nViews; ++v)
        {
          Experiment::AddNoise(images[v], o->noise, rng, gauss);
          views[v].radiograph = images[v];
          views[v].geometry = geometries[v];
          views[v].name = o->geometries[v];
          views[v].slab = slabs[v];
        }
        Experiment::Record labels;
        labels.pose = static_cast<unsigned int>(k);
        labels.radiographs = renderer;
        labels.exact = poses[k];
        const auto done = Experiment::RegisterPlan(plan, views, labels, starts[k], progress);
        records.insert(records.end(), done.begin(), done.end());
      }
    }
    itk::PlastimatchProjector::RemoveWorkFolder(folder);

    // The CSV keeps the names users typed; readers are shown "MI+GC" and "light field + RC correction".
    std::ostringstream csv;
    Experiment::WriteCSV(csv, records, CSVColumns, Experiment::NotANumber::Empty);
    for (auto & r : records)
    {
      std::transform(
        r.metric.begin(), r.metric.end(), r.metric.begin(), [](unsigned char c) { return std::toupper(c); });
      r.method = itk::RadiographRegistrationEnums::ToName(itk::RadiographRegistrationEnums::FromShortName(r.method));
    }
    // A row per radiograph, view set, metric and method, in the order of their names.
    const auto         groups = Experiment::Aggregate(records, Experiment::GroupOrder::ByKey);
    std::ostringstream md;
    Experiment::WriteMarkdown(md, groups, TableColumns);
    std::vector<CaptureRangeCurve> curves;
    if (o->starts)
    {
      md << std::fixed << std::setprecision(0) << "\n## Capture range (van de Kraats et al. 2005): " << o->starts
         << " starts, initial mTRE " << interval[0] << " to " << interval[1] << " mm, around " << poses.size()
         << " true poses\n";
      Experiment::WriteCaptureRange(md, *protocol, groups);
      for (const auto & g : groups)
      {
        const auto        bins = protocol->MakeBins(Experiment::MakeTrials(g.records));
        const std::string name = g.radiographs + ", " + g.views + ", " + g.metric + ", " + g.method;
        CaptureRangeCurve curve{ name, {}, {}, {} };
        for (const auto & bin : bins)
        {
          if (bin.cases)
          {
            curve.centres.push_back(0.5 * (bin.low + bin.high));
            curve.success2.push_back(100.0 * bin.successes[0] / bin.cases);
            curve.success1.push_back(100.0 * bin.successes[1] / bin.cases);
          }
        }
        curves.push_back(curve);
      }
    }
    if (!skipped.empty())
    {
      md << "\n" << skipped << "\n";
    }
    itk::AtomicFileWriter::WriteText(o->output, md.str());
    if (!o->csv.empty())
    {
      itk::AtomicFileWriter::WriteText(o->csv, csv.str());
    }
    if (!o->plot.empty() && o->starts)
    {
      PlotCaptureRange(curves, o->plot);
    }
    else if (!o->plot.empty())
    {
      std::vector<EvaluationCase> cases;
      for (const auto & r : records)
      {
        cases.push_back({ r.radiographs + " " + r.views + " " + r.metric + " " + r.method,
                          static_cast<int>(r.pose),
                          r.xi,
                          r.seconds });
      }
      PlotEvaluation(cases, o->plot);
    }
    std::cout << md.str();
  });
}
} // namespace lfdrr
