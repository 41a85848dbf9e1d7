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
// lightfielddrr.drr() (from a CT or from a light slab), read_radiograph() and read_xray().
#include "lightfielddrrCTRegion.h"
#include "lightfielddrrPython.h"

#include "itkDRRBatchImageSource.h"
#include "itkLightFieldImageFilter.h"
#include "itkRadiographReader.h"
#include "itkRayCastDRRImageFilter.h"

#include <cmath>
#include <cstring>
#include <optional>

namespace lightfielddrr
{
namespace
{
// The DRRs of every row of `poses` (an (N, 6) array) by `projector`: an (N, rows, columns) float32 array.
py::array
Batch(itk::DRRBatchImageSource::ProjectorType * projector, const py::array & poses, bool poseGiven)
{
  if (poseGiven)
  {
    throw Error("poses: give pose= or poses=, not both");
  }
  const auto table = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(poses);
  if (!table || table.ndim() != 2 || table.shape(1) != 6 || table.shape(0) < 1)
  {
    throw Error("poses: expected an (N, 6) array of tx, ty, tz, rx, ry, rz (mm, degrees), N >= 1");
  }
  std::vector<itk::DRRBatchImageSource::PoseType> list(static_cast<std::size_t>(table.shape(0)));
  for (std::size_t k = 0; k < list.size(); ++k)
  {
    for (int a = 0; a < 6; ++a)
    {
      list[k][a] = table.at(k, a);
      if (!std::isfinite(list[k][a]))
      {
        throw Error("poses: the values must be finite (row " + std::to_string(k) + ")");
      }
    }
  }
  auto batch = itk::DRRBatchImageSource::New();
  batch->SetProjector(projector);
  batch->SetPoses(list);
  Interruptible interruptible;
  interruptible.Observe(batch);
  interruptible.Run([&]() { batch->Update(); });
  // The array holds the stack itself, not a copy: the batch's memory check (StackCopies 0) is the peak.
  using StackType = itk::DRRBatchImageSource::OutputImageType;
  StackType::Pointer stack = batch->GetOutput();
  stack->DisconnectPipeline();
  const auto & size = stack->GetLargestPossibleRegion().GetSize();
  auto *       holder = new StackType::Pointer(stack);
  py::capsule  base(holder, [](void * p) { delete static_cast<StackType::Pointer *>(p); });
  const auto   row = static_cast<py::ssize_t>(size[0] * sizeof(float));
  return py::array(
    py::dtype::of<float>(),
    { static_cast<py::ssize_t>(size[2]), static_cast<py::ssize_t>(size[1]), static_cast<py::ssize_t>(size[0]) },
    { row * static_cast<py::ssize_t>(size[1]), row, static_cast<py::ssize_t>(sizeof(float)) },
    stack->GetBufferPointer(),
    base);
}

// Several views at one pose: the geometries must share the isocenter (ProjectionGeometry::VerifyViews).
void
VerifyViews(const std::vector<Geometry> & geometries)
{
  if (geometries.empty())
  {
    throw Error("geometry: give at least one geometry");
  }
  std::vector<const itk::ProjectionGeometry *> list;
  for (const auto & g : geometries)
  {
    list.push_back(g.geometry.GetPointer());
  }
  try
  {
    itk::ProjectionGeometry::VerifyViews(list);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(std::string("geometry: ") + e.GetDescription());
  }
}

// The DRRs of every view from one CT: one filter, so the CT's weights are computed once.
py::list
DRRFromCTViews(const CT & ct, const std::vector<Geometry> & geometries, const std::vector<double> & pose,
               const std::optional<int> & threads, bool serial, const std::optional<py::array> & poses, bool raw,
               double muWater, const std::optional<double> & huMin, const std::optional<double> & huMax,
               const std::optional<std::vector<double>> & ctBox, const std::string & boxMode, double boxTaper)
{
  VerifyViews(geometries);
  const auto region = MakeCTRegion(huMin, huMax, ctBox, boxMode, boxTaper);
  region.Verify(ct.image);
  const auto v = ToSix(pose, "pose");
  const int  n = Threads(threads);
  CheckRange(muWater, itk::LightFieldDRRMinimumWaterAttenuation, itk::LightFieldDRRMaximumWaterAttenuation, "mu_water");
  auto filter = itk::RayCastDRRImageFilter<CTImageType, DRRImageType>::New();
  filter->SetInput(ct.image);
  filter->SetPose(v);
  filter->SetNumberOfThreads(n);
  filter->SetSerial(serial);
  filter->SetConvertHUToAttenuation(!raw);
  filter->SetWaterAttenuation(muWater);
  filter->SetSumStoredValues(raw);
  filter->SetCTRegion(region);
  py::list out;
  for (const auto & geometry : geometries)
  {
    filter->SetGeometry(geometry.geometry);
    if (poses)
    {
      out.append(Batch(filter, *poses, v != itk::DRRBatchImageSource::PoseType{ { 0, 0, 0, 0, 0, 0 } }));
      continue;
    }
    Interruptible interruptible;
    interruptible.Observe(filter);
    interruptible.Run([&]() { filter->Update(); });
    DRRImageType::Pointer image = filter->GetOutput();
    image->DisconnectPipeline();
    out.append(ToArray(image.GetPointer(), true));
  }
  return out;
}

py::array
DRRFromCT(const CT & ct, const Geometry & geometry, const std::vector<double> & pose,
          const std::optional<int> & threads, bool serial, const std::optional<py::array> & poses, bool raw,
          double muWater, const std::optional<double> & huMin, const std::optional<double> & huMax,
          const std::optional<std::vector<double>> & ctBox, const std::string & boxMode, double boxTaper)
{
  return DRRFromCTViews(
           ct, { geometry }, pose, threads, serial, poses, raw, muWater, huMin, huMax, ctBox, boxMode, boxTaper)[0]
    .cast<py::array>();
}

py::array
DRRFromSlab(const Slab & slab, const Geometry & geometry, const std::vector<double> & pose,
            const std::optional<int> & threads, bool serial, const std::optional<py::array> & poses)
{
  const auto v = ToSix(pose, "pose");
  const int  n = Threads(threads);
  slab.slab->VerifyGeometry(*geometry.geometry, "slab");
  auto filter = itk::LightFieldImageFilter<DRRImageType>::New();
  filter->SetInput(slab.slab);
  filter->SetGeometry(geometry.geometry);
  filter->SetPose(v);
  filter->SetNumberOfThreads(n);
  filter->SetSerial(serial);
  if (poses)
  {
    return Batch(filter, *poses, v != itk::DRRBatchImageSource::PoseType{ { 0, 0, 0, 0, 0, 0 } });
  }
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

// The DRRs of every view, each from its own slab, paired by order.
py::list
DRRFromSlabViews(const std::vector<Slab> & slabs, const std::vector<Geometry> & geometries,
                 const std::vector<double> & pose, const std::optional<int> & threads, bool serial,
                 const std::optional<py::array> & poses)
{
  VerifyViews(geometries);
  if (slabs.size() != geometries.size())
  {
    throw Error("slab: " + std::to_string(slabs.size()) + " slabs for " + std::to_string(geometries.size()) +
                " geometries; they pair by order, one per view");
  }
  py::list out;
  for (std::size_t k = 0; k < slabs.size(); ++k)
  {
    out.append(DRRFromSlab(slabs[k], geometries[k], pose, threads, serial, poses));
  }
  return out;
}

// One overload of drr(): its input (ct or slab), then the arguments both take, then its own and its docstring.
template <typename Function, typename... Extra>
void
DefineDRR(py::module_ & m, Function function, const char * input, const Extra &... extra)
{
  m.def("drr",
        function,
        py::arg(input),
        "geometry"_a,
        "pose"_a = std::vector<double>(6, 0.0),
        "threads"_a = py::none(),
        "serial"_a = false,
        "poses"_a = py::none(),
        extra...);
}
} // namespace

void
AddDRR(py::module_ & m)
{
  DefineDRR(
    m,
    &DRRFromCT,
    "ct",
    "raw"_a = false,
    "mu_water"_a = 0.02,
    "hu_min"_a = py::none(),
    "hu_max"_a = py::none(),
    "ct_box"_a = py::none(),
    "box_mode"_a = "shadow",
    "box_taper"_a = 0.0,
    "Exact ray-cast DRR (Siddon-Jacobs) of the CT at a pose, as `lfdrr drr --ct`: float32, shape (rows, "
    "columns); with poses= an (N, 6) array, the N DRRs as (N, rows, columns), each as its pose alone "
    "(`lfdrr drr --poses`). raw sums the stored values instead of converting HU to attenuation. hu_min, "
    "hu_max: voxels outside the HU window do not attenuate; ct_box (x0, y0, z0, x1, y1, z1 mm) with "
    "box_mode 'inside': only the voxels in the box attenuate, their weight falling to 0 over the last box_taper mm "
    "before the faces (--hu-min, --hu-max, --ct-box, --box-mode, --box-taper).");
  DefineDRR(m,
            &DRRFromCTViews,
            "ct",
            "raw"_a = false,
            "mu_water"_a = 0.02,
            "hu_min"_a = py::none(),
            "hu_max"_a = py::none(),
            "ct_box"_a = py::none(),
            "box_mode"_a = "shadow",
            "box_taper"_a = 0.0,
            "Several views of the CT at one pose (geometry= a list sharing the isocenter, as `lfdrr drr` with "
            "--geometry repeated): a list of DRRs, one per geometry, the CT's weights computed once.");
  DefineDRR(m,
            &DRRFromSlab,
            "slab",
            "DRR from a light slab, as `lfdrr drr --slab`; a pose outside the slab's range is refused; poses= an "
            "(N, 6) array renders N DRRs, one per thread, as (N, rows, columns).");
  DefineDRR(m,
            &DRRFromSlabViews,
            "slab",
            "Several views at one pose from their slabs (slab= and geometry= lists paired by order): a list of DRRs.");
  m.def(
    "read_radiograph",
    [](const std::string & path) { return ToArray(itk::RadiographReader::Read(path).GetPointer(), true); },
    "path"_a,
    "Reads a 2-D image as float32 (rows, columns), as `lfdrr register --xray` does.");
  m.def(
    "read_xray",
    [](const std::string &                        path,
       const std::optional<Geometry> &            geometry,
       const std::optional<std::vector<double>> & isocenter) {
      std::optional<itk::ProjectionGeometry::PointType> iso;
      if (isocenter)
      {
        iso = ToPoint(*isocenter, "isocenter");
      }
      const auto view = itk::RadiographReader::ReadView(
        path, geometry ? geometry->geometry.GetPointer() : nullptr, iso ? &*iso : nullptr);
      auto copy = itk::ProjectionGeometry::New(); // the library's is const; a Geometry owns its own
      copy->FromJSONString(view.geometry->ToJSONString(), path);
      return py::make_tuple(ToArray(view.image.GetPointer(), true),
                            Geometry{ copy },
                            view.type.empty() ? py::object(py::none()) : py::object(py::str(view.type)));
    },
    "path"_a,
    "geometry"_a = py::none(),
    "isocenter"_a = py::none(),
    "Reads a radiograph as `lfdrr register --xray` does: (image, geometry, xray_type). A DICOM RT Image gives its "
    "own geometry (geometry= overrides it) and xray_type ('line-integral' or 'intensity', from its Pixel "
    "Intensity Relationship; isocenter=(x, y, z) where it has no Isocenter Position); DX and CR files and other images "
    "need geometry=, and give xray_type None.");
}
} // namespace lightfielddrr
