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

#include "itkPlastimatchProjector.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <unistd.h>

namespace lfdrr
{
namespace
{
struct Row
{
  int         pose;
  std::string renderer, metric, method;
  PoseType    exact, found;
  double      xi, mtre, seconds;
  std::size_t evaluations;
};

std::string
MethodName(const std::string & method)
{
  return itk::RadiographRegistrationEnums::ToName(itk::RadiographRegistrationEnums::FromShortName(method));
}

double
MedianOf(std::vector<double> v)
{
  return Median(std::move(v));
}

} // namespace

void
AddEvaluateCommand(CLI::App & app)
{
  struct Options
  {
    std::string ct, geometry, slab, output, csv, plot;
    int         poses = 20;
    unsigned    seed = 1;
    std::string range = "5,5,5,5,5,5";
    double      noise = 0.0;
    std::string metrics = "mi,cc";
    std::string methods = "lf,rc";
    std::string plastimatch = "auto";
    int         threads = 0;
    unsigned    corrections = 4;
  };
  auto   o = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "evaluate",
    "The paper's Table 3: radiographs rendered at seeded random poses within +/- the range (and two on its "
    "boundary), by our ray caster and, where installed, by plastimatch; each registered from the nominal pose "
    "with every metric and method; a Markdown summary (xi, per-axis errors, mTRE, success rate, time, DRRs) "
    "and a CSV of every registration.");
  cmd->add_option("--ct", o->ct, "CT volume (file or DICOM folder)")->required();
  cmd->add_option("--geometry", o->geometry, "Projection geometry (JSON)")->required();
  cmd->add_option("--slab", o->slab, "Light slab for the light-field rows (default: computed at 16x16 x 256x256)");
  cmd->add_option("--poses", o->poses, "Random poses")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->seed, "Seed of the random poses and noise")->capture_default_str();
  cmd->add_option("--range", o->range, "Pose range +/- (mm, degrees)")->capture_default_str();
  cmd->add_option("--noise", o->noise, "Gaussian noise added to each radiograph, sd as a fraction of its range")
    ->capture_default_str()
    ->check(FiniteRange(0.0, 1.0));
  cmd->add_option("--metrics", o->metrics, "Comma-separated: mi, cc")->capture_default_str();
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
  cmd->add_option("--plot", o->plot, "Also draw xi per case and the median times with VTK (.png; needs an X display)");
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
    const auto metrics = split(o->metrics, { "mi", "cc" }, "--metrics");
    const auto methods = split(o->methods, { "lf", "lfc", "rc" }, "--methods");
    const auto range = ParseRange(o->range, "--range");
    const int  nThreads =
      itk::LightFieldDRRNumberOfThreads(threads->count() ? CheckThreads(o->threads, "--threads") : 0);
    const auto geometry = itk::ProjectionGeometry::Read(o->geometry);
    const auto ct = itk::CTVolumeReader::Read(o->ct);

    itk::LightSlab::Pointer slab;
    if (std::find_if(methods.begin(), methods.end(), [](const std::string & m) { return m != "rc"; }) != methods.end())
    {
      if (!o->slab.empty())
      {
        slab = itk::LightSlab::Read(o->slab, *geometry);
        slab->VerifyCT(ct.GetPointer(), o->slab, o->ct);
      }
      else
      {
        slab = ComputeSlab(ct, *geometry, range, { { 16, 16, 256, 256 } }, nThreads);
      }
    }
    // The radiographs' poses: seeded random ones, and two on the box's boundary.
    std::mt19937                           rng(o->seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<PoseType>                  poses;
    for (int k = 0; k < o->poses; ++k)
    {
      PoseType p;
      for (int a = 0; a < 6; ++a)
      {
        p[a] = range[a] * unit(rng);
      }
      poses.push_back(p);
    }
    poses.push_back({ { range[0], -0.5 * range[1], 0.3 * range[2], -range[3], 0.2 * range[4], 0.5 * range[5] } });
    poses.push_back({ { -0.4 * range[0], 0.6 * range[1], -range[2], 0.3 * range[3], range[4], -range[5] } });
    // mTRE points: a 5 x 5 x 5 grid over the CT's bounding box.
    std::vector<itk::ProjectionGeometry::PointType> points;
    const auto &                                    region = ct->GetLargestPossibleRegion();
    for (int z = 0; z < 5; ++z)
      for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x)
        {
          itk::ContinuousIndex<double, 3> c;
          const int                       q[3] = { x, y, z };
          for (int d = 0; d < 3; ++d)
          {
            c[d] = region.GetIndex()[d] + (region.GetSize()[d] - 1) * (0.1 + 0.2 * q[d]);
          }
          itk::ProjectionGeometry::PointType p;
          ct->TransformContinuousIndexToPhysicalPoint(c, p);
          points.push_back(p);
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

    auto rayCast = itk::RayCastDRRImageFilter<CTImageType, DRRImageType>::New();
    rayCast->SetInput(ct);
    rayCast->SetGeometry(geometry);
    rayCast->ConvertHUToAttenuationOn();
    rayCast->SetNumberOfThreads(nThreads);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::vector<Row>                 rows;
    for (std::size_t k = 0; k < poses.size(); ++k)
    {
      std::vector<std::pair<std::string, DRRImageType::Pointer>> radiographs;
      rayCast->SetTransform(geometry->MakePoseTransform(poses[k]));
      TimedUpdates(rayCast, 1);
      DRRImageType::Pointer ours = rayCast->GetOutput();
      ours->DisconnectPipeline();
      radiographs.emplace_back("lfdrr", ours);
      if (plastimatch)
      {
        if (auto pm = itk::PlastimatchProjector::Render(o->ct, *geometry, poses[k], folder))
        {
          radiographs.emplace_back("plastimatch", pm);
        }
      }
      for (auto & [renderer, image] : radiographs)
      {
        if (o->noise > 0.0)
        {
          float *      p = image->GetBufferPointer();
          const auto   n = image->GetBufferedRegion().GetNumberOfPixels();
          const auto   mm = std::minmax_element(p, p + n);
          const double sd = o->noise * (*mm.second - *mm.first);
          for (std::size_t i = 0; i < n; ++i)
          {
            p[i] += static_cast<float>(sd * gauss(rng));
          }
        }
        for (const auto & metric : metrics)
        {
          for (const auto & method : methods)
          {
            auto r = itk::RadiographRegistration::New();
            r->SetGeometry(geometry);
            r->SetRadiograph(image);
            r->SetRange(range);
            r->SetNumberOfThreads(nThreads);
            r->SetSimilarity(itk::DRRImageToImageMetricEnums::FromShortName(metric));
            if (method != "rc")
            {
              r->SetSlab(slab);
            }
            if (method != "lf")
            {
              r->SetCT(ct); // the ray caster, or the light field's correction
            }
            r->SetNumberOfCorrections(o->corrections);
            r->Update();
            Row row{ static_cast<int>(k), renderer, metric, method,          poses[k],
                     r->GetPose(),        0,        0,      r->GetSeconds(), r->GetNumberOfEvaluations() };
            row.xi = itk::RadiographRegistration::TotalError(row.exact, row.found, range);
            row.mtre =
              itk::RadiographRegistration::MeanTargetRegistrationError(*geometry, row.exact, row.found, points);
            rows.push_back(row);
            std::cout << "pose " << k + 1 << "/" << poses.size() << " " << renderer << " " << metric << " " << method
                      << ": xi " << std::fixed << std::setprecision(2) << row.xi << " %, " << row.seconds << " s"
                      << std::endl;
          }
        }
      }
    }
    itk::PlastimatchProjector::RemoveWorkFolder(folder);

    std::ostringstream md;
    md << "| radiograph | metric | DRRs | cases | median xi (%) | max xi (%) | success (xi < 10 %) | mean abs error "
          "tx, ty, tz (mm) | rx, ry, rz (deg) | median mTRE (mm) | median time (s) | median DRRs |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::map<std::string, std::vector<const Row *>> groups;
    for (const auto & row : rows)
    {
      groups[row.renderer + "|" + row.metric + "|" + row.method].push_back(&row);
    }
    for (const auto & [key, group] : groups)
    {
      std::vector<double> xi, mtre, seconds, evaluations;
      double              axis[6] = { 0, 0, 0, 0, 0, 0 };
      int                 success = 0;
      for (const Row * r : group)
      {
        xi.push_back(r->xi);
        mtre.push_back(r->mtre);
        seconds.push_back(r->seconds);
        evaluations.push_back(static_cast<double>(r->evaluations));
        success += r->xi < 10.0;
        for (int a = 0; a < 6; ++a)
        {
          axis[a] += std::abs(r->exact[a] - r->found[a]) / group.size();
        }
      }
      const Row * r = group.front();
      md << std::fixed << std::setprecision(2) << "| " << r->renderer << " | " << (r->metric == "mi" ? "MI" : "CC")
         << " | " << MethodName(r->method) << " | " << group.size() << " | " << MedianOf(xi) << " | "
         << *std::max_element(xi.begin(), xi.end()) << " | " << success << "/" << group.size() << " | "
         << std::setprecision(3) << axis[0] << ", " << axis[1] << ", " << axis[2] << " | " << axis[3] << ", " << axis[4]
         << ", " << axis[5] << " | " << MedianOf(mtre) << " | " << MedianOf(seconds) << " | " << std::setprecision(0)
         << MedianOf(evaluations) << " |\n";
    }
    if (!skipped.empty())
    {
      md << "\n" << skipped << "\n";
    }
    itk::AtomicFileWriter::Write(o->output, [&](const std::string & temporary) {
      std::ofstream out(temporary);
      out << md.str();
      if (!out.flush())
      {
        throw Error(o->output + ": cannot write");
      }
    });
    if (!o->csv.empty())
    {
      itk::AtomicFileWriter::Write(o->csv, [&](const std::string & temporary) {
        std::ofstream out(temporary);
        out << "pose,renderer,metric,method,exact_tx,exact_ty,exact_tz,exact_rx,exact_ry,exact_rz,found_tx,found_ty,"
               "found_tz,found_rx,found_ry,found_rz,xi_percent,mtre_mm,seconds,evaluations\n";
        out << std::setprecision(9);
        for (const auto & r : rows)
        {
          out << r.pose << "," << r.renderer << "," << r.metric << "," << r.method;
          for (double v : r.exact)
          {
            out << "," << v;
          }
          for (double v : r.found)
          {
            out << "," << v;
          }
          out << "," << r.xi << "," << r.mtre << "," << r.seconds << "," << r.evaluations << "\n";
        }
        if (!out.flush())
        {
          throw Error(o->csv + ": cannot write");
        }
      });
    }
    if (!o->plot.empty())
    {
      std::vector<EvaluationCase> cases;
      for (const auto & r : rows)
      {
        cases.push_back({ r.renderer + " " + (r.metric == "mi" ? "MI" : "CC") + " " + MethodName(r.method),
                          r.pose,
                          r.xi,
                          r.seconds });
      }
      PlotEvaluation(cases, o->plot);
    }
    std::cout << md.str();
  });
}
} // namespace lfdrr
