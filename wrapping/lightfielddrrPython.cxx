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
// The lightfielddrr Python module (pybind11 + NumPy). Each function does what the lfdrr subcommand of the
// same name does, with the same defaults and checks (it calls the same lfdrrCommon code to read files), so
// that Python and the command line give the same bits. Arrays are views of ITK buffers wherever they can be:
// a DRR's array owns its ITK image, a slab's samples and a CT's voxels are views kept alive by their object.
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkCTVolumeReader.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightSlabImageFilter.h"
#include "itkRadiographReader.h"
#include "itkRadiographRegistration.h"
#include "itkRayCastDRRImageFilter.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace py = pybind11;
using namespace pybind11::literals;

namespace {
using CTImageType = itk::Image<float, 3>;
using DRRImageType = itk::Image<float, 2>;
using PoseType = itk::ProjectionGeometry::PoseType;
// Bad arguments are thrown as std::invalid_argument and raised, as the library's own refusals, as
// lightfielddrr.Error (a ValueError).
using Error = std::invalid_argument;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/** A CT volume: the ITK image and, when it was made from a NumPy array without a copy, that array. */
struct CT
{
  CTImageType::Pointer image;
  py::object           owner;
};

struct Geometry
{
  itk::ProjectionGeometry::Pointer geometry;
};

struct Slab
{
  itk::LightSlab::Pointer slab;
};

PoseType
ToSix(const std::vector<double> & values, const std::string & name)
{
  if (values.size() != 6)
  {
    throw Error(name + ": expected 6 numbers (tx, ty, tz, rx, ry, rz; mm, degrees), got " +
                std::to_string(values.size()));
  }
  PoseType pose;
  for (int k = 0; k < 6; ++k)
  {
    if (!std::isfinite(values[k]))
    {
      throw Error(name + ": the values must be finite");
    }
    pose[k] = values[k];
  }
  return pose;
}

std::array<unsigned int, 2>
ToSize(const std::vector<long long> & values, const std::string & name, long long minimum, long long maximum)
{
  if (values.size() != 2)
  {
    throw Error(name + ": expected 2 whole numbers, got " + std::to_string(values.size()));
  }
  for (long long v : values)
  {
    if (v < minimum || v > maximum)
    {
      throw Error(name + ": each side must be from " + std::to_string(minimum) + " to " + std::to_string(maximum));
    }
  }
  return { static_cast<unsigned int>(values[0]), static_cast<unsigned int>(values[1]) };
}

// None means all processors, as the command line's default.
int
Threads(const std::optional<int> & threads)
{
  if (threads)
  {
    itk::LightFieldDRRVerifyThreadCount(*threads);
  }
  return itk::LightFieldDRRNumberOfThreads(threads ? *threads : 0);
}

void
CheckRange(double value, double low, double high, const std::string & name)
{
  if (!(value >= low && value <= high))
  {
    std::ostringstream os;
    os << name << ": must be from " << low << " to " << high;
    throw Error(os.str());
  }
}

// The DRR as a (rows, columns) = (v, u) float32 array that owns the image: no copy.
py::array
ToArray(DRRImageType::ConstPointer image, bool writeable)
{
  const auto  size = image->GetBufferedRegion().GetSize();
  auto *      holder = new DRRImageType::ConstPointer(image);
  py::capsule base(holder, [](void * p) { delete static_cast<DRRImageType::ConstPointer *>(p); });
  py::array   array(py::dtype::of<float>(),
                  { static_cast<py::ssize_t>(size[1]), static_cast<py::ssize_t>(size[0]) },
                  { static_cast<py::ssize_t>(size[0] * sizeof(float)), static_cast<py::ssize_t>(sizeof(float)) },
                  image->GetBufferPointer(),
                  base);
  if (!writeable)
  {
    array.attr("setflags")("write"_a = false);
  }
  return array;
}

py::tuple
ToTuple(const double * values, int n)
{
  py::tuple t(n);
  for (int k = 0; k < n; ++k)
  {
    t[k] = values[k];
  }
  return t;
}

template <typename T>
py::tuple
Tuple3(const T & v)
{
  const double values[3] = { v[0], v[1], v[2] };
  return ToTuple(values, 3);
}

// A CT on the memory of a (z, y, x) float32 C-contiguous array; other arrays are converted once.
CT
CTFromArray(const py::array &                                       input,
            const std::vector<double> &                             spacing,
            const std::vector<double> &                             origin,
            const std::optional<std::vector<std::vector<double>>> & direction)
{
  FloatArray array = FloatArray::ensure(input);
  if (!array)
  {
    throw Error("CT: the array cannot be converted to float32");
  }
  if (array.ndim() != 3)
  {
    throw Error("CT: a 3-D array (z, y, x) is needed, this one is " + std::to_string(array.ndim()) + "-D");
  }
  if (spacing.size() != 3 || origin.size() != 3)
  {
    throw Error("CT: spacing and origin need 3 numbers each (x, y, z)");
  }
  auto                  image = CTImageType::New();
  CTImageType::SizeType size;
  for (unsigned int d = 0; d < 3; ++d)
  {
    size[d] = static_cast<itk::SizeValueType>(array.shape(2 - d));
  }
  image->SetRegions(size);
  CTImageType::SpacingType sp;
  CTImageType::PointType   o;
  std::copy(spacing.begin(), spacing.end(), sp.Begin());
  std::copy(origin.begin(), origin.end(), o.Begin());
  image->SetSpacing(sp);
  image->SetOrigin(o);
  CTImageType::DirectionType m;
  m.SetIdentity();
  if (direction)
  {
    if (direction->size() != 3 || (*direction)[0].size() != 3 || (*direction)[1].size() != 3 ||
        (*direction)[2].size() != 3)
    {
      throw Error("CT: the direction must be a 3x3 matrix");
    }
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        m[r][c] = (*direction)[r][c];
      }
    }
  }
  itk::CTVolumeReader::CheckDirection(m, "CT");
  image->SetDirection(m);
  // The filters only read the CT, so a read-only array is shared as well.
  image->GetPixelContainer()->SetImportPointer(
    const_cast<float *>(array.data()), static_cast<itk::SizeValueType>(array.size()), false);
  itk::CTVolumeReader::Check(image, "CT");
  return CT{ image, array };
}

