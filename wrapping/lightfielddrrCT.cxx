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
// lightfielddrr.CT, read_ct() and phantom().
#include "lightfielddrrPython.h"

#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkCTVolumeReader.h"
#include "itkRTStructureSetFile.h"

namespace lightfielddrr
{
namespace
{
// A CT on the memory of a (z, y, x) float32 C-contiguous array; other arrays are converted once.
CT
CTFromArray(const py::array & input, const std::vector<double> & spacing, const std::vector<double> & origin,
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
  itk::CTVolumeReader::CheckGrid(sp, o, "CT"); // before ITK's matrices see a NaN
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
} // namespace

void
AddStructureSet(py::module_ & m)
{
  m.def(
    "read_structures",
    [](const std::string & path) {
      py::list out;
      for (const auto & roi : itk::RTStructureSetFile::Read(path).rois)
      {
        py::dict item;
        item["number"] = roi.number;
        item["name"] = roi.name;
        item["frame_of_reference_uid"] = roi.frameOfReferenceUID;
        out.append(item);
      }
      return out;
    },
    "path"_a,
    "The structures of a DICOM RT Structure Set, in the file's order: a list of dicts with number, name and "
    "frame_of_reference_uid (the Structure Set ROI Sequence).");
  m.def(
    "read_structure_box",
    [](const std::string & path, const std::string & name, double margin, const std::optional<std::string> & ct) {
      const auto box = itk::RTStructureSetFile::ReadBoxForCT(path, name, margin, ct ? *ct : std::string());
      return ToTuple(box.ToArray().data(), 6);
    },
    "path"_a,
    "name"_a,
    "margin"_a = itk::RTStructureSetFile::DefaultMargin,
    "ct"_a = py::none(),
    "The box (x0, y0, z0, x1, y1, z1, world mm) about the contours of the structure `name` of the DICOM RT Structure "
    "Set at `path`, `margin` mm wider on every side (default 10): the --ct-box of lfdrr --structure FILE:NAME "
    "--margin MM. Given ct= (the CT's path), the structure must be of the CT's Frame of Reference where both name "
    "one.");
}

void
AddCT(py::module_ & m)
{
  AddStructureSet(m);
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
      "center",
      [](const CT & c) { return Tuple3(itk::CTVolumeReader::Center(c.image)); },
      "The middle voxel's centre (mm).")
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
}
} // namespace lightfielddrr
