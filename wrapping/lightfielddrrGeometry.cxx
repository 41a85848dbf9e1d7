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
// lightfielddrr.Geometry.
#include "lightfielddrrPython.h"
#include "itkRadiographReader.h"

#include "itkCTVolumeReader.h"

namespace lightfielddrr
{
namespace
{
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
FromConventional(double sad, double sid, double gantry, const py::object & isocenter,
                 const std::vector<long long> & detector, const py::object & spacing,
                 const std::string & patientPosition, double couch)
{
  itk::PatientPosition::Position position;
  try
  {
    position = itk::PatientPosition::FromName(patientPosition, "patient_position");
    itk::PatientPosition::VerifyCouchAngle(couch, "couch");
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Error(e.GetDescription());
  }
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
    sad, sid, gantry, centre, { { size[0], size[1] } }, spacingVector, position, couch) };
}
} // namespace

void
AddGeometry(py::module_ & m)
{
  py::class_<Geometry>(m, "Geometry", "A point source, a flat detector and the isocenter (itk::ProjectionGeometry).")
    .def_static(
      "read", [](const std::string & path) { return Geometry{ itk::RadiographReader::ReadGeometry(path) }; }, "path"_a)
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
                "patient_position"_a = "HFS",
                "couch"_a = 0.0,
                "SAD, SID (mm) and gantry angle (degrees), as `lfdrr geometry`; isocenter: (x, y, z) or a CT "
                "(its centre); detector: (columns, rows); spacing: one or two numbers (mm); patient_position: the "
                "DICOM Patient Position (HFS, FFS, HFP, FFP, HFDR, HFDL, FFDR, FFDL) and couch: the patient support "
                "angle (degrees), as --patient-position and --couch.")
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
    .def_property_readonly(
      "patient_position",
      [](const Geometry & g) { return std::string(itk::PatientPosition::ToName(g.geometry->GetPatientPosition())); })
    .def_property_readonly("couch", [](const Geometry & g) { return g.geometry->GetCouchAngle(); })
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
}
} // namespace lightfielddrr