// The built-in phantom as `lfdrr phantom` writes it (int16) and lfdrr reads it back (float).
CT
Phantom(unsigned int size, double fov)
{
  CheckRange(size, 8, 1024, "size");
  CheckRange(fov, 10.0, 2000.0, "fov");
  using ShortImageType = itk::Image<short, 3>;
  auto source = itk::AnthropomorphicPhantomImageSource<ShortImageType>::New();
  source->SetSize(size);
  source->SetFieldOfView(fov);
  {
    py::gil_scoped_release release;
    source->Update();
  }
  const ShortImageType * phantom = source->GetOutput();
  auto                   image = CTImageType::New();
  image->CopyInformation(phantom);
  image->SetRegions(phantom->GetLargestPossibleRegion());
  image->Allocate();
  const auto n = phantom->GetBufferedRegion().GetNumberOfPixels();
  std::copy(phantom->GetBufferPointer(), phantom->GetBufferPointer() + n, image->GetBufferPointer());
  return CT{ image, py::none() };
}

// A sequence of numbers, or an Error naming the argument (pybind11's own cast error names no argument).
std::vector<double>
Numbers(const py::object & object, const std::string & name)
{
  try
  {
    return object.cast<std::vector<double>>();
  }
  catch (const py::cast_error &)
  {
    throw Error(name + ": expected a sequence of numbers, not " + std::string(py::str(py::type::of(object))));
  }
}

Geometry
FromConventional(double                         sad,
                 double                         sid,
                 double                         gantry,
                 const py::object &             isocenter,
                 const std::vector<long long> & detector,
                 const py::object &             spacing)
{
  const auto          size = ToSize(detector, "detector", 1, itk::ProjectionGeometry::MaximumDetectorSide);
  std::vector<double> sp;
  if (py::isinstance<py::float_>(spacing) || py::isinstance<py::int_>(spacing))
  {
    sp = { spacing.cast<double>(), spacing.cast<double>() };
  }
  else
  {
    sp = Numbers(spacing, "spacing");
  }
  if (sp.size() != 2 || !(sp[0] > 0.0 && sp[1] > 0.0) || !std::isfinite(sp[0]) || !std::isfinite(sp[1]))
  {
    throw Error("spacing: the pixel spacing must be one or two positive numbers (mm)");
  }
  itk::ProjectionGeometry::PointType centre;
  if (py::isinstance<CT>(isocenter))
  {
    centre = itk::CTVolumeReader::Center(isocenter.cast<const CT &>().image);
  }
  else
  {
    const auto c = Numbers(isocenter, "isocenter");
    if (c.size() != 3)
    {
      throw Error("isocenter: expected 3 numbers (x, y, z; mm) or a CT");
    }
    std::copy(c.begin(), c.end(), centre.Begin());
  }
  itk::ProjectionGeometry::SpacingType spacingVector;
  spacingVector[0] = sp[0];
  spacingVector[1] = sp[1];
  return Geometry{ itk::ProjectionGeometry::FromConventional(
    sad, sid, gantry, centre, { { size[0], size[1] } }, spacingVector) };
}

