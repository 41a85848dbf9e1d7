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
// lightfielddrr.register(), track() and total_error().
#include "lightfielddrrCTRegion.h"
#include "lightfielddrrPython.h"

#include "itkPoseErrorMeasures.h"
#include "itkRadiographReader.h"
#include "itkRadiographRegistration.h"
#include "itkRegistrationResultJSON.h"
#include "itkRegistrationTracker.h"
#include "itkSpatialRegistrationFile.h"
#include "itkTrackingStream.h"

#include <algorithm>

namespace lightfielddrr
{
namespace
{
// A (rows, columns) array on the geometry's detector grid as a float image (borrowed: the registration copies
// the pixels into its fixed images) or, for a mask, as the non-zero pixels (copied).
DRRImageType::Pointer
RadiographImage(const py::array & radiograph, const Geometry & geometry, const std::string & name, FloatArray & array)
{
  array = FloatArray::ensure(radiograph);
  if (!array)
  {
    throw Error(name + ": the array cannot be converted to float32");
  }
  const auto & detector = geometry.geometry->GetDetectorSize();
  if (array.ndim() != 2 || static_cast<itk::SizeValueType>(array.shape(0)) != detector[1] ||
      static_cast<itk::SizeValueType>(array.shape(1)) != detector[0])
  {
    std::string shape;
    for (py::ssize_t k = 0; k < array.ndim(); ++k)
    {
      shape += (k ? "x" : "") + std::to_string(array.shape(k));
    }
    throw Error(name + ": the array's shape is " + shape + " but the geometry's detector needs (rows, columns) = (" +
                std::to_string(detector[1]) + ", " + std::to_string(detector[0]) + ")");
  }
  const float * p = array.data();
  if (std::any_of(p, p + array.size(), [](float x) { return !std::isfinite(x); }))
  {
    throw Error(name + ": the radiograph holds NaN or infinite pixels");
  }
  auto image = DRRImageType::New();
  geometry.geometry->SetDetectorGridOf(image.GetPointer());
  image->SetBufferedRegion(image->GetLargestPossibleRegion());
  image->GetPixelContainer()->SetImportPointer(
    const_cast<float *>(p), static_cast<itk::SizeValueType>(array.size()), false);
  return image;
}

itk::RadiographRegistration::MaskImageType::Pointer
MaskImage(const py::array & mask, const Geometry & geometry, const std::string & name)
{
  FloatArray values;
  const auto image = RadiographImage(mask, geometry, name, values);
  auto       out = itk::RadiographRegistration::MaskImageType::New();
  out->CopyInformation(image);
  out->SetRegions(image->GetLargestPossibleRegion());
  out->Allocate();
  std::transform(values.data(), values.data() + values.size(), out->GetBufferPointer(), [](float x) {
    return static_cast<unsigned char>(x != 0.0f);
  });
  return out;
}

// One view dict of register()'s views=[...] and track()'s views (the keys radiograph, geometry, slab, mask, roi,
// weight, as --xray, --geometry, --slab, --mask, --roi, --weight): with `radiograph` its array is the view's
// radiograph (borrowed into `pixels`) and required, without it any given is ignored (a tracker's frames come
// later). `geometry` is set to the view's.
itk::RadiographRegistration::View
ParseView(const py::handle & item, const std::string & name, bool radiograph, Geometry & geometry, FloatArray & pixels)
{
  const std::string required = radiograph ? "radiograph and geometry" : "geometry";
  if (!py::isinstance<py::dict>(item))
  {
    throw Error(name + ": each view is a dict with " + required + " (optionally slab, mask, roi, weight)");
  }
  const auto view = item.cast<py::dict>();
  for (const auto & key : view)
  {
    const auto text = key.first.cast<std::string>();
    // whole_slab: register()'s first registration of the whole CT (whole_ct_first=); track() has none.
    if (text != "radiograph" && text != "geometry" && text != "slab" && !(text == "whole_slab" && radiograph) &&
        text != "mask" && text != "weight" && text != "roi")
    {
      throw Error(name + ": unknown key '" + text + "' (radiograph, geometry, slab, " +
                  (radiograph ? "whole_slab, " : "") + "mask, roi, weight" +
                  (radiograph ? ")" : "; radiograph ignored)"));
    }
  }
  if ((radiograph && !view.contains("radiograph")) || !view.contains("geometry"))
  {
    throw Error(name + ": " + required + (radiograph ? " are" : " is") + " required");
  }
  itk::RadiographRegistration::View v;
  geometry = view["geometry"].cast<Geometry>();
  v.geometry = geometry.geometry;
  if (radiograph)
  {
    v.radiograph = RadiographImage(view["radiograph"].cast<py::array>(), geometry, name + "['radiograph']", pixels);
  }
  v.name = name;
  if (view.contains("slab") && !view["slab"].is_none())
  {
    v.slab = view["slab"].cast<Slab>().slab;
    v.slabName = name + "['slab']";
  }
  if (view.contains("whole_slab") && !view["whole_slab"].is_none())
  {
    v.wholeSlab = view["whole_slab"].cast<Slab>().slab;
    v.wholeSlabName = name + "['whole_slab']";
  }
  if (view.contains("mask") && !view["mask"].is_none())
  {
    v.mask = MaskImage(view["mask"].cast<py::array>(), geometry, name + "['mask']");
    v.maskName = name + "['mask']";
  }
  if (view.contains("roi") && !view["roi"].is_none())
  {
    v.roi = itk::RadiographPreparation::ParseROI(view["roi"].cast<std::string>(), name + "['roi']");
  }
  if (view.contains("weight"))
  {
    v.weight = view["weight"].cast<double>();
  }
  return v;
}

// tolerance=(mm, degrees), as --tolerance, checked by the library.
void
CheckTolerance(const std::vector<double> & tolerance)
{
  if (tolerance.size() != 2)
  {
    throw Error("tolerance: give (mm, degrees), two numbers");
  }
  try
  {
    itk::PatientPosition::VerifyTolerance(tolerance[0], tolerance[1], "tolerance");
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(e.GetDescription());
  }
}

// `lfdrr register`: one radiograph (radiograph=, geometry=, slab=) or several (views=[{radiograph, geometry,
// slab, mask, weight}, ...]).
py::dict
Register(const std::optional<py::array> & radiograph, const std::optional<Geometry> & geometry,
         const std::optional<CT> & ct, const std::optional<Slab> & slab, const std::optional<std::string> & metric,
         const std::vector<double> & initialPose, const std::vector<double> & range, const std::optional<int> & threads,
         double stepTolerance, unsigned int maximumIterations, unsigned int corrections,
         const std::optional<py::list> & views, const std::string & xrayType, double i0, bool collimator,
         const std::string & pyramid, const std::vector<double> & tolerance, const std::optional<double> & huMin,
         const std::optional<double> & huMax, const std::optional<std::vector<double>> & ctBox,
         const std::string & boxMode, const std::optional<std::string> & roi, const std::optional<py::object> & markers,
         const std::optional<std::string> & method, const std::optional<double> & markerMaxLength, double restarts,
         double boxTaper, const std::optional<Slab> & wholeSlab, const std::optional<std::string> & wholeCTFirst,
         unsigned int restartRounds, unsigned int restartSteps)
{
  const auto ctRegion = MakeCTRegion(huMin, huMax, ctBox, boxMode, boxTaper);
  CheckTolerance(tolerance);
  std::string                similarity;
  std::optional<std::string> refinementSimilarity;
  itk::RadiographRegistration::ParseMetricName(
    metric.value_or(itk::RegistrationSettings::DefaultMetricNameFor(ctRegion)), similarity, refinementSimilarity);
  const auto type = itk::RadiographRegistrationEnums::RadiographFromShortName(xrayType);
  const auto init = ToSix(initialPose, "init");
  const auto r = ToSix(range, "range");
  itk::LightSlabGeometry::VerifyPoseRange(r, "range");
  itk::LightSlabGeometry::VerifyPoseInRange(init, r, "the range given for init");
  using Registration = itk::RadiographRegistration;
  CheckRange(stepTolerance, Registration::MinimumStepTolerance, Registration::MaximumStepTolerance, "step_tolerance");
  CheckRange(maximumIterations, 1, Registration::MaximumIterationsLimit, "max_iterations");
  CheckRange(corrections, 0, Registration::MaximumNumberOfCorrections, "corrections");
  const int n = Threads(threads);

  // Update() refuses a slab for another geometry or from another CT, a range beyond the slab's, a source
  // inside the CT, masks off the grid and views that cannot share a pose, naming the arguments as they are
  // called here.
  auto                    registration = itk::RadiographRegistration::New();
  std::vector<FloatArray> borrowed; // the radiographs' pixels, alive until Update() has copied them
  if (views)
  {
    if (radiograph || geometry || slab || wholeSlab)
    {
      throw Error("register: give views=[...] or radiograph=, geometry= (and slab=, whole_slab=), not both");
    }
    if (views->empty())
    {
      throw Error("views: the list is empty");
    }
    std::size_t k = 0;
    for (const auto & item : *views)
    {
      Geometry g;
      borrowed.emplace_back();
      registration->AddView(ParseView(item, "views[" + std::to_string(k++) + "]", true, g, borrowed.back()));
    }
  }
  else
  {
    if (!radiograph || !geometry)
    {
      throw Error("register: give radiograph= and geometry= (one view) or views=[...]");
    }
    itk::RadiographRegistration::View v;
    v.geometry = geometry->geometry;
    borrowed.emplace_back();
    v.radiograph = RadiographImage(*radiograph, *geometry, "radiograph", borrowed.back());
    v.name = "radiograph";
    if (slab)
    {
      v.slab = slab->slab;
      v.slabName = "slab";
    }
    if (wholeSlab)
    {
      v.wholeSlab = wholeSlab->slab;
      v.wholeSlabName = "whole_slab";
    }
    if (roi)
    {
      v.roi = itk::RadiographPreparation::ParseROI(*roi, "roi");
    }
    registration->AddView(v);
  }
  if (!ct && !registration->GetSlab())
  {
    throw Error("register: give ct= (ray-cast DRRs), slab= (light-field DRRs), or both (the light field "
                "corrected by ray casts)");
  }
  if (ct)
  {
    registration->SetCT(ct->image);
    registration->SetCTName("ct");
  }
  if (method && *method != "markers" && *method != "intensity" && *method != "markers+intensity")
  {
    throw Error("method: 'markers', 'intensity' or 'markers+intensity', not '" + *method + "'");
  }
  if (method && *method != "intensity" && !markers)
  {
    throw Error("method: '" + *method + "' needs markers= ('auto', a CSV or RT Structure Set path, or points)");
  }
  if (markers && !(method && *method == "intensity"))
  {
    if (!ct)
    {
      throw Error("markers: needs ct= (the markers are the CT's)");
    }
    // 'auto', a file, or points (CT world mm): the library reads, detects and checks them.
    std::vector<itk::CTMarker> list;
    if (py::isinstance<py::str>(*markers))
    {
      auto detector = itk::CTMarkerDetector::New(); // 'auto': the markers inside ct_box, else about the isocenter
      detector->SetRegistrationRegion(ctRegion, registration->GetView(0).geometry->GetIsocenter());
      if (markerMaxLength)
      {
        detector->SetMaximumLengthMm(*markerMaxLength);
      }
      list = itk::MarkerRegistration::ReadCTMarkers(markers->cast<std::string>(), ct->image, "ct", "", detector);
    }
    else
    {
      std::vector<itk::MarkerRegistration::PointType> points;
      for (const auto & item : markers->cast<py::list>())
      {
        points.push_back(ToPoint(item.cast<std::vector<double>>(), "markers"));
        list.push_back(itk::CTMarker{ points.back(), 0.0, 0.0 });
      }
      if (list.empty())
      {
        throw Error("markers: the list is empty");
      }
      itk::MarkerRegistration::VerifyMarkersInside(points, ct->image, "markers", 5.0);
      itk::CTMarkerDetector::CheckSeparation(list, "markers");
    }
    registration->SetCTMarkers(list);
  }
  itk::RadiographRegistration::Settings settings;
  settings.similarity = similarity;
  settings.initialPose = init;
  settings.range = r;
  settings.numberOfThreads = n;
  settings.stepTolerance = stepTolerance;
  settings.maximumIterations = maximumIterations;
  settings.numberOfCorrections = corrections;
  settings.radiograph = type;
  settings.i0 = i0;
  settings.collimator = collimator;
  settings.refinementSimilarity = refinementSimilarity;
  settings.couchToleranceMm = tolerance[0];
  settings.couchToleranceDegrees = tolerance[1];
  settings.ctRegion = ctRegion;
  settings.registrationMethod = method.value_or("");
  settings.restartDegrees = restarts;                // Verify() refuses a bad value, naming restartDegrees
  settings.restartRounds = restartRounds;            // Verify() refuses a bad value, naming restartRounds
  settings.restartSteps = restartSteps;              // Verify() refuses a bad value, naming restartSteps
  settings.wholeCTFirst = wholeCTFirst.value_or(""); // Verify() refuses an unknown measure or one without a region
  try
  {
    settings.shrinkFactors = itk::RadiographRegistration::ParseShrinkFactors(pyramid);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(std::string("pyramid: ") + e.GetDescription());
  }
  registration->SetSettings(settings);
  Interruptible interruptible;
  interruptible.OnEvent(
    registration->GetOptimizer(), itk::IterationEvent(), [&registration]() { registration->RequestAbort(); });
  interruptible.Run([&]() { registration->Update(); });
  py::dict result = py::module_::import("json").attr("loads")(registration->GetResultAsJSON());
  for (const char * key : { "pose", "initial_pose", "range" })
  {
    result[key] = py::tuple(result[key]);
  }
  py::list resultViews = result["views"];
  for (unsigned int k = 0; k < registration->GetNumberOfViews(); ++k)
  {
    const auto & drr = registration->GetViewResult(k).finalDRR;
    resultViews[k]["drr"] = drr ? py::object(ToArray(drr, false)) : py::none(); // none by markers alone
  }
  result["drr"] = registration->GetFinalDRR() ? py::object(ToArray(registration->GetFinalDRR(), false)) : py::none();
  return result;
}
// `lfdrr track`: the views once (register()'s view dicts, their radiographs ignored), then a frame set at a time
// from the iterable `frames` (one array or file path per view), each yielded as a dict of the CSV's columns.
class Tracking
{
public:
  Tracking(const py::list & views, const py::iterable & frames, const std::optional<CT> & ct,
           const std::string & metric, const std::vector<double> & initialPose, const std::vector<double> & range,
           const std::optional<int> & threads, const std::string & xrayType, double i0, bool collimator,
           const std::string & pyramid, const std::vector<double> & tolerance,
           const std::optional<std::vector<double>> & jump, bool prediction)
    : m_Frames(py::iter(frames))
  {
    CheckTolerance(tolerance);
    if (i0 > 0.0 && xrayType != "intensity")
    {
      throw Error("i0: only with xray_type='intensity'");
    }
    itk::RegistrationSettings settings;
    itk::RadiographRegistration::ParseMetricName(metric, settings.similarity, settings.refinementSimilarity);
    settings.radiograph = itk::RadiographRegistrationEnums::RadiographFromShortName(xrayType);
    settings.initialPose = ToSix(initialPose, "init");
    settings.range = ToSix(range, "range");
    itk::LightSlabGeometry::VerifyPoseRange(settings.range, "range");
    itk::LightSlabGeometry::VerifyPoseInRange(settings.initialPose, settings.range, "the range given for init");
    settings.numberOfThreads = Threads(threads);
    settings.i0 = i0;
    settings.collimator = collimator;
    settings.couchToleranceMm = tolerance[0];
    settings.couchToleranceDegrees = tolerance[1];
    if (!pyramid.empty())
    {
      try
      {
        settings.shrinkFactors = itk::RadiographRegistration::ParseShrinkFactors(pyramid);
      }
      catch (const itk::ExceptionObject & e)
      {
        throw Error(std::string("pyramid: ") + e.GetDescription());
      }
    }
    m_Tracker = itk::RegistrationTracker::New();
    if (jump)
    {
      if (jump->size() != 2)
      {
        throw Error("jump: give (mm, degrees), two numbers");
      }
      m_Tracker->SetJumpThreshold((*jump)[0], (*jump)[1]);
    }
    if (views.empty())
    {
      throw Error("views: the list is empty");
    }
    std::size_t k = 0;
    bool        slabs = false;
    for (const auto & item : views)
    {
      FloatArray unused;
      m_Geometries.emplace_back();
      const auto v = ParseView(item, "views[" + std::to_string(k++) + "]", false, m_Geometries.back(), unused);
      slabs = slabs || v.slab;
      m_Tracker->AddView(v);
    }
    if (!ct && !slabs)
    {
      throw Error("track: give each view a slab (light-field DRRs) or ct= (ray-cast DRRs)");
    }
    if (ct && !slabs)
    {
      m_Tracker->SetCT(ct->image);
    }
    m_Tracker->SetPrediction(prediction);
    m_Tracker->SetSettings(itk::RegistrationTracker::MakeTrackingSettings(settings));
  }

