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
#ifndef itkRegistrationExperiment_h
#define itkRegistrationExperiment_h

#include "LightFieldDRRExport.h"
#include "itkCaptureRangeProtocol.h"
#include "itkRadiographRegistration.h"

#include <functional>
#include <iosfwd>
#include <limits>
#include <random>
#include <optional>
#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationExperiment
 * \brief The experiment driver of `lfdrr evaluate` and of the detector benchmark: seeded poses in a range,
 * registrations recorded one case at a time, the records grouped into medians and counts, Markdown and CSV.
 *
 * An experiment registers radiographs made at known poses, over the combinations of volume, view set, metric
 * and method that its front end chooses, and measures how far each found pose lies from the exact one (the
 * total error xi and the mTRE, PoseErrorMeasures). SamplePoses() draws the poses, uniform in +/- the range from
 * a std::mt19937 (the same seed gives the same poses), and SampleStarts() the starting poses of the capture range
 * protocol (CaptureRangeProtocol) around them; RenderRadiographs() and AddNoise() make radiographs at them.
 * Register() runs one Case into a Record, RegisterPlan() every view set, metric, method and start of one pose's
 * radiographs; Aggregate() groups records by their labels into medians and counts; WriteMarkdown() and
 * WriteCSV() write groups and records with the columns their caller lists, so that each front end keeps the table
 * its readers know.
 *
 * The functions are static and hold no state: the front ends choose the cases and the radiographs, loop over
 * the poses and print the progress that Register's records report.
 *
 * \sa RadiographRegistration, CaptureRangeProtocol, PoseErrorMeasures
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RegistrationExperiment
{
public:
  using PoseType = ProjectionGeometry::PoseType;
  using RangeType = RadiographRegistration::RangeType;
  using PointType = ProjectionGeometry::PointType;
  using CTImageType = RadiographRegistration::CTImageType;
  using TrialType = CaptureRangeProtocol::Trial;

  /** The xi (%) below which a registration counts as accurate, and below which it succeeds (the paper's). */
  static constexpr double AccurateTotalError = 2.0;
  static constexpr double SuccessTotalError = 10.0;

  /** `count` poses, each axis uniform in +/- range from `generator` (six draws per pose, in axis order), which
   * goes on from there (a front end may draw its noise from it). */
  static std::vector<PoseType>
  SamplePoses(std::mt19937 & generator, unsigned int count, const RangeType & range);
  /** The same from a std::mt19937 seeded with `seed`. */
  static std::vector<PoseType>
  SamplePoses(unsigned int seed, unsigned int count, const RangeType & range);

  /** The radiographs of an experiment at `pose`: each geometry's exact ray-cast DRR of the CT (in HU, converted to
   * attenuation), `threads` threads (0: all). */
  static std::vector<RadiographRegistration::RadiographType::Pointer>
  RenderRadiographs(const CTImageType * ct, const std::vector<ProjectionGeometry::Pointer> & geometries,
                    const PoseType & pose, int threads);

  /** Adds Gaussian noise to every pixel, its standard deviation `fraction` of the image's range (max - min), drawn
   * from `normal` (standard) and `generator` pixel after pixel; nothing (and no draw) for a fraction of 0. The
   * caller keeps the distribution across images: it draws its values in pairs. */
  static void
  AddNoise(RadiographRegistration::RadiographType * image, double fraction, std::mt19937 & generator,
           std::normal_distribution<double> & normal);

  /** A starting pose of the capture range protocol: the true pose it belongs to (index into the truths), its
   * initial mTRE and the pose. */
  struct Start
  {
    std::size_t truth{ 0 };
    double      initialMTRE{ 0.0 };
    PoseType    pose{};
  };
  /** `count` starts: start j at the protocol's j-th initial mTRE (MakeInitialMTREs) from truth j mod the number
   * of truths (MakeStartingPose with index j); none for a count of 0. Throws without truths. */
  static std::vector<Start>
  SampleStarts(const CaptureRangeProtocol & protocol, const std::vector<PoseType> & truths, unsigned int count);

  /** One registration: the labels of its case (Aggregate() groups by them), the number and values of its exact
   * pose, what it found and what that cost. */
  struct Record
  {
    std::string   volume, pair, radiographs, views, metric, method;
    unsigned int  pose{ 0 };
    PoseType      exact{};
    PoseType      found{};
    double        initialMTRE{ std::numeric_limits<double>::quiet_NaN() }; //!< the start's; NaN: the nominal pose
    double        xi{ std::numeric_limits<double>::quiet_NaN() };          //!< total error (%)
    double        mtre{ std::numeric_limits<double>::quiet_NaN() };        //!< mean target registration error (mm)
    double        seconds{ 0.0 };
    SizeValueType evaluations{ 0 }; //!< DRRs rendered, all views
    SizeValueType iterations{ 0 };
    //! per view, separated by spaces: similarity at the found pose, I0, collimated borders (left/right/top/bottom)
    std::string similarity, i0, borders;
    std::string error; //!< the refusal's description (Refusals::Record); empty: registered
    //! RegistrationResult::ToName of the result's status ("ok", "at-range-limit", "weak"); empty: refused
    std::string status;
    //! with RegistrationSettings::wholeCTFirst, the first registration's pose; else none
    std::optional<PoseType> wholeCTFirst;

    /** Takes `labels`' labels, pose number and initial mTRE; the results stay. */
    void
    CopyLabelsFrom(const Record & labels)
    {
      volume = labels.volume;
      pair = labels.pair;
      radiographs = labels.radiographs;
      views = labels.views;
      metric = labels.metric;
      method = labels.method;
      pose = labels.pose;
      initialMTRE = labels.initialMTRE;
    }
  };

  /** What one registration needs: its views, the CT (ray casts for views without a slab, the correction of the
   * light field for views with one; null: the light field alone), its settings (range and initial pose among
   * them), the exact pose, and the mTRE's geometry (whose isocenter centres the poses; null: the first view's)
   * and target points (PoseErrorMeasures::TargetPoints). */
  struct Case
  {
    std::vector<RadiographRegistration::View> views;
    CTImageType::ConstPointer                 ct;
    RadiographRegistration::Settings          settings;
    PoseType                                  exact{};
    ProjectionGeometry::ConstPointer          poseGeometry;
    std::vector<PointType>                    targets;
    //! what a caller sets beyond the settings (RadiographRegistration's ITK setters), before Update(); none: nothing
    std::function<void(RadiographRegistration &)> configure;
  };

  /** What Register() does with a refusal of the registration (an exception of Update()): rethrow it, or record
   * its description as the record's error and return. */
  enum class Refusals : uint8_t
  {
    Throw,
    Record
  };

  /** A comma-separated list of metric names (RadiographRegistration::ParseMetricName: a registered measure, or two
   * joined by '+'); throws "'<name>' is not one of the choices (...)" for one that is not. */
  static std::vector<std::string>
  ParseMetricList(const std::string & list);

  /** Chooses how a case renders and compares: `method` "lf" (the light field) keeps the views' slabs and no CT,
   * "rc" (the ray cast) drops the slabs and casts through `ct`, "lfc" keeps both (the light field corrected by ray
   * casts; RadiographRegistrationEnums::FromShortName); `metric` "mi", "cc", "gc" or two joined by '+'
   * (RadiographRegistration::ParseMetricName) sets the settings' similarities. Throws for other names. */
  static void
  SetMethodAndMetric(Case & experimentCase, const std::string & method, const std::string & metric,
                     const CTImageType * ct);

  /** Registers one case: found pose, xi (over the settings' range), mTRE, seconds, DRRs, iterations and each
   * view's result. Only the record's exact pose and results are filled; the labels, pose number and initial mTRE
   * are the caller's. */
  static Record
  Register(const Case & experimentCase, Refusals refusals = Refusals::Throw);

  /** What an experiment registers for each pose's radiographs: every view set (a name, the indices of its views)
   * with every metric and method (SetMethodAndMetric's names), from every start; each a case made of `common`
   * (its settings, the mTRE's geometry and target points; its views, CT and exact pose are replaced). */
  struct Plan
  {
    std::vector<std::pair<std::string, std::vector<std::size_t>>> viewSets;
    std::vector<std::string>                                      metrics;
    std::vector<std::string>                                      methods;
    CTImageType::ConstPointer                                     ct; //!< for the methods rc and lfc
    Case                                                          common;
  };
  /** Registers the plan on `views` (their radiographs, geometries and slabs) in the order view set, metric, method,
   * start, and returns the records: each is `labels` (its labels, pose number and exact pose) with the view set's
   * name, the metric, the method and the start's initial mTRE set, and `done` (if any) is called with it as it
   * ends, to show progress. Refusals as Register(). */
  static std::vector<Record>
  RegisterPlan(const Plan & plan, const std::vector<RadiographRegistration::View> & views, const Record & labels,
               const std::vector<Start> & starts, const std::function<void(const Record &)> & done = {},
               Refusals refusals = Refusals::Throw);

  /** A registration's outcome in one line, for progress: "initial mTRE 4.00 mm, xi 0.53 %, mTRE 0.412 mm, 1.23 s,
   * 812 DRRs" (the initial mTRE only for a start's record), or "failed: " and its error. */
  static std::string
  Summary(const Record & record);

  /** The light field's fidelity: the PSNR (dB, the peak the exact DRR's maximum) of `slab`'s DRRs against exact
   * ray casts of `ct` (in HU, converted to attenuation as the slab's samples) through `geometry` at each of `poses`,
   * `threads` threads (0: all); the lowest and the mean. */
  static std::pair<double, double>
  LightFieldPSNR(const CTImageType * ct, const ProjectionGeometry * geometry, const LightSlab * slab,
                 const std::vector<PoseType> & poses, int threads);

  /** The protocol's trials of the records: initial and final mTRE, seconds, DRRs; a refused registration has an
   * infinite final mTRE (it failed). */
  static std::vector<TrialType>
  MakeTrials(const std::vector<Record> & records);

  /** The records of one case label (volume, pair, radiographs, views, metric, method) and their summary; the
   * statistics leave the refused records out (NaN where none is left), `cases` counts them. */
  struct Group
  {
    std::string         key; //!< the labels joined by '|'
    std::string         volume, pair, radiographs, views, metric, method;
    std::vector<Record> records; //!< in the order given
    std::size_t         cases{ 0 };
    std::size_t         failed{ 0 };
    std::size_t         accurate{ 0 };  //!< xi < AccurateTotalError
    std::size_t         successes{ 0 }; //!< xi < SuccessTotalError
    double              medianXi{ 0.0 };
    double              maximumXi{ 0.0 };
    double              medianMTRE{ 0.0 };
    double              maximumMTRE{ 0.0 };
    double              medianSeconds{ 0.0 };
    double              medianEvaluations{ 0.0 };
    PoseType            meanAbsoluteError{}; //!< per axis, |exact - found| (mm, degrees)
  };
  /** The order of the groups: that of their first records, or their keys' (sorted as strings). */
  enum class GroupOrder : uint8_t
  {
    AsRun,
    ByKey
  };
  static std::vector<Group>
  Aggregate(const std::vector<Record> & records, GroupOrder order = GroupOrder::AsRun);

  /** What a column of WriteMarkdown() shows of a group. Numbers have fixed digits (xi 2, mTRE, seconds and the
   * mean errors 3, DRRs 0) and "–" for NaN; Cases is "n" or "n (k failed)", Accurate and Successes "k/n", the mean
   * absolute errors "x, y, z". */
  enum class Statistic : uint8_t
  {
    Volume,
    Pair,
    Radiographs,
    Views,
    Metric,
    Method,
    Cases,
    MedianXi,
    MaximumXi,
    MedianMTRE,
    MaximumMTRE,
    MedianSeconds,
    MedianEvaluations,
    Accurate,
    Successes,
    MeanAbsoluteTranslation,
    MeanAbsoluteRotation
  };
  struct TableColumn
  {
    std::string header;
    Statistic   statistic;
  };
  /** One Markdown table: the headers, the separator line, a row per group. */
  static void
  WriteMarkdown(std::ostream & out, const std::vector<Group> & groups, const std::vector<TableColumn> & columns);

  /** The capture range of each group: a heading "### radiographs, views, metric, method: n starts (k refused),
   * median time t s" and the protocol's table of the bins of its trials (MakeTrials: a refused start failed). */
  static void
  WriteCaptureRange(std::ostream & out, const CaptureRangeProtocol & protocol, const std::vector<Group> & groups);

  /** What a CSV column holds of a record. Exact and Found are six columns, whose headers are the column's header
   * followed by tx, ty, tz, rx, ry, rz; Similarity, I0, Borders and Error are quoted. Numbers are written with 9
   * significant digits. */
  enum class Field : uint8_t
  {
    Volume,
    Pair,
    Radiographs,
    Views,
    Metric,
    Method,
    Pose,
    Exact,
    Found,
    Xi,
    MTRE,
    Seconds,
    Evaluations,
    Iterations,
    Similarity,
    I0,
    Borders,
    Error,
    InitialMTRE,
    Status,
    WholeCTFirst //!< six columns, the header's name followed by tx ... rz; empty without a first registration
  };
  struct CSVColumn
  {
    std::string header;
    Field       field;
  };
  /** How a CSV writes a NaN: an empty field, or as the stream prints it ("nan"). */
  enum class NotANumber : uint8_t
  {
    Empty,
    Printed
  };
  static void
  WriteCSVHeader(std::ostream & out, const std::vector<CSVColumn> & columns);
  static void
  WriteCSVRow(std::ostream & out, const Record & record, const std::vector<CSVColumn> & columns, NotANumber notANumber);
  /** The header and a row per record. */
  static void
  WriteCSV(std::ostream & out, const std::vector<Record> & records, const std::vector<CSVColumn> & columns,
           NotANumber notANumber);

  /** `value` with `digits` fixed digits, "–" when it is not finite: how the tables write numbers. */
  static std::string
  FormatFixed(double value, int digits);
};
} // namespace itk

#endif