py::array
DRRFromCT(const CT &                  ct,
          const Geometry &            geometry,
          const std::vector<double> & pose,
          const std::optional<int> &  threads,
          bool                        serial,
          bool                        raw,
          double                      muWater)
{
  const auto v = ToSix(pose, "pose");
  const int  n = Threads(threads);
  CheckRange(muWater, 1e-6, 10.0, "mu_water");
  auto filter = itk::RayCastDRRImageFilter<CTImageType, DRRImageType>::New();
  filter->SetInput(ct.image);
  filter->SetGeometry(geometry.geometry);
  filter->SetTransform(geometry.geometry->MakePoseTransform(v));
  filter->SetNumberOfThreads(n);
  filter->SetSerial(serial);
  filter->SetConvertHUToAttenuation(!raw);
  filter->SetWaterAttenuation(muWater);
  filter->SetSumStoredValues(raw);
  {
    py::gil_scoped_release release;
    filter->Update();
  }
  DRRImageType::Pointer image = filter->GetOutput();
  image->DisconnectPipeline();
  return ToArray(image.GetPointer(), true);
}

py::array
DRRFromSlab(const Slab &                slab,
            const Geometry &            geometry,
            const std::vector<double> & pose,
            const std::optional<int> &  threads,
            bool                        serial)
{
  const auto v = ToSix(pose, "pose");
  const int  n = Threads(threads);
  slab.slab->VerifyGeometry(*geometry.geometry, "slab");
  slab.slab->GetGeometry()->VerifyPose(v);
  auto filter = itk::LightFieldImageFilter<DRRImageType>::New();
  filter->SetInput(slab.slab);
  filter->SetGeometry(geometry.geometry);
  filter->SetTransform(geometry.geometry->MakePoseTransform(v));
  filter->SetNumberOfThreads(n);
  filter->SetSerial(serial);
  {
    py::gil_scoped_release release;
    filter->Update();
  }
  if (filter->GetNumberOfRaysOutside() > 0)
  {
    const std::string message = std::to_string(filter->GetNumberOfRaysOutside()) +
                                " rays left the light slab; their pixels are 0 (was the slab computed for this "
                                "detector?)";
    if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) != 0)
    {
      throw py::error_already_set();
    }
  }
  DRRImageType::Pointer image = filter->GetOutput();
  image->DisconnectPipeline();
  return ToArray(image.GetPointer(), true);
}

// `lfdrr slab`: fit the planes, then one exact ray per sample.
Slab
ComputeSlab(const CT &                     ct,
            const Geometry &               geometry,
            const std::vector<double> &    range,
            const std::vector<long long> & focalSize,
            const std::vector<long long> & imageSize,
            double                         virtualPlane,
            const std::optional<int> &     threads,
            bool                           raw,
            double                         muWater)
{
  const auto r = ToSix(range, "range");
  for (double e : r)
  {
    if (e < 0.0 || e > 90.0)
    {
      throw Error("range: each value must be from 0 to 90 (mm, degrees)");
    }
  }
  const auto focal = ToSize(focalSize, "focal_size", 2, 4096);
  const auto image = ToSize(imageSize, "image_size", 2, 4096);
  const int  n = Threads(threads);
  CheckRange(muWater, 1e-6, 10.0, "mu_water");
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(*geometry.geometry, ct.image, r, focal[0], focal[1], image[0], image[1], virtualPlane);
  slabGeometry->SetConvertHUToAttenuation(!raw);
  slabGeometry->SetWaterAttenuation(muWater);
  auto filter = itk::LightSlabImageFilter<CTImageType>::New();
  filter->SetInput(ct.image);
  filter->SetSlabGeometry(slabGeometry);
  filter->SetNumberOfThreads(n);
  {
    py::gil_scoped_release release;
    filter->Update();
  }
  return Slab{ filter->GetSlab() };
}

