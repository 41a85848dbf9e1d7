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
// lightfielddrr.Slab and compute_slab().
#include "lightfielddrrPython.h"

#include "lightfielddrrCTRegion.h"
#include "itkLightSlabFileIO.h"
#include "itkLightSlabImageFilter.h"

namespace lightfielddrr
{
namespace
{
// `lfdrr slab`: fit the planes, then one exact ray per sample.
Slab
ComputeSlab(const CT & ct, const Geometry & geometry, const std::vector<double> & range,
            const std::vector<long long> & focalSize, const std::vector<long long> & imageSize, double virtualPlane,
            const std::optional<int> & threads, bool raw, double muWater, const std::optional<double> & huMin,
            const std::optional<double> & huMax, const std::optional<std::vector<double>> & ctBox,
            const std::string & boxMode, double boxTaper)
{
  const auto region = MakeCTRegion(huMin, huMax, ctBox, boxMode, boxTaper);
  region.Verify(ct.image);
  const auto r = ToSix(range, "range");
  itk::LightSlabGeometry::VerifyPoseRange(r, "range");
  const auto focal = ToSize(focalSize, "focal_size", 2, 4096);
  const auto image = ToSize(imageSize, "image_size", 2, 4096);
  const int  n = Threads(threads);
  CheckRange(muWater, itk::LightFieldDRRMinimumWaterAttenuation, itk::LightFieldDRRMaximumWaterAttenuation, "mu_water");
  auto slabGeometry = itk::LightSlabGeometry::New();
  slabGeometry->Fit(*geometry.geometry, ct.image, r, focal[0], focal[1], image[0], image[1], virtualPlane);
  slabGeometry->SetConvertHUToAttenuation(!raw);
  slabGeometry->SetWaterAttenuation(muWater);
  auto filter = itk::LightSlabImageFilter<CTImageType>::New();
  filter->SetInput(ct.image);
  filter->SetSlabGeometry(slabGeometry);
  filter->SetCTRegion(region);
  filter->SetNumberOfThreads(n);
  Interruptible interruptible;
  interruptible.Observe(filter);
  interruptible.Run([&]() { filter->Update(); });
  return Slab{ filter->GetSlab() };
}
} // namespace

void
AddSlab(py::module_ & m)
{
  py::class_<Slab>(m, "Slab", "A light slab (itk::LightSlab): samples and geometry.")
    .def_static(
      "read",
      [](const std::string & path, const std::optional<Geometry> & geometry) {
        return Slab{ geometry ? itk::LightSlabFileIO::Read(path, *geometry->geometry)
                              : itk::LightSlabFileIO::Read(path) };
      },
      "path"_a,
      "geometry"_a = py::none(),
      "Reads a slab file; with a geometry, refuses a slab computed for another one (as lfdrr does).")
    .def(
      "write",
      [](const Slab & s, const std::string & path) {
        Interruptible interruptible;
        interruptible.Run([&]() { itk::LightSlabFileIO::Write(*s.slab, path, std::ref(interruptible)); });
      },
      "path"_a,
      "Writes the slab atomically (a temporary beside it, then a rename); Ctrl-C stops it and leaves no file.")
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
    .def_property_readonly("ct_region", [](const Slab & s) { return s.slab->GetGeometry()->GetCTRegion().ToString(); })
    .def_property_readonly("geometry_json", [](const Slab & s) { return s.slab->GetGeometry()->ToJSONString(); })
    .def("describe", [](const Slab & s) { return s.slab->GetGeometry()->Describe(); })
    .def("__repr__", [](const Slab & s) {
      const auto & n = s.slab->GetGeometry()->GetSize();
      return "<lightfielddrr.Slab " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + " x " + std::to_string(n[2]) +
             "x" + std::to_string(n[3]) + ">";
    });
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
        "hu_min"_a = py::none(),
        "hu_max"_a = py::none(),
        "ct_box"_a = py::none(),
        "box_mode"_a = "shadow",
        "box_taper"_a = 0.0,
        "Computes a light slab, as `lfdrr slab`: focal (nu, nv) and image-plane (ns, nt) samples, covering every "
        "pose within +/- range (mm, degrees). hu_min/hu_max (HU window: voxels outside do not attenuate) and ct_box "
        "(x0, y0, z0, x1, y1, z1 mm; with box_mode 'inside' the rays integrate the box only) are recorded in the "
        "slab (ct_region), as --hu-min, --hu-max, --ct-box, --box-mode and --box-taper.");
}
} // namespace lightfielddrr