  py::dict
  Next()
  {
    // The next frame set, or the end; a frame set that fails is not tried again.
    const auto item = py::reinterpret_steal<py::object>(PyIter_Next(m_Frames.ptr()));
    if (!item)
    {
      if (PyErr_Occurred())
      {
        throw py::error_already_set();
      }
      throw py::stop_iteration();
    }
    const auto        f = static_cast<unsigned int>(m_Tracker->GetFrames().size());
    const std::string frameName = "frames[" + std::to_string(f) + "]";
    const auto        views = m_Tracker->GetNumberOfViews();
    if (py::isinstance<py::str>(item) || py::isinstance<py::array>(item) || !py::isinstance<py::sequence>(item) ||
        py::len(item) != views)
    {
      throw Error(frameName + ": give a sequence of " + std::to_string(views) +
                  " radiographs (an array or a file path per view)");
    }
    std::vector<itk::RegistrationTracker::RadiographType::ConstPointer> set;
    std::vector<std::string>                                            names;
    std::vector<FloatArray>                                             borrowed(views);
    const auto                                                          sequence = item.cast<py::sequence>();
    for (unsigned int k = 0; k < views; ++k)
    {
      const py::object  element = sequence[k];
      const std::string name = frameName + "[" + std::to_string(k) + "]";
      if (py::isinstance<py::str>(element))
      {
        const auto path = element.cast<std::string>();
        set.push_back(itk::RegistrationTracker::ReadFrame(path, *m_Geometries[k].geometry, k, f));
        names.push_back(path);
      }
      else
      {
        // Copied: the tracker keeps the frame's images after Track(), the array may go.
        const auto borrowedImage = RadiographImage(element.cast<py::array>(), m_Geometries[k], name, borrowed[k]);
        auto       image = DRRImageType::New();
        image->CopyInformation(borrowedImage);
        image->SetRegions(borrowedImage->GetLargestPossibleRegion());
        image->Allocate();
        std::copy(borrowed[k].data(), borrowed[k].data() + borrowed[k].size(), image->GetBufferPointer());
        set.push_back(image.GetPointer());
        names.push_back(name);
      }
    }
    Interruptible interruptible;
    auto *        registration = m_Tracker->GetRegistration();
    interruptible.OnEvent(
      registration->GetOptimizer(), itk::IterationEvent(), [registration]() { registration->RequestAbort(); });
    const itk::RegistrationTracker::Frame * frame = nullptr;
    interruptible.Run([&]() { frame = &m_Tracker->Track(set, names); });
    py::dict out;
    out["frame"] = frame->index;
    out["pose"] = ToTuple(frame->pose.data(), 6);
    out["start"] = ToTuple(frame->start.data(), 6);
    out["seconds"] = frame->seconds;
    out["status"] = itk::RegistrationTracker::ToName(frame->status);
    out["reasons"] = frame->reasons;
    out["evaluations"] = frame->evaluations;
    // RESULT.json's couch object, written by the library.
    out["couch"] = py::module_::import("json").attr("loads")(itk::RegistrationResultJSON::FormatCouch(frame->couch));
    return out;
  }

private:
  itk::RegistrationTracker::Pointer m_Tracker;
  std::vector<Geometry>             m_Geometries;
  py::object                        m_Frames; //!< the frames' Python iterator
};

// A 4 x 4 matrix as a NumPy array.
py::array
MatrixArray(const itk::SpatialRegistrationFile::MatrixType & m)
{
  py::array_t<double> out({ 4, 4 });
  auto                view = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 4; ++r)
  {
    for (py::ssize_t c = 0; c < 4; ++c)
    {
      view(r, c) = m[r][c];
    }
  }
  return std::move(out);
}

// The isocenter of a point (3 numbers) or a Geometry.
itk::ProjectionGeometry::PointType
IsocenterOf(const py::object & given, const std::string & name)
{
  if (py::isinstance<Geometry>(given))
  {
    return given.cast<Geometry>().geometry->GetIsocenter();
  }
  return ToPoint(given.cast<std::vector<double>>(), name);
}

// `write_registration`: the pose of `result` (register()'s dict, or six numbers) as a DICOM REG in the CT's study
// and frame; each view a path (an RT Image or a geometry file), a Geometry or a register() view dict.
std::string
WriteRegistration(const std::string & path, const py::object & result, const std::optional<std::string> & ct,
                  const py::list & views, const std::optional<py::object> & isocenter, const std::string & description)
{
  const py::object         pose = py::isinstance<py::dict>(result) ? result.cast<py::dict>()["pose"] : result;
  const auto               v = ToSix(pose.cast<std::vector<double>>(), "result['pose']");
  std::vector<std::string> paths;
  std::optional<itk::ProjectionGeometry::PointType> iso;
  if (isocenter)
  {
    iso = IsocenterOf(*isocenter, "isocenter");
  }
  std::size_t k = 0;
  for (const auto & item : views)
  {
    const std::string name = "views[" + std::to_string(k++) + "]";
    py::object        view = py::reinterpret_borrow<py::object>(item);
    if (py::isinstance<py::dict>(view) && view.cast<py::dict>().contains("geometry"))
    {
      view = view.cast<py::dict>()["geometry"];
    }
    if (py::isinstance<py::str>(view))
    {
      paths.push_back(view.cast<std::string>());
      if (!iso)
      {
        iso = itk::RadiographReader::ReadGeometry(paths.back())->GetIsocenter();
      }
    }
    else if (py::isinstance<Geometry>(view))
    {
      if (!iso)
      {
        iso = view.cast<Geometry>().geometry->GetIsocenter();
      }
    }
    else
    {
      throw Error(name + ": a view is a path (RT Image or geometry file), a Geometry or a register() view dict");
    }
  }
  if (!iso)
  {
    throw Error("write_registration: give views (their isocenter) or isocenter=");
  }
  return itk::SpatialRegistrationFile::WriteForFiles(path, v, *iso, ct ? *ct : "", paths, description);
}

py::dict
ReadRegistration(const std::string & path, const std::optional<py::object> & isocenter)
{
  const auto reg = itk::SpatialRegistrationFile::Read(path);
  py::dict   out;
  out["sop_instance_uid"] = reg.sopInstanceUID;
  out["frame_of_reference_uid"] = reg.frameOfReferenceUID;
  out["study_instance_uid"] = reg.studyInstanceUID;
  out["patient_id"] = reg.patientID;
  out["content_description"] = reg.contentDescription;
  py::list registrations;
  for (const auto & r : reg.registrations)
  {
    py::dict item;
    item["frame_of_reference_uid"] = r.frameOfReferenceUID;
    item["matrix"] = MatrixArray(r.matrix);
    item["matrix_type"] = r.matrixType;
    item["images"] = r.images;
    registrations.append(item);
  }
  out["registrations"] = registrations;
  const auto & moving = reg.Moving();
  out["moving_frame_of_reference_uid"] = moving.frameOfReferenceUID;
  out["matrix"] = MatrixArray(moving.matrix);
  if (isocenter)
  {
    const auto pose = reg.Pose(IsocenterOf(*isocenter, "isocenter"));
    out["pose"] = ToTuple(pose.data(), 6);
  }
  return out;
}
} // namespace