// `lfdrr register`, with the radiograph as a (rows, columns) array on the geometry's detector grid.
py::dict
Register(const py::array &           radiograph,
         const Geometry &            geometry,
         const std::optional<CT> &   ct,
         const std::optional<Slab> & slab,
         const std::string &         metric,
         const std::vector<double> & initialPose,
         const std::vector<double> & range,
         const std::optional<int> &  threads,
         double                      stepTolerance,
         unsigned int                maximumIterations,
         unsigned int                corrections)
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

  auto registration = itk::RadiographRegistration::New();
  registration->SetGeometry(geometry.geometry);
  registration->SetRadiograph(image);
  if (slab)
  {
    slab->slab->VerifyGeometry(*geometry.geometry, "slab");
    slab->slab->GetGeometry()->VerifyRange(r);
    registration->SetSlab(slab->slab);
  }
  if (ct)
  {
    if (slab)
    {
      slab->slab->VerifyCT(ct->image.GetPointer(), "slab", "ct");
    }
    registration->SetCT(ct->image);
    registration->SetNumberOfCorrections(corrections);
  }
  registration->SetSimilarity(similarity);
  registration->SetInitialPose(init);
  registration->SetRange(r);
  registration->SetNumberOfThreads(n);
  registration->SetStepTolerance(stepTolerance);
  registration->SetMaximumIterations(maximumIterations);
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

