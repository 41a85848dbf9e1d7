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
#include "itkRTImageFile.h"
#include "itkDICOMElements.h"
#include "itkDICOMFileCheck.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"

#include "itkImageFileReader.h"
#include "itksys/SystemTools.hxx"

#include "gdcmDicts.h"
#include "gdcmGlobal.h"
#include "gdcmImageWriter.h"
#include "gdcmReader.h"
#include "gdcmStringFilter.h"
#include "gdcmUIDGenerator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sys/stat.h>
#include <limits>
#include <vector>

namespace itk
{
namespace
{
constexpr double       Pi = 3.14159265358979323846;
constexpr double       PlacementTolerance = 1e-3; // mm
constexpr const char * RTImageStorage = "1.2.840.10008.5.1.4.1.1.481.1";
using Elements = DICOMElements;
const auto & Decimal = Elements::Decimal;
const auto & Decimals = Elements::Decimals;
const auto & Now = Elements::Now;
const auto & Put = Elements::Put;
const auto & Text = Elements::Text;

// What an RT Image takes over from its CT, field by field (Patient, General Study, Frame of Reference).
struct IdentityTag
{
  std::string RTImageFile::Identity::*member;
  gdcm::Tag                           tag;
};
const IdentityTag IdentityTags[] = {
  { &RTImageFile::Identity::patientName, gdcm::Tag(0x0010, 0x0010) },
  { &RTImageFile::Identity::patientID, gdcm::Tag(0x0010, 0x0020) },
  { &RTImageFile::Identity::patientBirthDate, gdcm::Tag(0x0010, 0x0030) },
  { &RTImageFile::Identity::patientSex, gdcm::Tag(0x0010, 0x0040) },
  { &RTImageFile::Identity::studyInstanceUID, gdcm::Tag(0x0020, 0x000D) },
  { &RTImageFile::Identity::studyDate, gdcm::Tag(0x0008, 0x0020) },
  { &RTImageFile::Identity::studyTime, gdcm::Tag(0x0008, 0x0030) },
  { &RTImageFile::Identity::studyID, gdcm::Tag(0x0020, 0x0010) },
  { &RTImageFile::Identity::accessionNumber, gdcm::Tag(0x0008, 0x0050) },
  { &RTImageFile::Identity::referringPhysician, gdcm::Tag(0x0008, 0x0090) },
  { &RTImageFile::Identity::frameOfReferenceUID, gdcm::Tag(0x0020, 0x0052) },
  { &RTImageFile::Identity::positionReferenceIndicator, gdcm::Tag(0x0020, 0x1040) },
};
// The identity a data set states: the tags a DRR inherits, and the file's own series and instance.
RTImageFile::Identity
IdentityOf(const gdcm::DataSet & ds)
{
  RTImageFile::Identity id;
  for (const auto & field : IdentityTags)
  {
    id.*field.member = Text(ds, field.tag);
  }
  id.seriesInstanceUID = Text(ds, gdcm::Tag(0x0020, 0x000E));
  id.sopInstanceUID = Text(ds, gdcm::Tag(0x0008, 0x0018));
  id.sopClassUID = Text(ds, gdcm::Tag(0x0008, 0x0016));
  return id;
}
} // namespace

RTImageFile::Identity
RTImageFile::ReadIdentity(const std::string & ctPath)
{
  Identity                  id;
  std::string               file = ctPath;
  DICOMFileCheck::QuietGDCM quiet;
  if (itksys::SystemTools::FileIsDirectory(ctPath))
  {
    const auto series = DICOMFileCheck::FirstSeries(ctPath);
    if (series.empty())
    {
      return id;
    }
    file = series.front().first;
  }
  if (!IsDICOM(file))
  {
    return id; // not DICOM: a CT in another format has no identity to carry over
  }
  DICOMFileCheck::Check(file, false);
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read())
  {
    lfdrrExceptionMacro(file << ": GDCM cannot read this DICOM file");
  }
  return IdentityOf(reader.GetFile().GetDataSet());
}

bool
RTImageFile::IsDICOM(const std::string & path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
  {
    return false; // not opened: a FIFO with no writer would block
  }
  std::ifstream in(path, std::ios::binary);
  char          head[132];
  return in.read(head, sizeof(head)) && std::string(head + 128, 4) == "DICM";
}