void
AddRegistration(py::module_ & m)
{
  m.def(
    "register",
    &Register,
    "radiograph"_a = py::none(),
    "geometry"_a = py::none(),
    "ct"_a = py::none(),
    "slab"_a = py::none(),
    "metric"_a = py::none(),
    "init"_a = std::vector<double>(6, 0.0),
    "range"_a = std::vector<double>(6, 5.0),
    "threads"_a = py::none(),
    "step_tolerance"_a = 0.1,
    "max_iterations"_a = 100,
    "corrections"_a = 4,
    "views"_a = py::none(),
    "xray_type"_a = "line-integral",
    "i0"_a = 0.0,
    "collimator"_a = true,
    "pyramid"_a = "auto",
    "tolerance"_a = std::vector<double>{ 2.0, 1.0 },
    "hu_min"_a = py::none(),
    "hu_max"_a = py::none(),
    "ct_box"_a = py::none(),
    "box_mode"_a = "shadow",
    "roi"_a = py::none(),
    "markers"_a = py::none(),
    "method"_a = py::none(),
    "marker_max_length"_a = py::none(),
    "restarts"_a = 0.0,
    "box_taper"_a = 0.0,
    "whole_slab"_a = py::none(),
    "whole_ct_first"_a = py::none(),
    "restart_rounds"_a = 1,
    "restart_steps"_a = 1,
    "Registers a radiograph (rows, columns array on the geometry's detector) to the CT (ct=, ray-cast DRRs), "
    "its light slab (slab=), or both (light-field DRRs corrected by at most `corrections` rounds of ray casts), "
    "as `lfdrr register`; or several at one pose: views=[{'radiograph': array, 'geometry': g, 'slab': s, "
    "'mask': array (non-zero = use), 'weight': w}, ...]. metric 'mi', 'cc', 'gc' or 'pgc', or two joined by '+' (the "
    "first run's and the refinement's, 'mi+gc'; None, the default: 'mi+gc', 'gc' with hu_min, hu_max or ct_box); "
    "xray_type 'intensity' "
    "converts detector intensities to -ln(I/I0) (i0=0: estimated); collimator=True leaves collimated borders out; "
    "pyramid 'auto' (none within +/-5 mm / 5 deg, '4,2,1' beyond) or binning factors '4,2,1' ending in 1. "
    "Returns a dict with the RESULT.json keys (pose, metric, method, cost, evaluations, iterations, seconds, "
    "initial_pose, range, pyramid, radiograph_type, views with each view's similarity and drr, and "
    "correction_rounds with "
    "both, couch: the couch correction in table-top axes with within_tolerance judged against tolerance=(mm, "
    "degrees)) and drr, view 0's final DRR. hu_min, hu_max, ct_box (x0, y0, z0, x1, y1, z1 mm), box_mode, box_taper: "
    "the "
    "part of the CT registered, as --hu-min, --hu-max, --ct-box, --box-mode, --box-taper (slabs must have been "
    "computed "
    "with the same; with a box each view compares only its shadow); roi= (one view) or a view's 'roi': "
    "'x0,y0,x1,y1' or 'x,y;x,y;x,y' in pixels, as --roi. markers= (with ct=): 'auto' (found in the CT), a CSV "
    "or RT Structure Set path, or a list of (x, y, z) CT world mm, as --markers; method= 'markers' (the pose from "
    "the markers alone: no slab needed, no DRR: drr None), 'markers+intensity' (the default with markers: the "
    "markers' pose starts the intensity registration) or 'intensity' (markers ignored); the dict then has "
    "registration_method, markers, degrees_of_freedom and marker_registration as RESULT.json. 'auto' keeps the "
    "markers inside ct_box, else within 60 mm of the isocenter, at most marker_max_length mm long (default 10), as "
    "--marker-max-length. restarts= degrees (0: none), as --restarts: the final measure at full resolution again "
    "from the answer turned by +/- restarts about each axis through ct_box's centre, the best kept. "
    "whole_ct_first= a measure ('mi+gc'), as --whole-ct-first: the whole CT registered first (with slabs, "
    "whole_slab= or each view's 'whole_slab', computed without a region), its answer starting the region's; the dict "
    "then has whole_ct_first as RESULT.json. restart_rounds= as --restart-rounds: rounds of restarts at most, each "
    "from the answer the last one kept; restart_steps= as --restart-steps: each round's turns by +/- restarts, 2 "
    "restarts, ... restart_steps times restarts.");
  py::class_<Tracking>(
    m, "Tracking", "The iterator track() returns: each next() registers the next frame set and returns its dict.")
    .def("__iter__", [](Tracking & t) -> Tracking & { return t; })
    .def("__next__", &Tracking::Next);
  m.def(
    "track",
    [](const py::list &                           views,
       const py::iterable &                       frames,
       const std::optional<CT> &                  ct,
       const std::string &                        metric,
       const std::vector<double> &                init,
       const std::vector<double> &                range,
       const std::optional<int> &                 threads,
       const std::string &                        xrayType,
       double                                     i0,
       bool                                       collimator,
       const std::string &                        pyramid,
       const std::vector<double> &                tolerance,
       const std::optional<std::vector<double>> & jump,
       bool                                       prediction) {
      return Tracking(views,
                      frames,
                      ct,
                      metric,
                      init,
                      range,
                      threads,
                      xrayType,
                      i0,
                      collimator,
                      pyramid,
                      tolerance,
                      jump,
                      prediction);
    },
    "views"_a,
    "frames"_a,
    "ct"_a = py::none(),
    "metric"_a = itk::RegistrationTracker::DefaultMetricName,
    "init"_a = std::vector<double>(6, 0.0),
    "range"_a = std::vector<double>(6, 5.0),
    "threads"_a = py::none(),
    "xray_type"_a = "line-integral",
    "i0"_a = 0.0,
    "collimator"_a = true,
    "pyramid"_a = "",
    "tolerance"_a = std::vector<double>{ 2.0, 1.0 },
    "jump"_a = py::none(),
    "prediction"_a = true,
    "Tracks a cine as `lfdrr track`: views as register() takes them (each a dict with geometry and slab, or ct= "
    "for ray-cast DRRs; mask, roi, weight; a radiograph is ignored), frames an iterable of frame sets (a sequence "
    "of one radiograph per view: a (rows, columns) array or a file path). Returns an iterator that registers a "
    "frame set at a time, from the last good pose (the constant-velocity prediction unless prediction=False), "
    "and yields a dict of the track CSV's columns: frame (0, 1, ...), pose (tx, ty, tz, rx, ry, rz), start, "
    "seconds (the registration alone), status ('ok', 'jump', 'at-range-limit', 'weak'), reasons, evaluations and "
    "couch (register()'s couch: patient_position, couch_deg, lateral_mm, longitudinal_mm, vertical_mm, pitch_deg, "
    "roll_deg, yaw_deg, within_tolerance, tolerance_mm, tolerance_deg). A frame "
    "that cannot be read or does not fit its view raises lightfielddrr.Error naming it; the frames before it "
    "were yielded. jump=(mm, degrees) the jump thresholds (default 4 mm, 3 degrees); init, range, metric, "
    "xray_type, i0, collimator, pyramid ('' the tracking default), tolerance as register(), but metric's default is "
    "'gc' (RegistrationTracker::DefaultMetricName).");
  m.def(
    "parse_track_line",
    [](const std::string & line, unsigned int views, unsigned int frameSet, unsigned int lineNumber) {
      return itk::TrackingStream::ParseLine(line, views, frameSet, lineNumber);
    },
    "line"_a,
    "views"_a,
    "frame_set"_a = 0,
    "line_number"_a = 1,
    "The frame paths of one line of a frame-set stream, as `lfdrr track --stream` reads it: one path per view "
    "separated by tabs (a final '\\r' dropped); an empty line gives []. Raises lightfielddrr.Error naming the "
    "frame set (frame_set, 0-based) and line_number: not one path per view, or an empty path.");
  m.def("write_registration",
        &WriteRegistration,
        "path"_a,
        "result"_a,
        "ct"_a = py::none(),
        "views"_a = py::list(),
        "isocenter"_a = py::none(),
        "description"_a = "",
        "Writes the pose of `result` (register()'s dict, or six numbers) as a DICOM Spatial Registration (.dcm), as "
        "`lfdrr register --reg-out`: in the study and Frame of Reference of the CT at the path `ct` (DICOM; else new "
        "ones), the matrix G(v)^-1 from the radiographs' frame to the CT's; views: each a path (an RT Image names its "
        "frame and instance; a geometry file), a Geometry or a register() view dict, the first giving the isocenter "
        "unless isocenter= (a point or a Geometry) does. Returns the radiographs' Frame of Reference UID (new where "
        "they name none or share the CT's).");
  m.def("read_registration",
        &ReadRegistration,
        "path"_a,
        "isocenter"_a = py::none(),
        "Reads a DICOM Spatial Registration: a dict with frame_of_reference_uid (the registered frame, the CT's), "
        "study_instance_uid, patient_id, sop_instance_uid, content_description, registrations (each item's "
        "frame_of_reference_uid, matrix 4x4, matrix_type, images), moving_frame_of_reference_uid and matrix (the item "
        "of the radiographs' frame) and, given isocenter= (a point or a Geometry), the pose whose G(v)^-1 it is.");
  m.def(
    "total_error",
    [](const std::vector<double> & exact, const std::vector<double> & found, const std::vector<double> & range) {
      return itk::PoseErrorMeasures::TotalError(ToSix(exact, "exact"), ToSix(found, "found"), ToSix(range, "range"));
    },
    "exact"_a,
    "found"_a,
    "range"_a = std::vector<double>(6, 5.0),
    "The paper's total error xi in percent of the range.");
}
} // namespace lightfielddrr