PYBIND11_MODULE(lightfielddrr, m)
{
  m.doc() = "LightFieldDRR: DRRs by exact ray casting or from a light slab, and 2D-3D registration of a "
            "radiograph. Arrays are float32; a DRR or radiograph has shape (rows, columns) = (v, u).";
  m.attr("__version__") = "0.1.0";

  static py::exception<itk::ExceptionObject> error(m, "Error", PyExc_ValueError);
  error.doc() = "Bad input: the message names the file or argument and what is wrong with it.";
  py::register_exception_translator([](std::exception_ptr p) {
    try
    {
      if (p)
      {
        std::rethrow_exception(p);
      }
    }
    catch (const Error & e)
    {
      error(e.what());
    }
    catch (const itk::ExceptionObject & e)
    {
      error(itk::OneLineDescription(e.GetDescription()).c_str());
    }
  });

  py::class_<CT>(m,
                 "CT",
                 "A CT volume in HU (float32). CT(array, spacing, origin, direction) shares the memory of a "
                 "C-contiguous float32 (z, y, x) array (others are converted once); read_ct() and phantom() make "
                 "one too.")
    .def(py::init(&CTFromArray),
         "array"_a,
         "spacing"_a = std::vector<double>{ 1.0, 1.0, 1.0 },
         "origin"_a = std::vector<double>{ 0.0, 0.0, 0.0 },
         "direction"_a = py::none())
    .def_property_readonly(
      "array",
      [](py::object self) {
        const auto & image = self.cast<const CT &>().image;
        const auto   size = image->GetBufferedRegion().GetSize();
        const auto   f = static_cast<py::ssize_t>(sizeof(float));
        py::array    a(
          py::dtype::of<float>(),
          { static_cast<py::ssize_t>(size[2]), static_cast<py::ssize_t>(size[1]), static_cast<py::ssize_t>(size[0]) },
          { static_cast<py::ssize_t>(size[0] * size[1]) * f, static_cast<py::ssize_t>(size[0]) * f, f },
          image->GetBufferPointer(),
          self);
        a.attr("setflags")("write"_a = false);
        return a;
      },
      "The voxels as a read-only (z, y, x) view, no copy.")
    .def_property_readonly("size",
                           [](const CT & c) {
                             const auto s = c.image->GetLargestPossibleRegion().GetSize();
                             return py::make_tuple(s[0], s[1], s[2]);
                           })
    .def_property_readonly("spacing", [](const CT & c) { return Tuple3(c.image->GetSpacing()); })
    .def_property_readonly("origin", [](const CT & c) { return Tuple3(c.image->GetOrigin()); })
    .def_property_readonly("direction",
                           [](const CT & c) {
                             py::array_t<double> d({ 3, 3 });
                             auto                r = d.mutable_unchecked<2>();
                             for (int i = 0; i < 3; ++i)
                             {
                               for (int j = 0; j < 3; ++j)
                               {
                                 r(i, j) = c.image->GetDirection()[i][j];
                               }
                             }
                             return d;
                           })
    .def_property_readonly(
      "center", [](const CT & c) { return Tuple3(itk::CTVolumeReader::Center(c.image)); }, "The middle voxel's centre (mm).")
    .def("__repr__", [](const CT & c) {
      const auto s = c.image->GetLargestPossibleRegion().GetSize();
      return "<lightfielddrr.CT " + std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]) +
             ">";
    });

  m.def(
    "read_ct",
    [](const std::string & path) {
      return CT{ itk::CTVolumeReader::Read(path), py::none() };
    },
    "path"_a,
    "Reads a CT (any volume ITK reads, or a DICOM series folder) as float and checks it, as lfdrr does.");
  m.def("phantom",
        &Phantom,
        "size"_a = 128,
        "fov"_a = 400.0,
        "The built-in chest phantom in HU, as `lfdrr phantom` writes it (int16 values) and reads it back.");

  py::class_<Geometry>(m, "Geometry", "A point source, a flat detector and the isocenter (itk::ProjectionGeometry).")
    .def_static(
      "read", [](const std::string & path) { return Geometry{ itk::ProjectionGeometry::Read(path) }; }, "path"_a)
    .def_static(
      "from_json",
      [](const std::string & text) {
        auto g = itk::ProjectionGeometry::New();
        g->FromJSONString(text, "geometry JSON");
        g->Validate();
        return Geometry{ g };
      },
      "text"_a)
    .def_static("from_conventional",
                &FromConventional,
                "sad"_a = 1000.0,
                "sid"_a = 1500.0,
                "gantry"_a = 0.0,
                "isocenter"_a,
                "detector"_a = std::vector<long long>{ 512, 512 },
                "spacing"_a = 0.8,
                "SAD, SID (mm) and gantry angle (degrees), as `lfdrr geometry`; isocenter: (x, y, z) or a CT "
                "(its centre); detector: (columns, rows); spacing: one or two numbers (mm).")
    .def("to_json", [](const Geometry & g) { return g.geometry->ToJSONString(); })
    .def(
      "write", [](const Geometry & g, const std::string & path) { g.geometry->WriteJSON(path); }, "path"_a)
    .def("validate", [](const Geometry & g) { g.geometry->Validate(); })
    .def_property_readonly("source", [](const Geometry & g) { return Tuple3(g.geometry->GetSourcePoint()); })
    .def_property_readonly("detector_origin",
                           [](const Geometry & g) { return Tuple3(g.geometry->GetDetectorOrigin()); })
    .def_property_readonly("u", [](const Geometry & g) { return Tuple3(g.geometry->GetDetectorU()); })
    .def_property_readonly("v", [](const Geometry & g) { return Tuple3(g.geometry->GetDetectorV()); })
    .def_property_readonly("spacing",
                           [](const Geometry & g) {
                             return py::make_tuple(g.geometry->GetDetectorSpacing()[0],
                                                   g.geometry->GetDetectorSpacing()[1]);
                           })
    .def_property_readonly(
      "size",
      [](const Geometry & g) {
        return py::make_tuple(g.geometry->GetDetectorSize()[0], g.geometry->GetDetectorSize()[1]);
      },
      "(columns, rows) = (nu, nv); a DRR's array has shape (nv, nu).")
    .def_property_readonly("isocenter", [](const Geometry & g) { return Tuple3(g.geometry->GetIsocenter()); })
    .def_property_readonly("detector_center",
                           [](const Geometry & g) { return Tuple3(g.geometry->GetDetectorCenter()); })
    .def(
      "pixel_center",
      [](const Geometry & g, double i, double j) { return Tuple3(g.geometry->GetPixelCenter(i, j)); },
      "i"_a,
      "j"_a)
    .def(
      "pose_matrix",
      [](const Geometry & g, const std::vector<double> & pose) {
        const auto          t = g.geometry->MakePoseTransform(ToSix(pose, "pose"));
        py::array_t<double> a({ 4, 4 });
        auto                r = a.mutable_unchecked<2>();
        for (int i = 0; i < 4; ++i)
        {
          for (int j = 0; j < 4; ++j)
          {
            r(i, j) = i == 3 ? (j == 3 ? 1.0 : 0.0) : (j == 3 ? t->GetOffset()[i] : t->GetMatrix()[i][j]);
          }
        }
        return a;
      },
      "pose"_a,
      "The 4x4 motion of CT points for a pose (mm, degrees).")
    .def("__repr__", [](const Geometry & g) { return "<lightfielddrr.Geometry " + g.geometry->ToJSONString() + ">"; });

  py::class_<Slab>(m, "Slab", "A light slab (itk::LightSlab): samples and geometry.")
    .def_static(
      "read",
      [](const std::string & path, const std::optional<Geometry> & geometry) {
        return Slab{ geometry ? itk::LightSlab::Read(path, *geometry->geometry) : itk::LightSlab::Read(path) };
      },
      "path"_a,
      "geometry"_a = py::none(),
      "Reads a slab file; with a geometry, refuses a slab computed for another one (as lfdrr does).")
    .def(
      "write", [](const Slab & s, const std::string & path) { s.slab->Write(path); }, "path"_a)
    .def_property_readonly(
      "samples",
      [](py::object self) {
        const auto *             data = self.cast<const Slab &>().slab->GetData();
        const auto               size = data->GetBufferedRegion().GetSize(); // ns, nt, nu, nv
        const auto               f = static_cast<py::ssize_t>(sizeof(float));
        std::vector<py::ssize_t> shape{ static_cast<py::ssize_t>(size[3]),
                                        static_cast<py::ssize_t>(size[2]),
                                        static_cast<py::ssize_t>(size[1]),
                                        static_cast<py::ssize_t>(size[0]) };
        std::vector<py::ssize_t> strides{
          shape[1] * shape[2] * shape[3] * f, shape[2] * shape[3] * f, shape[3] * f, f
        };
        py::array a(py::dtype::of<float>(), shape, strides, data->GetBufferPointer(), self);
        a.attr("setflags")("write"_a = false);
        return a;
      },
      "The samples as a read-only (v, u, t, s) float32 view (s fastest), no copy.")
    .def_property_readonly(
      "size",
      [](const Slab & s) {
        const auto & n = s.slab->GetGeometry()->GetSize();
        return py::make_tuple(n[0], n[1], n[2], n[3]);
      },
      "(nu, nv, ns, nt)")
    .def_property_readonly("range", [](const Slab & s) { return ToTuple(s.slab->GetGeometry()->GetRange().data(), 6); })
    .def_property_readonly("nbytes", [](const Slab & s) { return s.slab->GetGeometry()->GetNumberOfBytes(); })
    .def_property_readonly("geometry_json", [](const Slab & s) { return s.slab->GetGeometry()->ToJSONString(); })
    .def("describe", [](const Slab & s) { return s.slab->GetGeometry()->Describe(); })
    .def("__repr__", [](const Slab & s) {
      const auto & n = s.slab->GetGeometry()->GetSize();
      return "<lightfielddrr.Slab " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + " x " + std::to_string(n[2]) +
             "x" + std::to_string(n[3]) + ">";
    });

  m.def("drr",
        &DRRFromCT,
        "ct"_a,
        "geometry"_a,
        "pose"_a = std::vector<double>(6, 0.0),
        "threads"_a = py::none(),
        "serial"_a = false,
        "raw"_a = false,
        "mu_water"_a = 0.02,
        "Exact ray-cast DRR (Siddon-Jacobs) of the CT at a pose, as `lfdrr drr --ct`: float32, shape (rows, "
        "columns). raw sums the stored values instead of converting HU to attenuation.");
  m.def("drr",
        &DRRFromSlab,
        "slab"_a,
        "geometry"_a,
        "pose"_a = std::vector<double>(6, 0.0),
        "threads"_a = py::none(),
        "serial"_a = false,
        "DRR from a light slab, as `lfdrr drr --slab`; a pose outside the slab's range is refused.");
  m.def("compute_slab",
        &ComputeSlab,
        "ct"_a,
        "geometry"_a,
        "range"_a = std::vector<double>(6, 5.0),
        "focal_size"_a = std::vector<long long>{ 32, 32 },
        "image_size"_a = std::vector<long long>{ 256, 256 },
        "virtual_plane"_a = 0.0,
        "threads"_a = py::none(),
        "raw"_a = false,
        "mu_water"_a = 0.02,
        "Computes a light slab, as `lfdrr slab`: focal (nu, nv) and image-plane (ns, nt) samples, covering every "
        "pose within +/- range (mm, degrees).");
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
    "read_radiograph",
    [](const std::string & path) { return ToArray(itk::RadiographReader::Read(path).GetPointer(), true); },
    "path"_a,
    "Reads a 2-D image as float32 (rows, columns), as `lfdrr register --xray` does.");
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