namespace
{
// The numbers of a DS (or IS) element; throws naming the file and the tag if it is absent or not `count` numbers.
std::vector<double>
Numbers(const gdcm::DataSet & ds, const gdcm::Tag & tag, std::size_t count, const std::string & path, const char * name)
{
  const std::string   text = Text(ds, tag);
  std::vector<double> values;
  std::size_t         start = 0;
  while (!text.empty() && start <= text.size())
  {
    const std::size_t end = std::min(text.find('\\', start), text.size());
    const std::string item = text.substr(start, end - start);
    char *            stop = nullptr;
    const double      v = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop == item.c_str() || !std::isfinite(v))
    {
      lfdrrExceptionMacro(path << ": " << name << " " << tag << " is not a number: '" << text << "'");
    }
    values.push_back(v);
    start = end + 1;
  }
  if (values.empty())
  {
    lfdrrExceptionMacro(path << ": the RT Image has no " << name << " " << tag
                             << "; its geometry cannot be known (give --geometry)");
  }
  if (values.size() != count)
  {
    lfdrrExceptionMacro(path << ": " << name << " " << tag << " holds " << values.size() << " values, not " << count);
  }
  return values;
}

// A US element (Rows, Columns: little endian in every transfer syntax GDCM hands back); 0 if absent.
unsigned int
UnsignedShort(const gdcm::DataSet & ds, const gdcm::Tag & tag)
{
  if (!ds.FindDataElement(tag))
  {
    return 0;
  }
  const gdcm::ByteValue * bytes = ds.GetDataElement(tag).GetByteValue();
  uint16_t                value = 0;
  if (bytes && bytes->GetLength() >= sizeof(value))
  {
    std::memcpy(&value, bytes->GetPointer(), sizeof(value));
  }
  return value;
}

// The data set of a DICOM image file, checked by DICOMFileCheck before GDCM parses it (GDCM asserts on a cut or
// damaged file and so ends the process); `info` gets what the check found.
gdcm::DataSet
ReadDataSet(const std::string & path, DICOMFileCheck::Info * info = nullptr)
{
  ImageFileChecks::CheckReadableFile(path, "DICOM file"); // missing, unreadable, a FIFO or a folder: say which
  if (!RTImageFile::IsDICOM(path))
  {
    lfdrrExceptionMacro(path << ": not a DICOM file");
  }
  const DICOMFileCheck::Info found = DICOMFileCheck::Check(path);
  if (info)
  {
    *info = found;
  }
  DICOMFileCheck::QuietGDCM quiet;
  gdcm::Reader              reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read())
  {
    lfdrrExceptionMacro(path << ": GDCM cannot read this DICOM file");
  }
  return reader.GetFile().GetDataSet();
}
// Throws unless the file holds one 2-D image.
void
CheckOneImage(const gdcm::DataSet & ds, const std::string & path)
{
  if (!ds.FindDataElement(gdcm::Tag(0x7fe0, 0x0010)))
  {
    lfdrrExceptionMacro(path << ": the DICOM file holds no image (no Pixel Data)");
  }
  const std::string frames = Text(ds, gdcm::Tag(0x0028, 0x0008));
  if (!frames.empty() && std::atoi(frames.c_str()) > 1)
  {
    lfdrrExceptionMacro(path << ": a multi-frame image (" << frames << " frames); give one radiograph per file");
  }
}
ProjectionGeometry::Pointer
GeometryOf(const gdcm::DataSet & ds, const std::string & path, const ProjectionGeometry::PointType * isocenter);
// The LPS direction of the fixed-frame vector (x, y, z) for a patient lying in `position`, the couch at `couch`.
ProjectionGeometry::VectorType
FixedToLPS(PatientPosition::Position position, double couch, double x, double y, double z)
{
  ProjectionGeometry::VectorType f;
  f[0] = x;
  f[1] = y;
  f[2] = z;
  return PatientPosition::PatientDirection(position, couch, f);
}
// A single-precision (FL) angle of the data set, binary little endian; 0 where it is absent or empty.
double
FloatAngle(const gdcm::DataSet & ds, const gdcm::Tag & tag, const std::string & path, const char * name)
{
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty())
  {
    return 0.0;
  }
  const gdcm::ByteValue * bytes = ds.GetDataElement(tag).GetByteValue();
  float                   value = 0.0f;
  if (!bytes || bytes->GetLength() != sizeof(value))
  {
    lfdrrExceptionMacro(path << ": " << name << " " << tag << " is not one FL value");
  }
  std::memcpy(&value, bytes->GetPointer(), sizeof(value));
  if (!std::isfinite(value))
  {
    lfdrrExceptionMacro(path << ": " << name << " " << tag << " is not a finite number");
  }
  return value;
}
} // namespace

