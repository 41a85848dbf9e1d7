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
#include "itkRegistrationExperiment.h"
#include "itkSimilarityMeasure.h"
#include "itkLightFieldDRRCommon.h"
#include "itkPoseErrorMeasures.h"
#include "itkLightFieldImageFilter.h"
#include "itkRayCastDRRImageFilter.h"

#include <algorithm>
#include <optional>
#include <cmath>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>

namespace itk
{
namespace
{
using Experiment = RegistrationExperiment;

void
RegisterInto(const Experiment::Case & c, Experiment::Record & record)
{
  auto registration = RadiographRegistration::New();
  registration->SetSettings(c.settings);
  if (c.configure)
  {
    c.configure(*registration);
  }
  for (const auto & view : c.views)
  {
    registration->AddView(view);
  }
  if (c.ct)
  {
    registration->SetCT(c.ct);
  }
  registration->Update();
  record.found = registration->GetPose();
  record.xi = PoseErrorMeasures::TotalError(c.exact, record.found, c.settings.range);
  const ProjectionGeometry * geometry =
    c.poseGeometry ? c.poseGeometry.GetPointer() : c.views.front().geometry.GetPointer();
  record.mtre = PoseErrorMeasures::MeanTargetRegistrationError(*geometry, c.exact, record.found, c.targets);
  record.seconds = registration->GetSeconds();
  record.evaluations = registration->GetNumberOfEvaluations();
  record.iterations = registration->GetNumberOfIterations();
  record.status = RegistrationResult::ToName(registration->GetResult().status);
  if (registration->GetResult().wholeCTFirst)
  {
    record.wholeCTFirst = registration->GetResult().wholeCTFirst->pose;
  }
  for (unsigned int v = 0; v < c.views.size(); ++v)
  {
    const auto & result = registration->GetViewResult(v);
    const auto & b = result.collimatorBorders;
    const char * space = v ? " " : "";
    record.similarity += space + Experiment::FormatFixed(result.similarity, 6);
    record.i0 += space + Experiment::FormatFixed(result.i0, 1);
    record.borders += space + std::to_string(b[0]) + "/" + std::to_string(b[1]) + "/" + std::to_string(b[2]) + "/" +
                      std::to_string(b[3]);
  }
}

std::string
Key(const Experiment::Record & r)
{
  return r.volume + "|" + r.pair + "|" + r.radiographs + "|" + r.views + "|" + r.metric + "|" + r.method;
}

double
Maximum(const std::vector<double> & values)
{
  return values.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(values.begin(), values.end());
}

void
Summarise(Experiment::Group & group)
{
  std::vector<double> xi, mtre, seconds, evaluations;
  for (const auto & r : group.records)
  {
    ++group.cases;
    if (!r.error.empty())
    {
      ++group.failed;
      continue;
    }
    xi.push_back(r.xi);
    mtre.push_back(r.mtre);
    seconds.push_back(r.seconds);
    evaluations.push_back(static_cast<double>(r.evaluations));
    group.accurate += r.xi < Experiment::AccurateTotalError;
    group.successes += r.xi < Experiment::SuccessTotalError;
  }
  group.medianXi = LightFieldDRRMedian(xi);
  group.maximumXi = Maximum(xi);
  group.medianMTRE = LightFieldDRRMedian(mtre);
  group.maximumMTRE = Maximum(mtre);
  group.medianSeconds = LightFieldDRRMedian(seconds);
  group.medianEvaluations = LightFieldDRRMedian(evaluations);
  // Each term divided as it is added: the sums `lfdrr evaluate` has always printed, to the last digit.
  const double used = static_cast<double>(xi.size());
  group.meanAbsoluteError.fill(xi.empty() ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  for (const auto & r : group.records)
  {
    if (!r.error.empty())
    {
      continue;
    }
    for (int a = 0; a < 6; ++a)
    {
      group.meanAbsoluteError[a] += std::abs(r.exact[a] - r.found[a]) / used;
    }
  }
}

std::string
Count(std::size_t part, std::size_t whole)
{
  return std::to_string(part) + "/" + std::to_string(whole);
}

std::string
Cell(const Experiment::Group & g, Experiment::Statistic statistic)
{
  using S = Experiment::Statistic;
  const auto & e = g.meanAbsoluteError;
  switch (statistic)
  {
    case S::Volume:
      return g.volume;
    case S::Pair:
      return g.pair;
    case S::Radiographs:
      return g.radiographs;
    case S::Views:
      return g.views;
    case S::Metric:
      return g.metric;
    case S::Method:
      return g.method;
    case S::Cases:
      return std::to_string(g.cases) + (g.failed ? " (" + std::to_string(g.failed) + " failed)" : "");
    case S::MedianXi:
      return Experiment::FormatFixed(g.medianXi, 2);
    case S::MaximumXi:
      return Experiment::FormatFixed(g.maximumXi, 2);
    case S::MedianMTRE:
      return Experiment::FormatFixed(g.medianMTRE, 3);
    case S::MaximumMTRE:
      return Experiment::FormatFixed(g.maximumMTRE, 3);
    case S::MedianSeconds:
      return Experiment::FormatFixed(g.medianSeconds, 3);
    case S::MedianEvaluations:
      return Experiment::FormatFixed(g.medianEvaluations, 0);
    case S::Accurate:
      return Count(g.accurate, g.cases);
    case S::Successes:
      return Count(g.successes, g.cases);
    case S::MeanAbsoluteTranslation:
      return Experiment::FormatFixed(e[0], 3) + ", " + Experiment::FormatFixed(e[1], 3) + ", " +
             Experiment::FormatFixed(e[2], 3);
    case S::MeanAbsoluteRotation:
      return Experiment::FormatFixed(e[3], 3) + ", " + Experiment::FormatFixed(e[4], 3) + ", " +
             Experiment::FormatFixed(e[5], 3);
  }
  return std::string();
}

// Free text may hold commas and quotes: quoted, a quote doubled (RFC 4180).
std::string
Quoted(const std::string & text)
{
  std::string out = "\"";
  for (const char c : text)
  {
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}
} // namespace

std::vector<std::string>
RegistrationExperiment::ParseMetricList(const std::string & list)
{
  std::vector<std::string> metrics;
  std::stringstream        in(list);
  std::string              item;
  while (std::getline(in, item, ','))
  {
    std::string                similarity;
    std::optional<std::string> refinement;
    try
    {
      RadiographRegistration::ParseMetricName(item, similarity, refinement);
    }
    catch (const ExceptionObject &)
    {
      std::string names;
      for (const auto & name : SimilarityMeasure::GetRegisteredNames())
      {
        names += (names.empty() ? "" : ", ") + name;
      }
      lfdrrExceptionMacro("'" << item << "' is not one of the choices (" << names << ", or two joined by '+')");
    }
    metrics.push_back(item);
  }
  return metrics;
}

void
RegistrationExperiment::SetMethodAndMetric(Case & c, const std::string & method, const std::string & metric,
                                           const CTImageType * ct)
{
  using MethodEnum = RadiographRegistrationEnums::Method;
  const MethodEnum chosen = RadiographRegistrationEnums::FromShortName(method);
  RadiographRegistration::ParseMetricName(metric, c.settings.similarity, c.settings.refinementSimilarity);
  if (chosen == MethodEnum::RayCast)
  {
    for (auto & view : c.views)
    {
      view.slab = nullptr;
      view.wholeSlab = nullptr;
    }
  }
  c.ct = chosen == MethodEnum::LightField ? nullptr : ct;
}

RegistrationExperiment::Record
RegistrationExperiment::Register(const Case & experimentCase, Refusals refusals)
{
  Record record;
  record.exact = experimentCase.exact;
  if (refusals == Refusals::Throw)
  {
    RegisterInto(experimentCase, record);
    return record;
  }
  try
  {
    RegisterInto(experimentCase, record);
  }
  catch (const ExceptionObject & e)
  {
    record.error = e.GetDescription();
  }
  catch (const std::exception & e)
  {
    record.error = e.what();
  }
  return record;
}

std::vector<RegistrationExperiment::Record>
RegistrationExperiment::RegisterPlan(const Plan & plan, const std::vector<RadiographRegistration::View> & views,
                                     const Record & labels, const std::vector<Start> & starts,
                                     const std::function<void(const Record &)> & done, Refusals refusals)
{
  std::vector<Record> records;
  for (const auto & [setName, set] : plan.viewSets)
  {
    for (const auto & metric : plan.metrics)
    {
      for (const auto & method : plan.methods)
      {
        for (const auto & start : starts)
        {
          Case c = plan.common;
          c.views.clear();
          for (const std::size_t v : set)
          {
            c.views.push_back(views.at(v));
          }
          SetMethodAndMetric(c, method, metric, plan.ct);
          c.settings.initialPose = start.pose;
          c.exact = labels.exact;
          Record record = Register(c, refusals);
          // The caller's labels, then what this combination adds; the results are Register()'s.
          record.CopyLabelsFrom(labels);
          record.views = setName;
          record.metric = metric;
          record.method = method;
          record.initialMTRE = start.initialMTRE;
          if (done)
          {
            done(record);
          }
          records.push_back(record);
        }
      }
    }
  }
  return records;
}

std::vector<RegistrationExperiment::PoseType>
RegistrationExperiment::SamplePoses(std::mt19937 & generator, unsigned int count, const RangeType & range)
{
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<PoseType>                  poses(count);
  for (auto & pose : poses)
  {
    for (int a = 0; a < 6; ++a)
    {
      pose[a] = range[a] * unit(generator);
    }
  }
  return poses;
}

std::vector<RegistrationExperiment::PoseType>
RegistrationExperiment::SamplePoses(unsigned int seed, unsigned int count, const RangeType & range)
{
  std::mt19937 generator(seed);
  return SamplePoses(generator, count, range);
}

std::vector<RegistrationExperiment::Start>
RegistrationExperiment::SampleStarts(const CaptureRangeProtocol & protocol, const std::vector<PoseType> & truths,
                                     unsigned int count)
{
  if (count == 0)
  {
    return {};
  }
  if (truths.empty())
  {
    lfdrrExceptionMacro("the capture range protocol needs a true pose to start around; none given");
  }
  const auto         mtres = protocol.MakeInitialMTREs(count);
  std::vector<Start> starts;
  for (unsigned int j = 0; j < count; ++j)
  {
    const std::size_t k = j % truths.size();
    starts.push_back({ k, mtres[j], protocol.MakeStartingPose(truths[k], mtres[j], j) });
  }
  return starts;
}

std::vector<RadiographRegistration::RadiographType::Pointer>
RegistrationExperiment::RenderRadiographs(const CTImageType *                              ct,
                                          const std::vector<ProjectionGeometry::Pointer> & geometries,
                                          const PoseType & pose, int threads)
{
  using RadiographType = RadiographRegistration::RadiographType;
  auto rayCast = RayCastDRRImageFilter<CTImageType, RadiographType>::New();
  rayCast->SetInput(ct);
  rayCast->ConvertHUToAttenuationOn();
  rayCast->SetNumberOfThreads(threads);
  std::vector<RadiographType::Pointer> radiographs;
  for (const auto & geometry : geometries)
  {
    rayCast->SetGeometry(geometry);
    rayCast->SetTransform(geometry->MakePoseTransform(pose));
    rayCast->Update();
    RadiographType::Pointer radiograph = rayCast->GetOutput();
    radiograph->DisconnectPipeline();
    radiographs.push_back(radiograph);
  }
  return radiographs;
}

std::pair<double, double>
RegistrationExperiment::LightFieldPSNR(const CTImageType * ct, const ProjectionGeometry * geometry,
                                       const LightSlab * slab, const std::vector<PoseType> & poses, int threads)
{
  using RadiographType = RadiographRegistration::RadiographType;
  auto rayCast = RayCastDRRImageFilter<CTImageType, RadiographType>::New();
  rayCast->SetInput(ct);
  rayCast->SetGeometry(geometry);
  rayCast->ConvertHUToAttenuationOn(); // as the slab's samples
  rayCast->SetNumberOfThreads(threads);
  auto field = LightFieldImageFilter<RadiographType>::New();
  field->SetInput(slab);
  field->SetGeometry(geometry);
  field->SetNumberOfThreads(threads);
  double lowest = std::numeric_limits<double>::infinity(), sum = 0.0;
  for (const auto & pose : poses)
  {
    rayCast->SetPose(pose);
    field->SetPose(pose);
    rayCast->Update();
    field->Update();
    const float * a = rayCast->GetOutput()->GetBufferPointer();
    const float * b = field->GetOutput()->GetBufferPointer();
    const auto    n = rayCast->GetOutput()->GetBufferedRegion().GetNumberOfPixels();
    double        squares = 0.0, peak = 0.0;
    for (std::size_t p = 0; p < n; ++p)
    {
      squares += (double(a[p]) - b[p]) * (double(a[p]) - b[p]);
      peak = std::max(peak, double(a[p]));
    }
    const double psnr = 20.0 * std::log10(peak / std::sqrt(squares / n));
    lowest = std::min(lowest, psnr);
    sum += psnr;
  }
  return { lowest, poses.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / poses.size() };
}

std::string
RegistrationExperiment::Summary(const Record & r)
{
  if (!r.error.empty())
  {
    return "failed: " + r.error;
  }
  return (std::isnan(r.initialMTRE) ? std::string() : "initial mTRE " + FormatFixed(r.initialMTRE, 2) + " mm, ") +
         "xi " + FormatFixed(r.xi, 2) + " %, mTRE " + FormatFixed(r.mtre, 3) + " mm, " + FormatFixed(r.seconds, 2) +
         " s, " + std::to_string(r.evaluations) + " DRRs";
}

void
RegistrationExperiment::AddNoise(RadiographRegistration::RadiographType * image, double fraction,
                                 std::mt19937 & generator, std::normal_distribution<double> & normal)
{
  if (fraction <= 0.0)
  {
    return;
  }
  float *      p = image->GetBufferPointer();
  const auto   n = image->GetBufferedRegion().GetNumberOfPixels();
  const auto   range = std::minmax_element(p, p + n);
  const double sd = fraction * (*range.second - *range.first);
  for (std::size_t i = 0; i < n; ++i)
  {
    p[i] += static_cast<float>(sd * normal(generator));
  }
}

std::vector<RegistrationExperiment::TrialType>
RegistrationExperiment::MakeTrials(const std::vector<Record> & records)
{
  std::vector<TrialType> trials;
  for (const auto & r : records)
  {
    const double finalMTRE = r.error.empty() ? r.mtre : std::numeric_limits<double>::infinity();
    trials.push_back({ r.initialMTRE, finalMTRE, r.seconds, r.evaluations });
  }
  return trials;
}

std::vector<RegistrationExperiment::Group>
RegistrationExperiment::Aggregate(const std::vector<Record> & records, GroupOrder order)
{
  std::vector<Group>                 groups;
  std::map<std::string, std::size_t> index;
  for (const auto & r : records)
  {
    const std::string key = Key(r);
    const auto        found = index.find(key);
    if (found == index.end())
    {
      index.emplace(key, groups.size());
      Group group;
      group.key = key;
      group.volume = r.volume;
      group.pair = r.pair;
      group.radiographs = r.radiographs;
      group.views = r.views;
      group.metric = r.metric;
      group.method = r.method;
      groups.push_back(group);
    }
    groups[found == index.end() ? groups.size() - 1 : found->second].records.push_back(r);
  }
  for (auto & group : groups)
  {
    Summarise(group);
  }
  if (order == GroupOrder::ByKey)
  {
    std::sort(groups.begin(), groups.end(), [](const Group & a, const Group & b) { return a.key < b.key; });
  }
  return groups;
}

void
RegistrationExperiment::WriteCaptureRange(std::ostream & out, const CaptureRangeProtocol & protocol,
                                          const std::vector<Group> & groups)
{
  for (const auto & g : groups)
  {
    const auto          trials = MakeTrials(g.records);
    std::vector<double> seconds;
    for (const auto & t : trials)
    {
      seconds.push_back(t.seconds);
    }
    out << "\n### " << g.radiographs << ", " << g.views << ", " << g.metric << ", " << g.method << ": "
        << g.records.size() << " starts" << (g.failed ? " (" + std::to_string(g.failed) + " refused)" : "")
        << ", median time " << FormatFixed(LightFieldDRRMedian(seconds), 2) << " s\n\n"
        << protocol.ToMarkdown(protocol.MakeBins(trials));
  }
}

void
RegistrationExperiment::WriteMarkdown(std::ostream & out, const std::vector<Group> & groups,
                                      const std::vector<TableColumn> & columns)
{
  out << "|";
  for (const auto & c : columns)
  {
    out << " " << c.header << " |";
  }
  out << "\n|";
  for (std::size_t k = 0; k < columns.size(); ++k)
  {
    out << "---|";
  }
  out << "\n";
  for (const auto & g : groups)
  {
    out << "|";
    for (const auto & c : columns)
    {
      out << " " << Cell(g, c.statistic) << " |";
    }
    out << "\n";
  }
}

void
RegistrationExperiment::WriteCSVHeader(std::ostream & out, const std::vector<CSVColumn> & columns)
{
  const char * separator = "";
  for (const auto & c : columns)
  {
    if (c.field == Field::Exact || c.field == Field::Found || c.field == Field::WholeCTFirst)
    {
      for (const char * axis : { "tx", "ty", "tz", "rx", "ry", "rz" })
      {
        out << separator << c.header << axis;
        separator = ",";
      }
      continue;
    }
    out << separator << c.header;
    separator = ",";
  }
  out << "\n";
}

void
RegistrationExperiment::WriteCSVRow(std::ostream & out, const Record & r, const std::vector<CSVColumn> & columns,
                                    NotANumber notANumber)
{
  std::ostringstream row;
  row << std::setprecision(9);
  auto number = [&row, notANumber](double value) {
    if (!(std::isnan(value) && notANumber == NotANumber::Empty))
    {
      row << value;
    }
  };
  const char * separator = "";
  for (const auto & c : columns)
  {
    row << separator;
    separator = ",";
    switch (c.field)
    {
      case Field::Volume:
        row << r.volume;
        break;
      case Field::Pair:
        row << r.pair;
        break;
      case Field::Radiographs:
        row << r.radiographs;
        break;
      case Field::Views:
        row << r.views;
        break;
      case Field::Metric:
        row << r.metric;
        break;
      case Field::Method:
        row << r.method;
        break;
      case Field::Pose:
        row << r.pose;
        break;
      case Field::Exact:
      case Field::Found:
        for (int a = 0; a < 6; ++a)
        {
          row << (a ? "," : "");
          number(c.field == Field::Exact ? r.exact[a] : r.found[a]);
        }
        break;
      case Field::Xi:
        number(r.xi);
        break;
      case Field::MTRE:
        number(r.mtre);
        break;
      case Field::Seconds:
        number(r.seconds);
        break;
      case Field::Evaluations:
        row << r.evaluations;
        break;
      case Field::Iterations:
        row << r.iterations;
        break;
      case Field::Similarity:
        row << Quoted(r.similarity);
        break;
      case Field::I0:
        row << Quoted(r.i0);
        break;
      case Field::Borders:
        row << Quoted(r.borders);
        break;
      case Field::Error:
        row << Quoted(r.error);
        break;
      case Field::InitialMTRE:
        number(r.initialMTRE);
        break;
      case Field::Status:
        row << Quoted(r.status);
        break;
      case Field::WholeCTFirst:
        for (int a = 0; a < 6; ++a)
        {
          row << (a ? "," : "");
          if (r.wholeCTFirst)
          {
            number((*r.wholeCTFirst)[a]);
          }
        }
        break;
    }
  }
  out << row.str() << "\n";
}

void
RegistrationExperiment::WriteCSV(std::ostream & out, const std::vector<Record> & records,
                                 const std::vector<CSVColumn> & columns, NotANumber notANumber)
{
  WriteCSVHeader(out, columns);
  for (const auto & r : records)
  {
    WriteCSVRow(out, r, columns, notANumber);
  }
}

std::string
RegistrationExperiment::FormatFixed(double value, int digits)
{
  if (!std::isfinite(value))
  {
    return "–";
  }
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}
} // namespace itk
