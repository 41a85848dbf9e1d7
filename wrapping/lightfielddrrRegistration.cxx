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
// lightfielddrr.register() and total_error().
#include "lightfielddrrPython.h"

#include "itkRadiographRegistration.h"

#include <algorithm>

namespace lightfielddrr
{
namespace
{
// `lfdrr register`, with the radiograph as a (rows, columns) array on the geometry's detector grid.
py::dict
Register(const py::array & radiograph, const Geometry & geometry, const std::optional<CT> & ct,
         const std::optional<Slab> & slab, const std::string & metric, const std::vector<double> & initialPose,
         const std::vector<double> & range, const std::optional<int> & threads, double stepTolerance,
         unsigned int maximumIterations, unsigned int corrections)
{
  if (!ct && !slab)
  {
    throw Error("register: give ct= (ray-cast DRRs), slab= (light-field DRRs), or both (the light field "
                "corrected by ray casts)");
  }
  const auto similarity = itk::DRRImageToImageMetricEnums::FromShortName(metric);
  const auto init = ToSix(initialPose, "init");
  const auto r = ToSix(range, "range");
  for (double e : r)
  {
    if (!(e > 0.0) || e > 90.0)
    {
      throw Error("range: each value must be above 0 and at most 90 (mm, degrees)");
    }
  }
  itk::LightSlabGeometry::VerifyPoseInRange(init, r, "the range given for init");
  CheckRange(stepTolerance, 1e-6, 10.0, "step_tolerance");
  CheckRange(maximumIterations, 1, 10000, "max_iterations");
  CheckRange(corrections, 0, 20, "corrections");
  const int  n = Threads(threads);
  FloatArray array = FloatArray::ensure(radiograph);
  if (!array)
  {
    throw Error("radiograph: the array cannot be converted to float32");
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
    throw Error("radiograph: the array's shape is " + shape + " but the geometry's detector needs (rows, columns) = (" +
                std::to_string(detector[1]) + ", " + std::to_string(detector[0]) + ")");
  }
  const float * p = array.data();
  if (std::any_of(p, p + array.size(), [](float x) { return !std::isfinite(x); }))
  {
    throw Error("radiograph: the radiograph holds NaN or infinite pixels");
  }
  // The registration copies the pixels into its fixed image, so the array is only borrowed.
  auto image = DRRImageType::New();
  geometry.geometry->SetDetectorGridOf(image.GetPointer());
  image->SetBufferedRegion(image->GetLargestPossibleRegion());
  image->GetPixelContainer()->SetImportPointer(
    const_cast<float *>(p), static_cast<itk::SizeValueType>(array.size()), false);

  // Update() refuses a slab for another geometry or from another CT, a range beyond the slab's and a source
  // inside the CT, naming the arguments as they are called here.
  auto registration = itk::RadiographRegistration::New();
  registration->SetGeometry(geometry.geometry);
  registration->SetRadiograph(image);
  if (slab)
  {
    registration->SetSlab(slab->slab);
    registration->SetSlabName("slab");
  }
  if (ct)
  {
    registration->SetCT(ct->image);
    registration->SetCTName("ct");
  }
  registration->SetSettings({ similarity, init, r, n, stepTolerance, maximumIterations, corrections });
  {
    py::gil_scoped_release release;
    registration->Update();
  }
  py::dict result = py::module_::import("json").attr("loads")(registration->GetResultAsJSON());
  for (const char * key : { "pose", "initial_pose", "range" })
  {
    result[key] = py::tuple(result[key]);
  }
  result["drr"] = ToArray(registration->GetFinalDRR(), false);
  return result;
}
} // namespace

void
AddRegistration(py::module_ & m)
{
  m.def("register",
        &Register,
        "radiograph"_a,
        "geometry"_a,
        "ct"_a = py::none(),
        "slab"_a = py::none(),
        "metric"_a = "mi",
        "init"_a = std::vector<double>(6, 0.0),
        "range"_a = std::vector<double>(6, 5.0),
        "threads"_a = py::none(),
        "step_tolerance"_a = 0.1,
        "max_iterations"_a = 100,
        "corrections"_a = 4,
        "Registers a radiograph (rows, columns array on the geometry's detector) to the CT (ct=, ray-cast DRRs), "
        "its light slab (slab=), or both (light-field DRRs corrected by at most `corrections` rounds of ray casts), "
        "as `lfdrr register`; returns a dict with the RESULT.json keys (pose, metric, method, cost, evaluations, "
        "iterations, seconds, initial_pose, range, and correction_rounds with both) and drr, the final DRR.");
  m.def(
    "total_error",
    [](const std::vector<double> & exact, const std::vector<double> & found, const std::vector<double> & range) {
      return itk::RadiographRegistration::TotalError(
        ToSix(exact, "exact"), ToSix(found, "found"), ToSix(range, "range"));
    },
    "exact"_a,
    "found"_a,
    "range"_a = std::vector<double>(6, 5.0),
    "The paper's total error xi in percent of the range.");
}
} // namespace lightfielddrr