ProjectionGeometry::Pointer
RTImageFile::ReadGeometry(const std::string & path, const ProjectionGeometry::PointType * isocenter)
{
  const gdcm::DataSet ds = ReadDataSet(path);
  CheckOneImage(ds, path);
  return GeometryOf(ds, path, isocenter);
}

namespace
{
// The geometry of an RT Image's data set (ReadGeometry()).
ProjectionGeometry::Pointer
GeometryOf(const gdcm::DataSet & ds, const std::string & path, const ProjectionGeometry::PointType * isocenter)
{
  const std::string sopClass = Text(ds, gdcm::Tag(0x0008, 0x0016));
  if (sopClass != RTImageStorage)
  {
    lfdrrExceptionMacro(path << ": not an RT Image (SOP Class " << sopClass
                             << "); its geometry is not in the file: give --geometry");
  }
  const std::string plane = Text(ds, gdcm::Tag(0x3002, 0x000C));
  if (!plane.empty() && plane != "NORMAL")
  {
    lfdrrExceptionMacro(path << ": RT Image Plane (3002,000c) is " << plane << "; only NORMAL is handled");
  }
  // Patient Position (type 1C, given with the Isocenter Position): none is head first supine.
  const std::string               positionText = Text(ds, gdcm::Tag(0x0018, 0x5100));
  const PatientPosition::Position position =
    positionText.empty() ? PatientPosition::Position::HFS
                         : PatientPosition::FromName(positionText, path + ": Patient Position (0018,5100)");
  auto optional = [&](uint16_t group, uint16_t element, std::size_t count, const char * name) {
    const gdcm::Tag tag(group, element);
    return Text(ds, tag).empty() ? std::vector<double>(count, 0.0) : Numbers(ds, tag, count, path, name);
  };
  const double couch = optional(0x300A, 0x0122, 1, "Patient Support Angle")[0];
  PatientPosition::VerifyCouchAngle(couch, path + ": Patient Support Angle (300a,0122)");
  if (FloatAngle(ds, gdcm::Tag(0x300A, 0x0140), path, "Table Top Pitch Angle") != 0.0)
  {
    lfdrrExceptionMacro(path << ": Table Top Pitch Angle (300a,0140) is not 0; a pitched table top is not handled");
  }
  if (FloatAngle(ds, gdcm::Tag(0x300A, 0x0144), path, "Table Top Roll Angle") != 0.0)
  {
    lfdrrExceptionMacro(path << ": Table Top Roll Angle (300a,0144) is not 0; a rolled table top is not handled");
  }
  if (optional(0x3002, 0x000E, 1, "X-Ray Image Receptor Angle")[0] != 0.0)
  {
    lfdrrExceptionMacro(path << ": X-Ray Image Receptor Angle (3002,000e) is not 0; a rotated receptor is not handled");
  }
  const double                  sad = Numbers(ds, gdcm::Tag(0x3002, 0x0022), 1, path, "Radiation Machine SAD")[0];
  const double                  sid = Numbers(ds, gdcm::Tag(0x3002, 0x0026), 1, path, "RT Image SID")[0];
  const auto                    spacing = Numbers(ds, gdcm::Tag(0x3002, 0x0011), 2, path, "Image Plane Pixel Spacing");
  const double                  gantry = optional(0x300A, 0x011E, 1, "Gantry Angle")[0];
  const auto                    translation = optional(0x3002, 0x000D, 3, "X-Ray Image Receptor Translation");
  const unsigned int            rows = UnsignedShort(ds, gdcm::Tag(0x0028, 0x0010));
  const unsigned int            columns = UnsignedShort(ds, gdcm::Tag(0x0028, 0x0011));
  ProjectionGeometry::PointType iso;
  if (!Text(ds, gdcm::Tag(0x300A, 0x012C)).empty())
  {
    const auto c = Numbers(ds, gdcm::Tag(0x300A, 0x012C), 3, path, "Isocenter Position");
    std::copy(c.begin(), c.end(), iso.Begin());
  }
  else if (isocenter)
  {
    iso = *isocenter;
  }
  else
  {
    lfdrrExceptionMacro(path << ": the RT Image has no Isocenter Position (300a,012c); give the isocenter "
                                "(--isocenter X,Y,Z)");
  }
  // Without a receptor position the first pixel lies so that the image is centred on the beam.
  std::vector<double> first = { -0.5 * (columns - 1.0) * spacing[1], 0.5 * (rows - 1.0) * spacing[0] };
  if (!Text(ds, gdcm::Tag(0x3002, 0x0012)).empty())
  {
    first = Numbers(ds, gdcm::Tag(0x3002, 0x0012), 2, path, "RT Image Position");
  }
  // The receptor's axes and the source in the fixed frame (IEC 61217), in LPS for the position and the couch.
  const double r = gantry * Pi / 180.0;
  const auto   xr = FixedToLPS(position, couch, std::cos(r), 0.0, -std::sin(r));
  const auto   yr = FixedToLPS(position, couch, 0.0, 1.0, 0.0);
  const auto   towardsSource = FixedToLPS(position, couch, std::sin(r), 0.0, std::cos(r));
  auto         geometry = ProjectionGeometry::New();
  geometry->SetPatientPosition(position);
  geometry->SetCouchAngle(couch);
  const auto source = iso + towardsSource * sad;
  const auto centre = source - towardsSource * sid;
  geometry->SetSourcePoint(source);
  geometry->SetIsocenter(iso);
  geometry->SetDetectorOrigin(centre + xr * (first[0] + translation[0]) + yr * (first[1] + translation[1]));
  geometry->SetDetectorU(xr);
  geometry->SetDetectorV(-yr);
  ProjectionGeometry::SpacingType s;
  s[0] = spacing[1];
  s[1] = spacing[0];
  geometry->SetDetectorSpacing(s);
  geometry->SetDetectorSize({ { columns, rows } });
  try
  {
    geometry->Validate();
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(path << ": the geometry of the RT Image (" << columns << "x" << rows
                             << " pixels) is impossible: " << e.GetDescription());
  }
  return geometry;
}
} // namespace

RTImageFile::Radiograph
RTImageFile::ReadRadiograph(const std::string & path, const ProjectionGeometry * geometry,
                            const ProjectionGeometry::PointType * isocenter)
{
  Radiograph           out;
  DICOMFileCheck::Info info;
  const gdcm::DataSet  ds = ReadDataSet(path, &info);
  CheckOneImage(ds, path);
  if (geometry)
  {
    out.geometry = geometry;
  }
  else
  {
    out.geometry = GeometryOf(ds, path, isocenter);
  }
  const std::string relationship = Text(ds, gdcm::Tag(0x0028, 0x1040));
  int               sign = 1;
  if (ds.FindDataElement(gdcm::Tag(0x0028, 0x1041)) && !ds.GetDataElement(gdcm::Tag(0x0028, 0x1041)).IsEmpty())
  {
    const gdcm::ByteValue * bytes = ds.GetDataElement(gdcm::Tag(0x0028, 0x1041)).GetByteValue();
    int16_t                 value = 1;
    if (bytes && bytes->GetLength() >= sizeof(value))
    {
      std::memcpy(&value, bytes->GetPointer(), sizeof(value));
    }
    sign = value < 0 ? -1 : 1;
  }
  if (relationship.empty() && sign < 0)
  {
    lfdrrExceptionMacro(path << ": Pixel Intensity Relationship (0028,1040) is missing but its Sign (0028,1041) is "
                                "-1; without LIN or LOG the values' meaning is unknown");
  }
  if (relationship == "LIN" || relationship.empty())
  {
    if (sign < 0)
    {
      lfdrrExceptionMacro(path << ": Pixel Intensity Relationship (0028,1040) LIN with sign -1 (inverted "
                                  "intensities) is not handled");
    }
    out.type = "intensity";
  }
  else if (relationship == "LOG")
  {
    out.type = "line-integral";
  }
  else
  {
    lfdrrExceptionMacro(path << ": Pixel Intensity Relationship (0028,1040) " << relationship
                             << " is neither LIN nor LOG");
  }
  out.identity = IdentityOf(ds);
  // The Modality LUT's values, read without GDCM (MONOCHROME1 as MONOCHROME2: see ReadPixels()).
  out.image = ReadPixels(path, info);
  out.image->SetSpacing(out.geometry->GetDetectorSpacing());
  if (out.type == "line-integral" && sign > 0)
  {
    float * v = out.image->GetBufferPointer();
    std::transform(v, v + out.image->GetBufferedRegion().GetNumberOfPixels(), v, [](float x) { return -x; });
  }
  return out;
}

Image<float, 2>::Pointer
RTImageFile::ReadPixels(const std::string & path)
{
  if (!IsDICOM(path))
  {
    lfdrrExceptionMacro(path << ": not a DICOM file");
  }
  return ReadPixels(path, DICOMFileCheck::Check(path));
}

Image<float, 2>::Pointer
RTImageFile::ReadPixels(const std::string & path, const DICOMFileCheck::Info & info)
{
  using ImageType = Image<float, 2>;
  const std::size_t bytesPerSample = info.bitsAllocated / 8;
  const std::size_t n = static_cast<std::size_t>(info.rows) * info.columns;
  if (!info.hasPixelData || info.samplesPerPixel != 1 || info.frames != 1 ||
      (bytesPerSample != 1 && bytesPerSample != 2 && bytesPerSample != 4) ||
      info.pixelDataLength < n * bytesPerSample || info.pixelDataOffset + n * bytesPerSample > info.fileSize)
  {
    lfdrrExceptionMacro(path << ": not a one-frame grey-level image as DICOMFileCheck describes it");
  }
  std::vector<unsigned char> bytes(n * bytesPerSample);
  {
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(info.pixelDataOffset));
    if (!in.read(reinterpret_cast<char *>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
    {
      lfdrrExceptionMacro(path << ": Pixel Data (7fe0,0010) cannot be read (the file changed while being read?)");
    }
  }
  auto                  image = ImageType::New();
  ImageType::SizeType   size = { { info.columns, info.rows } };
  ImageType::RegionType region(size);
  image->SetRegions(region);
  image->Allocate();
  float *             out = image->GetBufferPointer();
  const unsigned int  bits = info.bitsStored;
  const std::uint64_t mask = bits >= 32 ? 0xFFFFFFFFull : ((std::uint64_t{ 1 } << bits) - 1);
  const bool          isSigned = info.pixelRepresentation == 1;
  const double        slope = info.rescaleSlope;
  const double        intercept = info.rescaleIntercept;
  constexpr double    largest = std::numeric_limits<float>::max();
  bool                finite = true;
  for (std::size_t k = 0; k < n; ++k)
  {
    std::uint64_t raw = 0;
    for (std::size_t b = 0; b < bytesPerSample; ++b)
    {
      raw |= static_cast<std::uint64_t>(bytes[k * bytesPerSample + b]) << (8 * b); // little endian
    }
    raw &= mask; // the bits above High Bit are not the pixel's (PS3.5 8.1.1)
    const double stored = isSigned && ((raw >> (bits - 1)) & 1u) ? static_cast<double>(raw) - std::ldexp(1.0, bits)
                                                                 : static_cast<double>(raw);
    const double value = stored * slope + intercept;
    finite = finite && std::abs(value) <= largest;
    out[k] = static_cast<float>(value);
  }
  if (!finite)
  {
    lfdrrExceptionMacro(path << ": Rescale Slope (0028,1053) " << slope << " and Rescale Intercept (0028,1052) "
                             << intercept << " give values beyond the range of a float");
  }
  return image;
}

std::string
RTImageFile::CommonType(const std::vector<Radiograph> & views, const std::string & given)
{
  if (!given.empty())
  {
    return given;
  }
  std::string common;
  for (std::size_t k = 0; k < views.size(); ++k)
  {
    if (!common.empty() && views[k].type != common)
    {
      lfdrrExceptionMacro("view " << k + 1 << " holds " << views[k].type << " values but an earlier view " << common
                                  << " values; give the radiograph type");
    }
    common = views[k].type;
  }
  return common;
}

RTImageFile::Placement
RTImageFile::Express(const ProjectionGeometry & geometry)
{
  const auto & iso = geometry.GetIsocenter();
  const auto & source = geometry.GetSourcePoint();
  const auto   d = source - iso;
  Placement    p;
  p.sad = d.GetNorm();
  // The source in the fixed frame f: LPS = A f with A = M R_z(couch)^T orthonormal, so f = A^T LPS.
  const auto                           position = geometry.GetPatientPosition();
  const auto                           couch = geometry.GetCouchAngle();
  const PatientPosition::MatrixType    toFixed(PatientPosition::FixedToPatient(position, couch).GetTranspose());
  const ProjectionGeometry::VectorType df = toFixed * d;
  if (!(p.sad > 0.0) || std::abs(df[1]) > PlacementTolerance)
  {
    lfdrrExceptionMacro("an RT Image cannot express this geometry: the source is "
                        << df[1] << " mm off the gantry's plane through the isocenter (along the gantry axis Y_F of "
                        << position << " at couch " << couch << " degrees); it must lie on it");
  }
  double g = std::atan2(df[0], df[2]) * 180.0 / Pi;
  if (g < 0.0)
  {
    g += 360.0;
  }
  p.gantry = g >= 360.0 ? 0.0 : g;
  const double r = p.gantry * Pi / 180.0;
  const auto   xr = FixedToLPS(position, couch, std::cos(r), 0.0, -std::sin(r));
  const auto   yr = FixedToLPS(position, couch, 0.0, 1.0, 0.0);
  if ((geometry.GetDetectorU() - xr).GetNorm() > 1e-6 || (geometry.GetDetectorV() + yr).GetNorm() > 1e-6)
  {
    lfdrrExceptionMacro("an RT Image cannot express this geometry: its detector rows and columns are not the "
                        "receptor's axes at gantry angle "
                        << p.gantry << " (u = X_R, v = -Y_R); a rotated or tilted detector has no RT Image form");
  }
  const auto beam = (iso - source) / p.sad;
  p.sid = (geometry.GetDetectorOrigin() - source) * beam;
  const auto centre = source + beam * p.sid;
  const auto offset = geometry.GetDetectorOrigin() - centre;
  p.position[0] = offset * xr;
  p.position[1] = offset * yr;
  p.columnSpacing = geometry.GetDetectorSpacing()[0];
  p.rowSpacing = geometry.GetDetectorSpacing()[1];
  return p;
}

void
RTImageFile::Write(const Image<float, 2> * drr, const ProjectionGeometry & geometry, const std::string & path,
                   const Identity & identity)
{
  const Placement p = Express(geometry);
  const auto &    size = drr->GetLargestPossibleRegion().GetSize();
  const auto &    detector = geometry.GetDetectorSize();
  if (size[0] != detector[0] || size[1] != detector[1])
  {
    lfdrrExceptionMacro("the DRR is " << size[0] << "x" << size[1] << " pixels but its geometry's detector "
                                      << detector[0] << "x" << detector[1]);
  }
  const std::size_t n = size[0] * size[1];
  const float *     values = drr->GetBufferPointer();
  // Every value, not the extremes alone: a NaN is neither the least nor the largest.
  if (!std::all_of(values, values + n, [](float v) { return std::isfinite(v); }))
  {
    lfdrrExceptionMacro("the DRR holds values that are not finite; an RT Image cannot store them");
  }
  const auto   range = std::minmax_element(values, values + n);
  const double low = *range.first;
  const double high = *range.second;
  // The intercept and slope as written (DS text), so that stored x slope + intercept is what a reader gets.
  const std::string     interceptText = Decimal(low);
  const std::string     slopeText = Decimal(high > low ? (high - low) / 65535.0 : 1.0);
  const double          intercept = std::stod(interceptText);
  const double          slope = std::stod(slopeText);
  std::vector<uint16_t> stored(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    const double q = std::round((values[k] - intercept) / slope);
    stored[k] = static_cast<uint16_t>(std::min(65535.0, std::max(0.0, q)));
  }

  gdcm::ImageWriter writer;
  gdcm::Image &     image = writer.GetImage();
  image.SetNumberOfDimensions(2);
  image.SetDimension(0, static_cast<unsigned int>(size[0]));
  image.SetDimension(1, static_cast<unsigned int>(size[1]));
  image.SetPixelFormat(gdcm::PixelFormat::UINT16);
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  image.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  // GDCM writes the spacing into the SOP class' own tag, Image Plane Pixel Spacing (row \ column).
  image.SetSpacing(0, p.columnSpacing);
  image.SetSpacing(1, p.rowSpacing);
  gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
  pixels.SetByteValue(reinterpret_cast<const char *>(stored.data()), static_cast<uint32_t>(n * sizeof(uint16_t)));
  image.SetDataElement(pixels);

  gdcm::DataSet &    ds = writer.GetFile().GetDataSet();
  gdcm::UIDGenerator uid;
  const std::string  date = Now("%Y%m%d");
  const std::string  time = Now("%H%M%S");
  auto               put = [&ds](uint16_t group, uint16_t element, const std::string & value) {
    Put(ds, gdcm::Tag(group, element), value);
  };
  // SOP Common
  put(0x0008, 0x0016, RTImageStorage);
  put(0x0008, 0x0018, uid.Generate());
  // Patient, General Study, Frame of Reference: the CT's where it is DICOM, else a new study and frame.
  Identity fields = identity;
  if (fields.studyInstanceUID.empty())
  {
    fields.studyInstanceUID = uid.Generate();
    fields.studyDate = date;
    fields.studyTime = time;
  }
  if (fields.frameOfReferenceUID.empty())
  {
    fields.frameOfReferenceUID = uid.Generate();
  }
  for (const auto & field : IdentityTags)
  {
    Put(ds, field.tag, fields.*field.member);
  }
  // RT Series, General Equipment, Frame of Reference
  put(0x0008, 0x0060, "RTIMAGE");
  put(0x0020, 0x000E, uid.Generate());
  put(0x0020, 0x0011, "1");
  put(0x0008, 0x1070, "");
  put(0x0008, 0x0070, "LightFieldDRR");
  // General Image
  put(0x0020, 0x0013, "1");
  put(0x0020, 0x0020, "");
  put(0x0008, 0x0023, date);
  put(0x0008, 0x0033, time);
  // RT Image
  put(0x0008, 0x0008, "DERIVED\\SECONDARY\\DRR");
  put(0x0008, 0x0064, "WSD");
  put(0x3002, 0x0002, "DRR");
  put(0x3002, 0x000C, "NORMAL");
  put(0x3002, 0x000E, "0");
  put(0x3002, 0x0011, Decimals({ p.rowSpacing, p.columnSpacing }));
  put(0x3002, 0x0012, Decimals({ p.position[0], p.position[1] }));
  put(0x3002, 0x0022, Decimal(p.sad));
  put(0x3002, 0x0026, Decimal(p.sid));
  put(0x300A, 0x011E, Decimal(p.gantry));
  const auto & iso = geometry.GetIsocenter();
  put(0x300A, 0x012C, Decimals({ iso[0], iso[1], iso[2] }));
  put(0x3002, 0x0020, ""); // Radiation Machine Name, type 2: no machine made a DRR
  put(0x300A, 0x00B3, ""); // Primary Dosimeter Unit, type 2
  // Patient Position, required with the Isocenter Position, and the couch: how the geometry was made.
  put(0x0018, 0x5100, PatientPosition::ToName(geometry.GetPatientPosition()));
  put(0x300A, 0x0122, Decimal(geometry.GetCouchAngle()));
  put(0x0028, 0x1040, "LOG");
  {
    // Pixel Intensity Relationship Sign (SS): -1, larger values mean less intensity.
    gdcm::DataElement sign(gdcm::Tag(0x0028, 0x1041));
    sign.SetVR(gdcm::VR::SS);
    const int16_t minusOne = -1;
    sign.SetByteValue(reinterpret_cast<const char *>(&minusOne), sizeof(minusOne));
    ds.Replace(sign);
  }
  // Modality LUT: value = stored x slope + intercept (the path integral).
  put(0x0028, 0x1052, interceptText);
  put(0x0028, 0x1053, slopeText);
  put(0x0028, 0x1054, "US");

  writer.SetFileName(path.c_str());
  if (!writer.Write())
  {
    lfdrrExceptionMacro("cannot write the RT Image " << path);
  }
}
} // namespace itk
