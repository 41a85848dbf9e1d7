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
// The file formats below the renderers: DICOM RT Images (RTImageFile) against the IEC 61217 formulas and against
// what ITK's GDCMImageIO reads of them, memory-mapped files (MappedFile) against the bytes written and a cut
// made with truncate(2), and radiographs (RadiographReader) written by ITK's own writers, good and bad.
#include "itkAtomicFileWriter.h"
#include "itkCTVolumeReader.h"
#include "itkDICOMFileCheck.h"
#include "itkGDCMImageIO.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkMetaDataObject.h"
#include "itkProjectionGeometry.h"
#include "itkRTImageFile.h"
#include "itkRTStructureSetFile.h"
#include "itkRadiographReader.h"
#include "lfdrrTestUtilities.h"
// Private to the library (src/, not installed); its symbols are exported from the shared library.
#include "../src/itkMappedFile.h"

#include "gdcmReader.h"
#include "gdcmSequenceOfItems.h"
#include "gdcmTrace.h"
#include "gdcmWriter.h"
#include "lfdrrHostBusGuard.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

using namespace lfdrr_test;

namespace
{
using itk::MappedFile;
using itk::ProjectionGeometry;
using itk::RadiographReader;
using itk::RTImageFile;
using itk::RTStructureSetFile;

constexpr double Pi = 3.14159265358979323846;
constexpr double SAD = 1000.0;
constexpr double SID = 1500.0;
// A non-square detector with non-square pixels: rows and columns, and their spacings, cannot be confused.
constexpr unsigned int Columns = 48;
constexpr unsigned int Rows = 40;
constexpr double       ColumnSpacing = 5.0;
constexpr double       RowSpacing = 4.0;
// The detector moved in its plane off the beam, so that the RT Image Position is not the centred default.
constexpr double ShiftU = 7.25;
constexpr double ShiftV = -3.5;
constexpr double GeometryTolerance = 1e-6; // mm, and for the unit vectors

ProjectionGeometry::PointType
Isocenter()
{
  ProjectionGeometry::PointType iso;
  iso[0] = 3.25;
  iso[1] = -7.5;
  iso[2] = 11.0;
  return iso;
}

// The geometry of `lfdrr geometry --gantry`, its detector moved by (ShiftU, ShiftV) mm along u and v.
ProjectionGeometry::Pointer
MakeGeometry(double gantry)
{
  ProjectionGeometry::SpacingType spacing;
  spacing[0] = ColumnSpacing;
  spacing[1] = RowSpacing;
  auto g = ProjectionGeometry::FromConventional(SAD, SID, gantry, Isocenter(), { { Columns, Rows } }, spacing);
  g->SetDetectorOrigin(g->GetDetectorOrigin() + g->GetDetectorU() * ShiftU + g->GetDetectorV() * ShiftV);
  return g;
}

// The oracle, written out from PS3.3 C.8.8.2 and IEC 61217 (head-first supine, LPS), not from the library: at
// gantry g the source is iso + SAD (sin g, -cos g, 0), u = X_R = (cos g, sin g, 0), v = -Y_R = (0, 0, -1), the
// detector's centre iso - (SID - SAD)(sin g, -cos g, 0), and pixel (0, 0) half the grid up and left of it.
struct Expected
{
  ProjectionGeometry::PointType  source, origin;
  ProjectionGeometry::VectorType u, v;
};
Expected
ExpectedGeometry(double gantry)
{
  const double r = gantry * Pi / 180.0;
  const auto   iso = Isocenter();
  Expected     e;
  const double towards[3] = { std::sin(r), -std::cos(r), 0.0 };
  e.u[0] = std::cos(r);
  e.u[1] = std::sin(r);
  e.u[2] = 0.0;
  e.v[0] = 0.0;
  e.v[1] = 0.0;
  e.v[2] = -1.0;
  for (int d = 0; d < 3; ++d)
  {
    e.source[d] = iso[d] + SAD * towards[d];
    const double centre = iso[d] - (SID - SAD) * towards[d];
    e.origin[d] = centre + (ShiftU - 0.5 * (Columns - 1) * ColumnSpacing) * e.u[d] +
                  (ShiftV - 0.5 * (Rows - 1) * RowSpacing) * e.v[d];
  }
  return e;
}

// A DRR with known, smoothly varying values, negative ones too (a negative Rescale Intercept).
DRRType::Pointer
MakeDRR(unsigned int nu = Columns, unsigned int nv = Rows)
{
  auto                drr = DRRType::New();
  DRRType::SizeType   size = { { nu, nv } };
  DRRType::RegionType region(size);
  drr->SetRegions(region);
  drr->Allocate();
  float * p = drr->GetBufferPointer();
  for (unsigned int j = 0; j < nv; ++j)
  {
    for (unsigned int i = 0; i < nu; ++i)
    {
      p[i + j * nu] = static_cast<float>(0.25 + 0.05 * i + 0.11 * j + 0.3 * std::sin(0.7 * i) * std::cos(0.4 * j));
    }
  }
  if (nu > 5 && nv > 7)
  {
    p[5 + 7 * nu] = -0.4f; // the minimum, inside the image
  }
  return drr;
}

bool
Exists(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A file in the output folder, removed first so that a run never sees an earlier run's file.
std::string
Fresh(const std::string & name)
{
  const std::string path = OutputDir() + "/fileformats_" + name;
  std::remove(path.c_str());
  return path;
}

// The refusal is one line that begins with the file's path and says `problem`.
void
ExpectRefusedNaming(const std::string & message, const std::string & path, const std::string & problem)
{
  ASSERT_FALSE(message.empty()) << path << " was not refused (expected: " << problem << ")";
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(problem), std::string::npos) << message;
}

void
ExpectSameGeometry(const ProjectionGeometry & a, const ProjectionGeometry & b, const std::string & what)
{
  EXPECT_LT(a.GetSourcePoint().EuclideanDistanceTo(b.GetSourcePoint()), GeometryTolerance) << what;
  EXPECT_LT(a.GetDetectorOrigin().EuclideanDistanceTo(b.GetDetectorOrigin()), GeometryTolerance) << what;
  EXPECT_LT((a.GetDetectorU() - b.GetDetectorU()).GetNorm(), GeometryTolerance) << what;
  EXPECT_LT((a.GetDetectorV() - b.GetDetectorV()).GetNorm(), GeometryTolerance) << what;
  EXPECT_LT(a.GetIsocenter().EuclideanDistanceTo(b.GetIsocenter()), GeometryTolerance) << what;
  EXPECT_NEAR(a.GetDetectorSpacing()[0], b.GetDetectorSpacing()[0], GeometryTolerance) << what;
  EXPECT_NEAR(a.GetDetectorSpacing()[1], b.GetDetectorSpacing()[1], GeometryTolerance) << what;
  EXPECT_EQ(a.GetDetectorSize(), b.GetDetectorSize()) << what;
}

std::string
Trimmed(std::string s)
{
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  while (!s.empty() && s.front() == ' ')
  {
    s.erase(0, 1);
  }
  return s;
}

// The value of a DICOM tag ("3002|0026") as ITK's GDCMImageIO put it in the image's dictionary, padding removed;
// keys are looked up without regard to the case of their hex digits.
std::string
TagOf(const itk::MetaDataDictionary & dictionary, const std::string & key)
{
  std::string value;
  if (itk::ExposeMetaData<std::string>(dictionary, key, value))
  {
    return Trimmed(value);
  }
  auto lower = [](std::string s) {
    for (char & c : s)
    {
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return s;
  };
  for (const auto & k : dictionary.GetKeys())
  {
    if (lower(k) == lower(key) && itk::ExposeMetaData<std::string>(dictionary, k, value))
    {
      return Trimmed(value);
    }
  }
  ADD_FAILURE() << "ITK's GDCMImageIO read no tag " << key;
  return {};
}

// The numbers of a DICOM multi-valued DS ("4\5").
std::vector<double>
NumbersOf(const std::string & text)
{
  std::vector<double> out;
  std::size_t         start = 0;
  while (start <= text.size() && !text.empty())
  {
    const std::size_t end = std::min(text.find('\\', start), text.size());
    out.push_back(std::strtod(text.substr(start, end - start).c_str(), nullptr));
    start = end + 1;
  }
  return out;
}

// The RT Image read by ITK's own DICOM reader (GDCMImageIO, which applies the Modality LUT), as float.
DRRType::Pointer
ReadWithITK(const std::string & path)
{
  auto reader = itk::ImageFileReader<DRRType>::New();
  reader->SetImageIO(itk::GDCMImageIO::New());
  reader->SetFileName(path);
  reader->Update();
  return reader->GetOutput();
}

// A copy of the DICOM file `from` at `to`, its data set edited by `edit` (GDCM's plain reader and writer).
void
EditDICOM(const std::string & from, const std::string & to, const std::function<void(gdcm::DataSet &)> & edit)
{
  gdcm::Reader reader;
  reader.SetFileName(from.c_str());
  ASSERT_TRUE(reader.Read()) << from;
  edit(reader.GetFile().GetDataSet());
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(to.c_str());
  ASSERT_TRUE(writer.Write()) << to;
}

// Sets an element of text (padded to even length with a space, as PS3.5 asks of these VRs).
void
SetText(gdcm::DataSet & ds, uint16_t group, uint16_t element, const gdcm::VR & vr, std::string value)
{
  if (value.size() % 2 != 0)
  {
    value += ' ';
  }
  gdcm::DataElement e(gdcm::Tag(group, element));
  e.SetVR(vr);
  e.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(e);
}

void
WriteBytes(const std::string & path, const std::vector<char> & bytes)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::vector<char>
RandomBytes(std::size_t n, unsigned int seed)
{
  std::mt19937                       rng(seed);
  std::uniform_int_distribution<int> byte(1, 255); // never 0: a zero read back is the guard's, not the file's
  std::vector<char>                  bytes(n);
  for (char & b : bytes)
  {
    b = static_cast<char>(byte(rng));
  }
  return bytes;
}

std::size_t
PageSize()
{
  return static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}
} // namespace

// ---------------------------------------------------------------------------------------------------------------
// RTImageFile

TEST(RTImageFile, GeometryRoundTripsAtGantry0_90_33_5And270)
{
  for (const double gantry : { 0.0, 90.0, 33.5, 270.0 })
  {
    const std::string what = "gantry " + std::to_string(gantry);
    const auto        written = MakeGeometry(gantry);
    const std::string path = Fresh("round_trip.dcm");
    RTImageFile::Write(MakeDRR(), *written, path, RTImageFile::Identity{});
    ASSERT_TRUE(RTImageFile::IsDICOM(path)) << what;

    const auto back = RTImageFile::ReadGeometry(path);
    ExpectSameGeometry(*back, *written, what);
    // The convention itself, from the formulas rather than from FromConventional().
    const Expected e = ExpectedGeometry(gantry);
    EXPECT_LT(back->GetSourcePoint().EuclideanDistanceTo(e.source), GeometryTolerance) << what;
    EXPECT_LT(back->GetDetectorOrigin().EuclideanDistanceTo(e.origin), GeometryTolerance) << what;
    EXPECT_LT((back->GetDetectorU() - e.u).GetNorm(), GeometryTolerance) << what;
    EXPECT_LT((back->GetDetectorV() - e.v).GetNorm(), GeometryTolerance) << what;
    EXPECT_EQ(back->GetDetectorSize()[0], Columns) << what;
    EXPECT_EQ(back->GetDetectorSize()[1], Rows) << what;
    EXPECT_DOUBLE_EQ(back->GetDetectorSpacing()[0], ColumnSpacing) << what;
    EXPECT_DOUBLE_EQ(back->GetDetectorSpacing()[1], RowSpacing) << what;
    // RadiographReader::ReadGeometry() takes an RT Image for a geometry file.
    ExpectSameGeometry(
      *itk::RadiographReader::ReadGeometry(path), *written, what + " (RadiographReader::ReadGeometry)");
    std::remove(path.c_str());
  }
}

TEST(RTImageFile, ExpressGivesThePlacementOfTheRTImageModule)
{
  // Gantry -90 is 270 (angles in [0, 360)); 359.5 stays 359.5.
  for (const auto & [given, gantry] :
       std::vector<std::pair<double, double>>{ { 0, 0 }, { 33.5, 33.5 }, { -90, 270 }, { 359.5, 359.5 } })
  {
    const std::string what = "gantry " + std::to_string(given);
    const auto        p = RTImageFile::Express(*MakeGeometry(given));
    EXPECT_NEAR(p.gantry, gantry, 1e-9) << what;
    EXPECT_NEAR(p.sad, SAD, 1e-9) << what;
    EXPECT_NEAR(p.sid, SID, 1e-9) << what;
    // The first pixel's centre in (X_R, Y_R) from the beam's point on the receptor: left by 23.5 columns, up
    // (Y_R = -v) by 19.5 rows, plus the shift.
    EXPECT_NEAR(p.position[0], -117.5 + ShiftU, 1e-9) << what;
    EXPECT_NEAR(p.position[1], 78.0 - ShiftV, 1e-9) << what;
    EXPECT_DOUBLE_EQ(p.columnSpacing, ColumnSpacing) << what;
    EXPECT_DOUBLE_EQ(p.rowSpacing, RowSpacing) << what;
  }
}

TEST(RTImageFile, ITKsGDCMImageIOReadsTheRTImageModule)
{
  const double          gantry = 33.5;
  const auto            geometry = MakeGeometry(gantry);
  const std::string     path = Fresh("tags.dcm");
  RTImageFile::Identity identity;
  identity.patientName = "Phantom^Test";
  identity.patientID = "LFDRR-7";
  identity.studyInstanceUID = "1.2.826.0.1.3680043.2.1125.7";
  identity.frameOfReferenceUID = "1.2.826.0.1.3680043.2.1125.9";
  RTImageFile::Write(MakeDRR(), *geometry, path, identity);

  const auto   image = ReadWithITK(path);
  const auto & d = image->GetMetaDataDictionary();
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[0], Columns);
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[1], Rows);
  EXPECT_EQ(TagOf(d, "0008|0016"), "1.2.840.10008.5.1.4.1.1.481.1"); // RT Image Storage
  EXPECT_EQ(TagOf(d, "0008|0060"), "RTIMAGE");
  EXPECT_EQ(TagOf(d, "0028|0010"), std::to_string(Rows));
  EXPECT_EQ(TagOf(d, "0028|0011"), std::to_string(Columns));
  EXPECT_EQ(TagOf(d, "0028|0004"), "MONOCHROME2");
  EXPECT_EQ(TagOf(d, "0028|0100"), "16");                      // Bits Allocated
  EXPECT_EQ(TagOf(d, "0028|0103"), "0");                       // Pixel Representation: unsigned
  EXPECT_NEAR(std::stod(TagOf(d, "300a|011e")), gantry, 1e-9); // Gantry Angle
  EXPECT_NEAR(std::stod(TagOf(d, "3002|0022")), SAD, 1e-9);    // Radiation Machine SAD
  EXPECT_NEAR(std::stod(TagOf(d, "3002|0026")), SID, 1e-9);    // RT Image SID
  EXPECT_EQ(NumbersOf(TagOf(d, "3002|0011")), (std::vector<double>{ RowSpacing, ColumnSpacing })); // row, column
  const auto position = NumbersOf(TagOf(d, "3002|0012")); // RT Image Position, the first pixel's centre
  ASSERT_EQ(position.size(), 2u);
  EXPECT_NEAR(position[0], -117.5 + ShiftU, 1e-6);
  EXPECT_NEAR(position[1], 78.0 - ShiftV, 1e-6);
  const auto iso = NumbersOf(TagOf(d, "300a|012c")); // Isocenter Position
  ASSERT_EQ(iso.size(), 3u);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(iso[k], Isocenter()[k], 1e-9);
  }
  EXPECT_EQ(TagOf(d, "3002|000c"), "NORMAL");
  EXPECT_EQ(std::stod(TagOf(d, "3002|000e")), 0.0); // X-Ray Image Receptor Angle
  EXPECT_EQ(TagOf(d, "0018|5100"), "HFS");
  EXPECT_EQ(TagOf(d, "0028|1040"), "LOG");
  EXPECT_EQ(TagOf(d, "0028|1041"), "-1");
  // The CT's identity is carried over, and read back by ReadIdentity() too.
  EXPECT_EQ(TagOf(d, "0010|0020"), "LFDRR-7");
  EXPECT_EQ(TagOf(d, "0020|000d"), identity.studyInstanceUID);
  EXPECT_EQ(TagOf(d, "0020|0052"), identity.frameOfReferenceUID);
  const auto read = RTImageFile::ReadIdentity(path);
  EXPECT_EQ(read.patientName, identity.patientName);
  EXPECT_EQ(read.patientID, identity.patientID);
  EXPECT_EQ(read.studyInstanceUID, identity.studyInstanceUID);
  EXPECT_EQ(read.frameOfReferenceUID, identity.frameOfReferenceUID);

  // Without a CT's identity each DRR gets a study and a frame of reference of its own.
  const std::string other = Fresh("tags_new.dcm");
  RTImageFile::Write(MakeDRR(), *geometry, other, RTImageFile::Identity{});
  const auto fresh = RTImageFile::ReadIdentity(other);
  EXPECT_FALSE(fresh.studyInstanceUID.empty());
  EXPECT_FALSE(fresh.frameOfReferenceUID.empty());
  EXPECT_NE(fresh.studyInstanceUID, identity.studyInstanceUID);
  // A CT that is not DICOM has no identity.
  const std::string mha = Fresh("tags_ct.mha");
  itk::WriteImage(MakeDRR(), mha);
  EXPECT_TRUE(RTImageFile::ReadIdentity(mha).patientID.empty());
  EXPECT_TRUE(RTImageFile::ReadIdentity(mha).studyInstanceUID.empty());
  for (const auto & f : { path, other, mha })
  {
    std::remove(f.c_str());
  }
}

TEST(RTImageFile, PixelValuesComeBackWithinHalfARescaleSlope)
{
  const auto        geometry = MakeGeometry(90);
  const auto        drr = MakeDRR();
  const std::string path = Fresh("values.dcm");
  RTImageFile::Write(drr, *geometry, path, RTImageFile::Identity{});
  const float * v = drr->GetBufferPointer();
  const auto    n = drr->GetBufferedRegion().GetNumberOfPixels();
  const double  low = *std::min_element(v, v + n);
  const double  high = *std::max_element(v, v + n);
  ASSERT_LT(low, 0.0);
  ASSERT_GT(high, 5.0);

  // The Modality LUT as written: 16 bits over the DRR's range.
  const auto   itkImage = ReadWithITK(path);
  const auto & d = itkImage->GetMetaDataDictionary();
  const double slope = std::stod(TagOf(d, "0028|1053"));
  const double intercept = std::stod(TagOf(d, "0028|1052"));
  EXPECT_NEAR(slope, (high - low) / 65535.0, 1e-12 * (high - low));
  EXPECT_NEAR(intercept, low, 1e-12);
  ASSERT_LT(slope, 2e-4); // so that half a slope is a tight tolerance
  // Half a slope, and the float rounding of a value below 8 (half an ulp, 4.8e-7).
  const double tolerance = 0.5 * slope + 4.8e-7;

  // ITK's reader (the oracle) and RTImageFile's own, which also gives the geometry and the type.
  const auto view = RTImageFile::ReadRadiograph(path);
  EXPECT_EQ(view.type, "line-integral");
  ExpectSameGeometry(*view.geometry, *geometry, "ReadRadiograph");
  for (const DRRType * read : { itkImage.GetPointer(), view.image.GetPointer() })
  {
    ASSERT_EQ(read->GetBufferedRegion().GetNumberOfPixels(), n);
    const float * r = read->GetBufferPointer();
    double        worst = 0.0;
    for (std::size_t k = 0; k < n; ++k)
    {
      worst = std::max(worst, std::abs(static_cast<double>(r[k]) - v[k]));
    }
    EXPECT_LE(worst, tolerance) << (read == itkImage.GetPointer() ? "GDCMImageIO" : "ReadRadiograph");
  }
  // With a geometry given, that geometry is the view's, whatever the tags say.
  const auto other = MakeGeometry(0);
  EXPECT_EQ(RTImageFile::ReadRadiograph(path, other).geometry.GetPointer(), other.GetPointer());
  std::remove(path.c_str());
}

TEST(RTImageFile, WhatItCannotWriteIsRefusedAndNoFileIsLeft)
{
  const auto drr = MakeDRR();
  // A detector rotated about the beam (gantry 0: the beam runs along +y).
  auto                           tilted = MakeGeometry(0);
  const double                   c = std::cos(0.2), s = std::sin(0.2);
  ProjectionGeometry::VectorType u, v;
  u[0] = c;
  u[1] = 0.0;
  u[2] = s;
  v[0] = s;
  v[1] = 0.0;
  v[2] = -c;
  tilted->SetDetectorU(u);
  tilted->SetDetectorV(v);
  // A source off the gantry's plane through the isocenter.
  auto                          lifted = MakeGeometry(33.5);
  ProjectionGeometry::PointType source = lifted->GetSourcePoint();
  source[2] += 5.0;
  lifted->SetSourcePoint(source);

  const std::string path = Fresh("refused.dcm");
  for (const auto & [refused, problem] : std::vector<std::pair<const ProjectionGeometry *, std::string>>{
         { tilted.GetPointer(), "rotated or tilted detector" }, { lifted.GetPointer(), "off the gantry's plane" } })
  {
    const ProjectionGeometry * geometry = refused; // a lambda may not capture a structured binding before C++20
    const std::string message = Refusal([&] { RTImageFile::Write(drr, *geometry, path, RTImageFile::Identity{}); });
    EXPECT_NE(message.find("an RT Image cannot express this geometry"), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_FALSE(Exists(path)) << problem;
    // Through the module's writer (what `lfdrr drr -o X.dcm` calls): refused before any file is made.
    EXPECT_THROW(itk::AtomicFileWriter::WriteDRR(drr, path, *geometry, ""), itk::ExceptionObject);
    EXPECT_FALSE(Exists(path)) << problem;
    EXPECT_EQ(itk::AtomicFileWriter::GetNumberOfTemporaries(), 0u);
  }
  // A DRR of another size than the detector: refused, no file.
  const std::string small =
    Refusal([&] { RTImageFile::Write(MakeDRR(Columns - 1, Rows), *MakeGeometry(0), path, RTImageFile::Identity{}); });
  EXPECT_NE(small.find("47x40 pixels but its geometry's detector 48x40"), std::string::npos) << small;
  EXPECT_FALSE(Exists(path));
  // An infinity (the DRR's largest value) cannot be stored either.
  auto infinite = MakeDRR();
  infinite->GetBufferPointer()[17] = std::numeric_limits<float>::infinity();
  const std::string notFinite =
    Refusal([&] { RTImageFile::Write(infinite, *MakeGeometry(0), path, RTImageFile::Identity{}); });
  EXPECT_NE(notFinite.find("the DRR holds values that are not finite"), std::string::npos) << notFinite;
  EXPECT_FALSE(Exists(path));
}

TEST(RTImageFile, ADRRHoldingANaNIsRefusedAndNoFileIsLeft)
{
  // Write() promises to refuse values that are not finite. Every comparison with a NaN is false, so a NaN inside
  // the image (neither the first pixel nor the last) is neither the minimum nor the maximum std::minmax_element
  // finds: a check of the range alone misses it, and the NaN would be stored as 0, the intercept.
  const std::string path = Fresh("nan.dcm");
  for (const std::size_t at : { std::size_t{ 0 }, std::size_t{ 17 }, std::size_t{ Columns * Rows - 1 } })
  {
    auto nan = MakeDRR();
    nan->GetBufferPointer()[at] = std::numeric_limits<float>::quiet_NaN();
    const std::string message =
      Refusal([&] { RTImageFile::Write(nan, *MakeGeometry(0), path, RTImageFile::Identity{}); });
    EXPECT_NE(message.find("the DRR holds values that are not finite"), std::string::npos)
      << "NaN at pixel " << at << ": " << (message.empty() ? "written" : message);
    EXPECT_FALSE(Exists(path)) << "NaN at pixel " << at;
    std::remove(path.c_str());
  }
}

TEST(RTImageFile, FilesThatAreNotRTImagesItReadsAreRefusedInOneLineNamingThem)
{
  const std::string missing = Fresh("missing.dcm");
  EXPECT_FALSE(RTImageFile::IsDICOM(missing));
  ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadGeometry(missing); }), missing, "no such DICOM file");
  const std::string text = Fresh("text.dcm");
  WriteBytes(text, std::vector<char>(300, 'x'));
  EXPECT_FALSE(RTImageFile::IsDICOM(text));
  ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadRadiograph(text); }), text, "not a DICOM file");

  // A Secondary Capture written by ITK's own DICOM writer: DICOM, but without the RT Image module.
  using UShortImage = itk::Image<unsigned short, 2>;
  auto                    sc = UShortImage::New();
  UShortImage::SizeType   size = { { Columns, Rows } };
  UShortImage::RegionType region(size);
  sc->SetRegions(region);
  sc->Allocate();
  sc->FillBuffer(100);
  const std::string secondary = Fresh("secondary.dcm");
  itk::WriteImage(sc, secondary);
  EXPECT_TRUE(RTImageFile::IsDICOM(secondary));
  ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadGeometry(secondary); }), secondary, "not an RT Image");

  // RT Images edited with GDCM: each tag the reading needs, or a value it does not handle.
  const auto        geometry = MakeGeometry(33.5);
  const std::string good = Fresh("good.dcm");
  RTImageFile::Write(MakeDRR(), *geometry, good, RTImageFile::Identity{});
  struct Case
  {
    std::string                          file, problem;
    std::function<void(gdcm::DataSet &)> edit;
  };
  const std::vector<Case> cases = {
    { "nosid.dcm", "RT Image SID", [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x3002, 0x0026)); } },
    { "nosad.dcm", "Radiation Machine SAD", [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x3002, 0x0022)); } },
    { "noiso.dcm",
      "no Isocenter Position (300a,012c)",
      [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x300A, 0x012C)); } },
    { "nopixels.dcm", "holds no image", [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x7fe0, 0x0010)); } },
    { "position.dcm",
      "Patient Position (0018,5100): 'HFX' is not a patient position",
      [](gdcm::DataSet & ds) { SetText(ds, 0x0018, 0x5100, gdcm::VR::CS, "HFX"); } },
    { "plane.dcm",
      "RT Image Plane",
      [](gdcm::DataSet & ds) { SetText(ds, 0x3002, 0x000C, gdcm::VR::CS, "NON_NORMAL"); } },
    { "frames.dcm", "multi-frame", [](gdcm::DataSet & ds) { SetText(ds, 0x0028, 0x0008, gdcm::VR::IS, "3"); } },
    { "couch.dcm",
      "Patient Support Angle",
      [](gdcm::DataSet & ds) { SetText(ds, 0x300A, 0x0122, gdcm::VR::DS, "1000"); } },
    { "pitch.dcm",
      "Table Top Pitch Angle (300a,0140) is not 0",
      [](gdcm::DataSet & ds) {
        const float       two = 2.0f;
        SetText(ds, 0x300A, 0x0140, gdcm::VR::FL, std::string(reinterpret_cast<const char *>(&two), sizeof(two)));
      } },
    { "receptor.dcm",
      "X-Ray Image Receptor Angle",
      [](gdcm::DataSet & ds) { SetText(ds, 0x3002, 0x000E, gdcm::VR::DS, "5"); } },
    { "word.dcm",
      "RT Image SID (3002,0026) holds 'far', not a DS value",
      [](gdcm::DataSet & ds) { SetText(ds, 0x3002, 0x0026, gdcm::VR::DS, "far"); } },
    { "inside.dcm", "impossible", [](gdcm::DataSet & ds) { SetText(ds, 0x3002, 0x0026, gdcm::VR::DS, "800"); } },
  };
  std::vector<std::string> made = { text, secondary, good };
  for (const auto & c : cases)
  {
    const std::string path = Fresh(c.file);
    made.push_back(path);
    EditDICOM(good, path, c.edit);
    ASSERT_TRUE(RTImageFile::IsDICOM(path)) << path;
    ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadGeometry(path); }), path, c.problem);
  }
  // Without an Isocenter Position the caller's isocenter serves: the geometry of the full file.
  const std::string noIso = OutputDir() + "/fileformats_noiso.dcm";
  const auto        iso = Isocenter();
  ExpectSameGeometry(*RTImageFile::ReadGeometry(noIso, &iso), *geometry, "the isocenter given");
  // X-Ray Image Receptor Translation moves the receptor in its plane: x along X_R = u, y along Y_R = -v.
  const std::string moved = Fresh("translated.dcm");
  made.push_back(moved);
  EditDICOM(good, moved, [](gdcm::DataSet & ds) { SetText(ds, 0x3002, 0x000D, gdcm::VR::DS, "2\\-3\\0"); });
  const auto translated = RTImageFile::ReadGeometry(moved);
  const auto expected = geometry->GetDetectorOrigin() + geometry->GetDetectorU() * 2.0 + geometry->GetDetectorV() * 3.0;
  EXPECT_LT(translated->GetDetectorOrigin().EuclideanDistanceTo(expected), GeometryTolerance);
  for (const auto & f : made)
  {
    std::remove(f.c_str());
  }
}

// DICOMFileCheck refuses a damaged file before GDCM parses it: GDCM's own assertion ended the process on a file cut
// in its data set, and a file cut in its Pixel Data read without an error.
TEST(RTImageFile, ACutFileIsRefusedInOneLineAndTheProcessGoesOn)
{
  // A file cut short (a copy interrupted, a full disk): in its File Meta Information, in its data set, in its
  // Pixel Data. Each read runs in a child process (a death test's), which must end normally with a refusal that
  // names the file: not be ended by an assertion of the DICOM parser, nor give an image whose missing pixels read
  // as the intercept.
  const std::string style = GTEST_FLAG_GET(death_test_style);
  GTEST_FLAG_SET(death_test_style, "threadsafe"); // the child starts afresh: ITK's threads are not forked
  const std::string good = Fresh("cut_source.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), good, RTImageFile::Identity{});
  struct stat st;
  ASSERT_EQ(::stat(good.c_str(), &st), 0);
  const auto        size = static_cast<std::size_t>(st.st_size);
  std::ifstream     in(good, std::ios::binary);
  std::vector<char> bytes(size);
  ASSERT_TRUE(in.read(bytes.data(), static_cast<std::streamsize>(size)));
  const std::string cut = Fresh("cut.dcm");
  for (const std::size_t length :
       { std::size_t{ 150 }, std::size_t{ 400 }, std::size_t{ 1000 }, size - 1000, size - 1 })
  {
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length)));
    ASSERT_TRUE(RTImageFile::IsDICOM(cut));
    EXPECT_EXIT(
      {
        const std::string message = Refusal([&] { RadiographReader::ReadView(cut, nullptr); });
        const bool        named = message.rfind(cut + ":", 0) == 0 && message.find('\n') == std::string::npos;
        std::fprintf(stderr, "%s\n", message.empty() ? "read without an error" : message.c_str());
        std::exit(named ? 0 : 1);
      },
      ::testing::ExitedWithCode(0),
      "")
      << "the RT Image cut to " << length << " of its " << size << " bytes";
  }
  GTEST_FLAG_SET(death_test_style, style);
  std::remove(cut.c_str());
  std::remove(good.c_str());
}

TEST(RTImageFile, CommonTypeIsTheUsersElseTheViewsOwnWhichMustAgree)
{
  RTImageFile::Radiograph lineIntegral, intensity;
  lineIntegral.type = "line-integral";
  intensity.type = "intensity";
  EXPECT_EQ(RTImageFile::CommonType({ lineIntegral, lineIntegral }, ""), "line-integral");
  EXPECT_EQ(RTImageFile::CommonType({ intensity }, ""), "intensity");
  EXPECT_EQ(RTImageFile::CommonType({ lineIntegral, intensity }, "intensity"), "intensity");
  const std::string message = Refusal([&] { RTImageFile::CommonType({ lineIntegral, lineIntegral, intensity }, ""); });
  EXPECT_NE(message.find("view 3 holds intensity values but an earlier view line-integral values"), std::string::npos)
    << message;
}

// ---------------------------------------------------------------------------------------------------------------
// DICOMFileCheck

namespace
{
using itk::DICOMFileCheck;

// A DICOM Part-10 file written byte by byte, so that it can be anything: the preamble, the File Meta Information
// (explicit VR little endian, its group length right) and the data set in the transfer syntax given.
class RawDICOM
{
public:
  explicit RawDICOM(bool explicitVR = true, std::string ts = "")
    : m_Explicit(explicitVR)
    , m_TS(ts.empty() ? (explicitVR ? "1.2.840.10008.1.2.1" : "1.2.840.10008.1.2") : ts)
  {}

  // An element; `vr` is written in explicit VR only; `length` overrides the value's length (0xFFFFFFFF: undefined).
  RawDICOM &
  Add(uint16_t group, uint16_t element, const std::string & vr, const std::string & value, int64_t length = -1)
  {
    Tag(m_Data, group, element);
    const uint32_t n = length >= 0 ? static_cast<uint32_t>(length) : static_cast<uint32_t>(value.size());
    if (m_Explicit)
    {
      m_Data += vr;
      if (IsLong(vr))
      {
        m_Data += std::string(2, '\0');
        U32(m_Data, n);
      }
      else
      {
        U16(m_Data, static_cast<uint16_t>(n));
      }
    }
    else
    {
      U32(m_Data, n);
    }
    m_Data += value;
    return *this;
  }
  // Raw bytes (items, delimiters) as they are.
  RawDICOM &
  Bytes(const std::string & bytes)
  {
    m_Data += bytes;
    return *this;
  }
  static std::string
  US(uint16_t v)
  {
    std::string s;
    U16(s, v);
    return s;
  }
  static std::string
  Item(uint32_t length = 0xFFFFFFFFu)
  {
    std::string s;
    Tag(s, 0xFFFE, 0xE000);
    U32(s, length);
    return s;
  }
  static std::string
  Delimiter(uint16_t element) // 0xE00D: item, 0xE0DD: sequence
  {
    std::string s;
    Tag(s, 0xFFFE, element);
    U32(s, 0);
    return s;
  }
  // A minimal image: Rows x Columns 16-bit unsigned MONOCHROME2, its pixels `pixelBytes` long (the right length
  // when negative), with the descriptive elements changed by `spp`, `photometric`, `frames`.
  static RawDICOM
  Image(bool explicitVR, uint16_t rows, uint16_t columns, int64_t pixelBytes = -1, uint16_t spp = 1,
        const std::string & photometric = "MONOCHROME2", const std::string & frames = "",
        const std::string & slope = "", const std::string & rowsVR = "US")
  {
    RawDICOM d(explicitVR);
    d.Add(0x0008, 0x0016, "UI", std::string("1.2.840.10008.5.1.4.1.1.7") + '\0'); // Secondary Capture
    d.Add(0x0028, 0x0002, "US", US(spp));
    d.Add(0x0028, 0x0004, "CS", photometric.size() % 2 ? photometric + ' ' : photometric);
    if (!frames.empty())
    {
      d.Add(0x0028, 0x0008, "IS", frames.size() % 2 ? frames + ' ' : frames);
    }
    if (rowsVR == "US")
    {
      d.Add(0x0028, 0x0010, "US", US(rows));
    }
    else
    {
      const std::string text = std::to_string(rows);
      d.Add(0x0028, 0x0010, rowsVR, text.size() % 2 ? text + ' ' : text);
    }
    d.Add(0x0028, 0x0011, "US", US(columns));
    d.Add(0x0028, 0x0100, "US", US(16));
    d.Add(0x0028, 0x0101, "US", US(16));
    d.Add(0x0028, 0x0102, "US", US(15));
    d.Add(0x0028, 0x0103, "US", US(0));
    if (!slope.empty())
    {
      d.Add(0x0028, 0x1052, "DS", "0 ");
      d.Add(0x0028, 0x1053, "DS", slope.size() % 2 ? slope + ' ' : slope);
    }
    const int64_t n =
      pixelBytes >= 0 ? pixelBytes : int64_t{ 2 } * rows * columns * spp * (frames.empty() ? 1 : std::stoi(frames));
    std::string pixels(static_cast<std::size_t>(n), '\0');
    for (std::size_t k = 0; k < pixels.size(); ++k)
    {
      pixels[k] = static_cast<char>(k * 7 % 251);
    }
    d.Add(0x7FE0, 0x0010, "OW", pixels);
    return d;
  }

  // `groupLength` false: without File Meta Information Group Length (as pydicom writes by default).
  std::vector<char>
  File(bool groupLength = true) const
  {
    std::string meta;
    Tag(meta, 0x0002, 0x0001);
    meta += "OB";
    meta += std::string(2, '\0');
    U32(meta, 2);
    meta += std::string("\0\1", 2);
    std::string ts = m_TS.size() % 2 ? m_TS + '\0' : m_TS;
    Tag(meta, 0x0002, 0x0010);
    meta += "UI";
    U16(meta, static_cast<uint16_t>(ts.size()));
    meta += ts;
    std::string out(128, '\0');
    out += "DICM";
    if (groupLength)
    {
      Tag(out, 0x0002, 0x0000);
      out += "UL";
      U16(out, 4);
      U32(out, static_cast<uint32_t>(meta.size()));
    }
    out += meta + m_Data;
    return std::vector<char>(out.begin(), out.end());
  }

  void
  Write(const std::string & path) const
  {
    WriteBytes(path, File());
  }

private:
  static bool
  IsLong(const std::string & vr)
  {
    return vr == "OB" || vr == "OW" || vr == "SQ" || vr == "UN" || vr == "UT" || vr == "OF" || vr == "OD";
  }
  static void
  U16(std::string & s, uint16_t v)
  {
    s += static_cast<char>(v & 0xFF);
    s += static_cast<char>(v >> 8);
  }
  static void
  U32(std::string & s, uint32_t v)
  {
    U16(s, static_cast<uint16_t>(v & 0xFFFF));
    U16(s, static_cast<uint16_t>(v >> 16));
  }
  static void
  Tag(std::string & s, uint16_t group, uint16_t element)
  {
    U16(s, group);
    U16(s, element);
  }

  bool        m_Explicit;
  std::string m_TS;
  std::string m_Data;
};

std::vector<char>
FileBytes(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// What Check() says of a file: empty when it passes.
std::string
CheckRefusal(const std::string & path)
{
  return Refusal([&] { DICOMFileCheck::Check(path); });
}
} // namespace

TEST(DICOMFileCheck, ARTImageOfTheModuleAndHandWrittenImagesAreDescribed)
{
  const std::string path = Fresh("check_good.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(33.5), path, RTImageFile::Identity{});
  const auto info = DICOMFileCheck::Check(path);
  EXPECT_EQ(info.transferSyntax, "1.2.840.10008.1.2.1");
  EXPECT_TRUE(info.explicitVR);
  EXPECT_EQ(info.sopClassUID, "1.2.840.10008.5.1.4.1.1.481.1");
  EXPECT_EQ(info.rows, Rows);
  EXPECT_EQ(info.columns, Columns);
  EXPECT_EQ(info.bitsAllocated, 16u);
  EXPECT_EQ(info.bitsStored, 16u);
  EXPECT_EQ(info.samplesPerPixel, 1u);
  EXPECT_EQ(info.frames, 1u);
  EXPECT_EQ(info.photometric, "MONOCHROME2");
  EXPECT_TRUE(info.hasPixelData);
  EXPECT_EQ(info.pixelDataLength, 2u * Rows * Columns);
  EXPECT_EQ(info.pixelDataOffset + info.pixelDataLength, info.fileSize); // Pixel Data is the last element
  const auto   itkImage = ReadWithITK(path);
  const auto & d = itkImage->GetMetaDataDictionary();
  EXPECT_EQ(info.rescaleSlope, std::stod(TagOf(d, "0028|1053")));
  EXPECT_EQ(info.rescaleIntercept, std::stod(TagOf(d, "0028|1052")));

  // Hand-written files in both syntaxes, with sequences of defined and undefined length, nested, in the data set.
  for (const bool explicitVR : { true, false })
  {
    RawDICOM          d2 = RawDICOM::Image(explicitVR, 3, 5);
    const std::string file = Fresh(explicitVR ? "check_explicit.dcm" : "check_implicit.dcm");
    d2.Write(file);
    const auto raw = DICOMFileCheck::Check(file);
    EXPECT_EQ(raw.explicitVR, explicitVR);
    EXPECT_EQ(raw.rows, 3u);
    EXPECT_EQ(raw.columns, 5u);
    EXPECT_EQ(raw.pixelDataLength, 30u);
    EXPECT_EQ(raw.rescaleSlope, 1.0);
    EXPECT_EQ(raw.rescaleIntercept, 0.0);
    WriteBytes(file, d2.File(false));
    EXPECT_EQ(DICOMFileCheck::Check(file).pixelDataLength, 30u) << "without a group length";
    std::remove(file.c_str());
  }
  RawDICOM    nested(true);
  std::string inner = RawDICOM::Item();
  nested.Add(0x0008, 0x1140, "SQ", "", 0xFFFFFFFF)
    .Bytes(RawDICOM::Item())
    .Add(0x0008, 0x1150, "UI", "1.2 ")
    .Add(0x0008, 0x1199, "SQ", "", 0xFFFFFFFF)
    .Bytes(RawDICOM::Item(10))
    .Add(0x0008, 0x1155, "UI", "12")
    .Bytes(RawDICOM::Delimiter(0xE0DD))
    .Bytes(RawDICOM::Delimiter(0xE00D))
    .Bytes(RawDICOM::Delimiter(0xE0DD));
  const std::string nestedFile = Fresh("check_nested.dcm");
  nested.Write(nestedFile);
  EXPECT_FALSE(DICOMFileCheck::Check(nestedFile, false).hasPixelData);
  ExpectRefusedNaming(CheckRefusal(nestedFile), nestedFile, "Pixel Data (7fe0,0010) is missing");
  std::remove(nestedFile.c_str());
  std::remove(path.c_str());
}

TEST(DICOMFileCheck, AFileCutAnywhereIsRefusedInOneLineNamingTheFile)
{
  const std::string good = Fresh("check_cut_source.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), good, RTImageFile::Identity{});
  const std::vector<char> bytes = FileBytes(good);
  ASSERT_GT(bytes.size(), 4000u);
  const std::string cut = Fresh("check_cut.dcm");
  // Every length from 0 to 1200 bytes (the preamble, the File Meta Information, the data set's headers and
  // values), then every 13th and the last three (the Pixel Data).
  std::size_t refused = 0, tried = 0;
  for (std::size_t length = 0; length < bytes.size(); length += (length < 1200 || length + 3 >= bytes.size()) ? 1 : 13)
  {
    ++tried;
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length)));
    const std::string message = CheckRefusal(cut);
    ASSERT_FALSE(message.empty()) << "cut to " << length << " of " << bytes.size() << " bytes: accepted";
    ASSERT_EQ(message.rfind(cut + ": ", 0), 0u) << message;
    ASSERT_EQ(message.find('\n'), std::string::npos) << message;
    ++refused;
  }
  EXPECT_EQ(refused, tried);
  EXPECT_GT(tried, 1400u);
  // The messages name what is cut.
  auto at = [&](std::size_t length) {
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length)));
    return CheckRefusal(cut);
  };
  ExpectRefusedNaming(at(100), cut, "not a DICOM Part-10 file");
  ExpectRefusedNaming(at(132), cut, "File Meta Information Group Length (0002,0000) is cut");
  ExpectRefusedNaming(at(200), cut, "File Meta Information Group Length (0002,0000) is");
  ExpectRefusedNaming(at(400), cut, "(cut?)");
  ExpectRefusedNaming(
    at(bytes.size() - 1000), cut, "Pixel Data (7fe0,0010) is 3840 bytes long but the file holds only");
  ExpectRefusedNaming(at(bytes.size() - 1), cut, "Pixel Data (7fe0,0010)");
  std::remove(cut.c_str());
  std::remove(good.c_str());
}

TEST(DICOMFileCheck, ImagesTheModuleCannotReadAsTheyClaimAreRefusedNamingTheElement)
{
  struct Case
  {
    std::string name, problem;
    RawDICOM    file;
  };
  RawDICOM fd(true);
  fd.Add(0x3002, 0x0022, "FD", std::string("\0\0\0\0\0\x40\x8f\x40", 8)); // 1000.0 as a binary double
  RawDICOM implicitFD(false);
  implicitFD.Add(0x3002, 0x0022, "", std::string("\0\0\0\0\0\x40\x8f\x40", 8));
  RawDICOM deep(true);
  for (int k = 0; k < 20; ++k)
  {
    deep.Add(0x0008, 0x1140, "SQ", "", 0xFFFFFFFF).Bytes(RawDICOM::Item());
  }
  RawDICOM open(true);
  open.Add(0x0008, 0x1140, "SQ", "", 0xFFFFFFFF).Bytes(RawDICOM::Item()).Add(0x0008, 0x1150, "UI", "12");
  RawDICOM unordered(true);
  unordered.Add(0x0028, 0x0010, "US", RawDICOM::US(2)).Add(0x0028, 0x0002, "US", RawDICOM::US(1));
  RawDICOM badVR(true);
  badVR.Add(0x0008, 0x0008, "zz", "AB");
  RawDICOM longInItem(true);
  longInItem.Add(0x0008, 0x1140, "SQ", "", 0xFFFFFFFF)
    .Bytes(RawDICOM::Item(12))
    .Add(0x0008, 0x1150, "UI", "12", 400)
    .Bytes(RawDICOM::Delimiter(0xE0DD));
  const std::vector<Case> cases = {
    { "short", "Pixel Data (7fe0,0010) holds 28 bytes, but Rows x Columns", RawDICOM::Image(true, 3, 5, 28) },
    { "long", "Pixel Data (7fe0,0010) holds 32 bytes", RawDICOM::Image(true, 3, 5, 32) },
    { "short_implicit", "Pixel Data (7fe0,0010) holds 20 bytes", RawDICOM::Image(false, 3, 5, 20) },
    { "rgb", "Samples per Pixel (0028,0002) is 3: a colour image", RawDICOM::Image(true, 3, 5, -1, 3, "RGB") },
    { "palette",
      "Photometric Interpretation (0028,0004) is 'PALETTE COLOR'",
      RawDICOM::Image(true, 3, 5, -1, 1, "PALETTE COLOR") },
    { "frames",
      "Number of Frames (0028,0008) is 2: a multi-frame image",
      RawDICOM::Image(true, 3, 5, -1, 1, "MONOCHROME2", "2") },
    { "rows_ds",
      "Rows (0028,0010) is stored as DS; the standard's VR is US",
      RawDICOM::Image(true, 64, 5, 640, 1, "MONOCHROME2", "", "", "DS") },
    { "rows_ds_implicit",
      "Pixel Data (7fe0,0010) holds 640 bytes, but Rows x Columns x Samples per Pixel x Bits "
      "Allocated / 8 = 13366 x 5",
      RawDICOM::Image(false, 64, 5, 640, 1, "MONOCHROME2", "", "", "DS") },
    { "slope_zero",
      "Rescale Slope (0028,1053) is '0'; a finite, non-zero slope is needed",
      RawDICOM::Image(true, 3, 5, -1, 1, "MONOCHROME2", "", "0") },
    { "slope_nan",
      "Rescale Slope (0028,1053) holds 'NaN",
      RawDICOM::Image(true, 3, 5, -1, 1, "MONOCHROME2", "", "NaN") },
    { "slope_inf",
      "Rescale Slope (0028,1053) holds 'inf",
      RawDICOM::Image(true, 3, 5, -1, 1, "MONOCHROME2", "", "inf") },
    { "slope_overflow",
      "Rescale Slope (0028,1053) is '1e999'",
      RawDICOM::Image(true, 3, 5, -1, 1, "MONOCHROME2", "", "1e999") },
    { "huge",
      "Pixel Data (7fe0,0010) holds 9000 bytes, but Rows x Columns x Samples per Pixel x Bits Allocated / 8 = "
      "16384 x 16384 x 1 x 2 = 536870912 bytes (cut?)",
      RawDICOM::Image(true, 16384, 16384, 9000) },
    { "sad_fd", "Radiation Machine SAD (3002,0022) is stored as FD; the standard's VR is DS", fd },
    { "sad_binary_implicit", "Radiation Machine SAD (3002,0022) holds '", implicitFD },
    { "compressed",
      "Transfer Syntax UID (0002,0010) is 1.2.840.10008.1.2.4.70, compressed",
      RawDICOM(true, "1.2.840.10008.1.2.4.70") },
    { "big_endian",
      "Transfer Syntax UID (0002,0010) is 1.2.840.10008.1.2.2, explicit VR big endian",
      RawDICOM(true, "1.2.840.10008.1.2.2") },
    { "deep", "nests sequences more than 16 deep", deep },
    { "open_sequence", "is not closed", open },
    { "unordered", "Samples per Pixel (0028,0002) follows (0028,0010): elements out of order", unordered },
    { "bad_vr", "Image Type (0008,0008) has the VR 'zz', which is not a DICOM VR", badVR },
    { "long_in_item", "Referenced SOP Class UID (0008,1150) is 400 bytes long but its item holds only 4", longInItem },
  };
  for (const auto & c : cases)
  {
    const std::string path = Fresh("check_" + c.name + ".dcm");
    c.file.Write(path);
    ExpectRefusedNaming(CheckRefusal(path), path, c.problem);
    std::remove(path.c_str());
  }
}

TEST(DICOMFileCheck, RTImagesDamagedInTheirPixelsAreRefusedWithoutAWordFromGDCM)
{
  const std::string good = Fresh("check_quiet_source.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), good, RTImageFile::Identity{});
  // One pixel row short: the Pixel Data length made 2 x Columns smaller (the element's length field and the file).
  std::vector<char> bytes = FileBytes(good);
  const auto        info = DICOMFileCheck::Check(good);
  const uint32_t    shorter = static_cast<uint32_t>(info.pixelDataLength - 2 * Columns);
  std::memcpy(bytes.data() + info.pixelDataOffset - 4, &shorter, 4);
  bytes.resize(bytes.size() - 2 * Columns);
  const std::string damaged = Fresh("check_quiet.dcm");
  WriteBytes(damaged, bytes);
  const bool warnings = gdcm::Trace::GetWarningFlag();
  ::testing::internal::CaptureStderr();
  const std::string view = Refusal([&] { RadiographReader::ReadView(damaged, nullptr); });
  const std::string geometry = Refusal([&] { RTImageFile::ReadGeometry(damaged); });
  const std::string radiograph = Refusal([&] { RadiographReader::Read(damaged); });
  const std::string printed = ::testing::internal::GetCapturedStderr();
  for (const auto & message : { view, geometry, radiograph })
  {
    ExpectRefusedNaming(message, damaged, "Pixel Data (7fe0,0010) holds 3744 bytes, but Rows x Columns");
  }
  EXPECT_EQ(printed, "");
  EXPECT_EQ(gdcm::Trace::GetWarningFlag(), warnings);
  // While a good one is read, GDCM and ITK are quiet, and both are as before afterwards.
  {
    const bool itkWarnings = itk::Object::GetGlobalWarningDisplay();
    {
      DICOMFileCheck::QuietGDCM quiet;
      EXPECT_FALSE(gdcm::Trace::GetWarningFlag());
      EXPECT_FALSE(gdcm::Trace::GetErrorFlag());
      EXPECT_FALSE(itk::Object::GetGlobalWarningDisplay());
    }
    EXPECT_EQ(gdcm::Trace::GetWarningFlag(), warnings);
    EXPECT_EQ(itk::Object::GetGlobalWarningDisplay(), itkWarnings);
  }
  std::remove(damaged.c_str());
  std::remove(good.c_str());
}

TEST(DICOMFileCheck, MONOCHROME1ReadsAsTheStandardSaysTheSameValuesAsMONOCHROME2)
{
  // PS3.3 C.7.6.3.1.2: MONOCHROME1 says how a display shows the values (larger values darker), not what they are;
  // the values are the Modality LUT's (stored x slope + intercept) in either interpretation. ITK's GDCMImageIO
  // inverts MONOCHROME1's stored values before the rescale, which the module does not follow.
  const std::string mono2 = Fresh("check_mono2.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), mono2, RTImageFile::Identity{});
  const std::string mono1 = Fresh("check_mono1.dcm");
  EditDICOM(mono2, mono1, [](gdcm::DataSet & ds) { SetText(ds, 0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME1"); });
  EXPECT_EQ(DICOMFileCheck::Check(mono1).photometric, "MONOCHROME1");
  const auto a = RTImageFile::ReadRadiograph(mono2);
  const auto b = RTImageFile::ReadRadiograph(mono1);
  const auto n = a.image->GetBufferedRegion().GetNumberOfPixels();
  ASSERT_EQ(b.image->GetBufferedRegion().GetNumberOfPixels(), n);
  EXPECT_TRUE(std::equal(a.image->GetBufferPointer(), a.image->GetBufferPointer() + n, b.image->GetBufferPointer()));
  EXPECT_EQ(a.type, b.type);
  ExpectSameGeometry(*a.geometry, *b.geometry, "MONOCHROME1");
  // The values are ITK's for MONOCHROME2 (the oracle), within float rounding; and ITK's MONOCHROME1 differs.
  const auto itk2 = ReadWithITK(mono2);
  const auto itk1 = ReadWithITK(mono1);
  double     worst2 = 0.0, worst1 = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    worst2 =
      std::max(worst2, std::abs(static_cast<double>(itk2->GetBufferPointer()[k]) - a.image->GetBufferPointer()[k]));
    worst1 =
      std::max(worst1, std::abs(static_cast<double>(itk1->GetBufferPointer()[k]) - b.image->GetBufferPointer()[k]));
  }
  EXPECT_LE(worst2, 1e-6);
  EXPECT_GT(worst1, 1.0) << "ITK no longer inverts MONOCHROME1: revisit the note in docs/CONVENTIONS.md";
  // A radiograph read without its geometry (RadiographReader::Read, `--mask`): the same values.
  const auto plain = RadiographReader::Read(mono1);
  EXPECT_TRUE(std::equal(plain->GetBufferPointer(), plain->GetBufferPointer() + n, a.image->GetBufferPointer()));
  std::remove(mono1.c_str());
  std::remove(mono2.c_str());
}

TEST(DICOMFileCheck, ADataSetWithoutThePart10HeaderIsRefusedBeforeGDCMReadsIt)
{
  // The data set alone (no preamble, no File Meta Information), as old ACR-NEMA files are: ITK's GDCMImageIO
  // reads it, and read it unchecked, with half its pixels missing too.
  const std::string good = Fresh("nopart10_source.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), good, RTImageFile::Identity{});
  const std::vector<char> bytes = FileBytes(good);
  uint32_t                groupLength = 0;
  std::memcpy(&groupLength, bytes.data() + 140, 4);
  const std::vector<char> dataSet(bytes.begin() + 144 + groupLength, bytes.end());
  const std::string       whole = Fresh("nopart10.dcm");
  const std::string       cut = Fresh("nopart10_cut.dcm");
  WriteBytes(whole, dataSet);
  WriteBytes(cut, std::vector<char>(dataSet.begin(), dataSet.end() - 2 * Columns * Rows / 2));
  EXPECT_FALSE(RTImageFile::IsDICOM(whole));
  for (const auto & path : { whole, cut })
  {
    ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(path); }), path, "not a DICOM Part-10 file");
    ExpectRefusedNaming(Refusal([&] { itk::CTVolumeReader::Read(path); }), path, "not a DICOM Part-10 file");
  }
  for (const auto & f : { good, whole, cut })
  {
    std::remove(f.c_str());
  }
}

TEST(RTImageFile, AMissingPixelIntensityRelationshipIsReportedAsMissing)
{
  // Written with its sign (-1) but without the relationship: once reported as "LIN with sign -1".
  const std::string good = Fresh("norelationship_source.dcm");
  RTImageFile::Write(MakeDRR(), *MakeGeometry(0), good, RTImageFile::Identity{});
  const std::string path = Fresh("norelationship.dcm");
  EditDICOM(good, path, [](gdcm::DataSet & ds) { ds.Remove(gdcm::Tag(0x0028, 0x1040)); });
  ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadRadiograph(path); }),
                      path,
                      "Pixel Intensity Relationship (0028,1040) is missing but its Sign (0028,1041) is -1");
  std::remove(path.c_str());
  std::remove(good.c_str());
}

TEST(DICOMFileCheck, ASeriesFolderWithACutSliceIsRefusedNamingTheSlice)
{
  // A series of three slices hand-written in implicit VR (as the test CT series is), read by CTVolumeReader; then
  // the middle slice cut in its Pixel Data, and a file that is not DICOM among them.
  const std::string folder = OutputDir() + "/fileformats_series";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (int k = 0; k < 3; ++k)
  {
    RawDICOM          slice(false);
    const std::string z = std::to_string(2 * k) + ".0";
    slice.Add(0x0008, 0x0016, "UI", std::string("1.2.840.10008.5.1.4.1.1.2") + '\0')
      .Add(0x0008, 0x0018, "UI", "1.2.3." + std::to_string(k + 10))
      .Add(0x0008, 0x0060, "CS", "CT")
      .Add(0x0020, 0x000D, "UI", "1.2.4" + std::string(1, '\0'))
      .Add(0x0020, 0x000E, "UI", "1.2.5" + std::string(1, '\0'))
      .Add(0x0020, 0x0013, "IS", std::to_string(k + 1) + " ")
      .Add(0x0020, 0x0032, "DS", "0\\0\\" + z + (z.size() % 2 ? "" : " "))
      .Add(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0 ")
      .Add(0x0028, 0x0002, "", RawDICOM::US(1))
      .Add(0x0028, 0x0004, "", "MONOCHROME2 ")
      .Add(0x0028, 0x0010, "", RawDICOM::US(4))
      .Add(0x0028, 0x0011, "", RawDICOM::US(6))
      .Add(0x0028, 0x0030, "", "1\\1 ")
      .Add(0x0028, 0x0100, "", RawDICOM::US(16))
      .Add(0x0028, 0x0101, "", RawDICOM::US(12))
      .Add(0x0028, 0x0102, "", RawDICOM::US(11))
      .Add(0x0028, 0x0103, "", RawDICOM::US(0))
      .Add(0x0028, 0x1052, "", "-1024 ")
      .Add(0x0028, 0x1053, "", "1 ")
      .Add(0x7FE0, 0x0010, "", std::string(48, '\x04'));
    slice.Write(folder + "/slice" + std::to_string(k) + ".dcm");
  }
  const auto ct = itk::CTVolumeReader::Read(folder);
  EXPECT_EQ(ct->GetLargestPossibleRegion().GetSize()[2], 3u);
  EXPECT_EQ(ct->GetBufferPointer()[0], 0x0404 - 1024.0f);
  const std::string middle = folder + "/slice1.dcm";
  std::vector<char> bytes = FileBytes(middle);
  bytes.resize(bytes.size() - 24); // half the slice's pixels
  WriteBytes(middle, bytes);
  // The CT reader names the folder, then the slice.
  const std::string cutSlice = Refusal([&] { itk::CTVolumeReader::Read(folder); });
  ExpectRefusedNaming(
    cutSlice, folder, middle + ": Pixel Data (7fe0,0010) is 48 bytes long but the file holds only 24");
  ExpectRefusedNaming(Refusal([&] { RTImageFile::ReadIdentity(folder); }), middle, "Pixel Data (7fe0,0010)");
  std::remove(middle.c_str());
  const std::string notes = folder + "/notes.txt";
  WriteBytes(notes, std::vector<char>(200, 'x'));
  ExpectRefusedNaming(Refusal([&] { itk::CTVolumeReader::Read(folder); }),
                      folder,
                      notes + ": not a DICOM Part-10 file (no \"DICM\" after the 128-byte preamble, PS3.10); the "
                              "module reads DICOM only as Part-10 files; a DICOM series folder must hold DICOM files "
                              "only");
  std::filesystem::remove_all(folder);
}

// ---------------------------------------------------------------------------------------------------------------
// MappedFile

TEST(MappedFile, TheMappingHoldsTheFilesBytes)
{
  const std::string       path = Fresh("bytes.bin");
  const std::vector<char> bytes = RandomBytes(3 * PageSize() + 123, 11); // a partial last page
  WriteBytes(path, bytes);
  const auto file = MappedFile::Open(path);
  ASSERT_TRUE(file);
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(file->GetSize(), static_cast<unsigned long long>(st.st_size));
  EXPECT_EQ(file->GetSize(), bytes.size());
  EXPECT_EQ(file->GetFileName(), path);
  EXPECT_EQ(std::memcmp(file->GetData(), bytes.data(), bytes.size()), 0);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(file->GetData()) % PageSize(), 0u);
  file->Prefetch(PageSize() + 7, 2 * PageSize()); // a hint only: the bytes stay as they are
  file->Prefetch(10 * PageSize(), PageSize());    // past the end: nothing to do
  EXPECT_EQ(std::memcmp(file->GetData(), bytes.data(), bytes.size()), 0);
  EXPECT_FALSE(file->IsDamaged());
  // Two mappings of one file share it, each with its own address.
  const auto again = MappedFile::Open(path);
  ASSERT_TRUE(again);
  EXPECT_NE(again->GetData(), file->GetData());
  EXPECT_EQ(std::memcmp(again->GetData(), file->GetData(), bytes.size()), 0);
  std::remove(path.c_str());
}

TEST(MappedFile, AMissingFileThrowsNamingItAndAnEmptyOneIsNotMapped)
{
  const std::string missing = Fresh("missing.bin");
  const std::string message = Refusal([&] { MappedFile::Open(missing); });
  ExpectRefusedNaming(message, missing, "cannot open the file");
  EXPECT_NE(message.find(std::strerror(ENOENT)), std::string::npos) << message;
  // Nothing to map: the caller's reader explains what is wrong.
  const std::string empty = Fresh("empty.bin");
  WriteBytes(empty, {});
  EXPECT_EQ(MappedFile::Open(empty), nullptr);
  // And the guard still maps a file after those.
  const std::string good = Fresh("after.bin");
  WriteBytes(good, RandomBytes(100, 3));
  EXPECT_TRUE(MappedFile::Open(good));
  std::remove(empty.c_str());
  std::remove(good.c_str());
}

// With a host's SIGBUS handler that asks the guard (the library installs none).
TEST(MappedFile, AFileCutWhileMappedReadsZerosAndIsDamaged)
{
  const HostBusGuard      host;
  const std::size_t       page = PageSize();
  const std::string       path = Fresh("cut.bin");
  const std::string       otherPath = Fresh("uncut.bin");
  const std::vector<char> bytes = RandomBytes(4 * page, 5);
  const std::vector<char> otherBytes = RandomBytes(2 * page, 6);
  WriteBytes(path, bytes);
  WriteBytes(otherPath, otherBytes);
  auto       file = MappedFile::Open(path);
  const auto other = MappedFile::Open(otherPath);
  ASSERT_TRUE(file);
  ASSERT_TRUE(other);
  const volatile char * data = file->GetData(); // volatile: every read below goes to the mapping
  EXPECT_EQ(data[3 * page + 5], bytes[3 * page + 5]);
  EXPECT_FALSE(file->IsDamaged());

  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(page)), 0); // another process cuts the file to one page
  EXPECT_EQ(data[3 * page + 5], 0) << "past the cut the mapping reads zeros";
  EXPECT_TRUE(file->IsDamaged());
  EXPECT_EQ(data[10], bytes[10]) << "the page before the cut is still the file's";
  // The damage is that mapping's alone.
  EXPECT_FALSE(other->IsDamaged());
  EXPECT_EQ(std::memcmp(other->GetData(), otherBytes.data(), otherBytes.size()), 0);

  // A mapping made after the damaged one is released is whole again.
  file.reset();
  WriteBytes(path, bytes);
  const auto whole = MappedFile::Open(path);
  ASSERT_TRUE(whole);
  EXPECT_FALSE(whole->IsDamaged());
  EXPECT_EQ(std::memcmp(whole->GetData(), bytes.data(), bytes.size()), 0);
  std::remove(path.c_str());
  std::remove(otherPath.c_str());
}

TEST(MappedFile, AFloatContainerViewsTheMappingAndKeepsItAlive)
{
  constexpr std::size_t  header = 16; // bytes before the samples, as in a slab file
  constexpr unsigned int nu = 40, nv = 25;
  std::vector<float>     samples(nu * nv);
  for (std::size_t k = 0; k < samples.size(); ++k)
  {
    samples[k] = static_cast<float>(0.5 * k - 3.0);
  }
  std::vector<char> bytes(header, 'h');
  bytes.resize(header + samples.size() * sizeof(float));
  std::memcpy(bytes.data() + header, samples.data(), samples.size() * sizeof(float));
  const std::string path = Fresh("floats.bin");
  WriteBytes(path, bytes);

  auto mapping = MappedFile::Open(path);
  ASSERT_TRUE(mapping);
  const std::weak_ptr<MappedFile> watch = mapping;
  auto                            container = MappedFile::FloatContainer::New();
  container->SetMapping(mapping, header, samples.size());
  EXPECT_EQ(reinterpret_cast<const char *>(container->GetBufferPointer()), mapping->GetData() + header)
    << "a view, not a copy";
  auto                image = DRRType::New();
  DRRType::SizeType   size = { { nu, nv } };
  DRRType::RegionType region(size);
  image->SetRegions(region);
  image->SetPixelContainer(container);
  mapping.reset();
  EXPECT_FALSE(watch.expired()) << "the container keeps the mapping";
  ASSERT_NE(container->GetMapping(), nullptr);
  EXPECT_EQ(container->GetMapping()->GetFileName(), path);
  EXPECT_EQ(container->Size(), samples.size());
  EXPECT_EQ(std::memcmp(container->GetBufferPointer(), samples.data(), samples.size() * sizeof(float)), 0);
  DRRType::IndexType index = { { 3, 7 } };
  EXPECT_EQ(image->GetPixel(index), samples[3 + 7 * nu]);
  image = nullptr;
  container = nullptr;
  EXPECT_TRUE(watch.expired()) << "the last view released, the mapping goes";
  std::remove(path.c_str());
}

TEST(MappedFile, AFloatContainerRefusesSamplesOutsideTheMapping)
{
  const std::string path = Fresh("floats_short.bin");
  WriteBytes(path, std::vector<char>(16 + 4000, 'x'));
  const auto mapping = MappedFile::Open(path);
  ASSERT_TRUE(mapping);
  auto container = MappedFile::FloatContainer::New();
  for (const auto & [offset, count] :
       std::vector<std::pair<unsigned long long, itk::SizeValueType>>{ { 16, 1001 }, { 2, 10 }, { 4020, 1 } })
  {
    const std::string message = Refusal([&, o = offset, n = count] { container->SetMapping(mapping, o, n); });
    EXPECT_NE(message.find("the samples do not lie in the mapped file"), std::string::npos)
      << "offset " << offset << ", " << count << " floats: " << message;
  }
  EXPECT_THROW(container->SetMapping(nullptr, 0, 1), itk::ExceptionObject);
  EXPECT_EQ(container->GetMapping(), nullptr);
  container->SetMapping(mapping, 16, 1000); // up to the last byte
  EXPECT_EQ(container->GetMapping(), mapping.get());
  EXPECT_EQ(container->Size(), 1000u);
  std::remove(path.c_str());
}

// ---------------------------------------------------------------------------------------------------------------
// RadiographReader

TEST(RadiographReader, AMetaImageWithAJSONGeometryGivesTheImageAndTheGeometry)
{
  const auto        drr = MakeDRR();
  const std::string image = Fresh("view.mha");
  const std::string json = Fresh("view.json");
  itk::WriteImage(drr, image); // ITK's MetaImage writer
  const auto geometry = MakeGeometry(33.5);
  geometry->WriteJSON(json);
  const auto given = ProjectionGeometry::Read(json);
  ExpectSameGeometry(*given, *geometry, "the JSON geometry");

  const auto view = RadiographReader::ReadView(image, given);
  EXPECT_EQ(view.geometry.GetPointer(), given.GetPointer());
  EXPECT_TRUE(view.type.empty()) << "a MetaImage says nothing of its values";
  const auto n = drr->GetBufferedRegion().GetNumberOfPixels();
  ASSERT_EQ(view.image->GetBufferedRegion(), drr->GetBufferedRegion());
  EXPECT_EQ(std::memcmp(view.image->GetBufferPointer(), drr->GetBufferPointer(), n * sizeof(float)), 0);
  const auto read = RadiographReader::Read(image);
  EXPECT_EQ(std::memcmp(read->GetBufferPointer(), drr->GetBufferPointer(), n * sizeof(float)), 0);
  // Without a geometry a MetaImage cannot be placed.
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadView(image, nullptr); }),
                      image,
                      "not a DICOM RT Image, so it needs its projection geometry");
  // A 3-D image of one slice is a radiograph too.
  auto                 flat = VolumeType::New();
  VolumeType::SizeType flatSize = { { Columns, Rows, 1 } };
  flat->SetRegions(VolumeType::RegionType(flatSize));
  flat->Allocate();
  std::memcpy(flat->GetBufferPointer(), drr->GetBufferPointer(), n * sizeof(float));
  const std::string flatPath = Fresh("flat.mha");
  itk::WriteImage(flat, flatPath);
  const auto flatRead = RadiographReader::Read(flatPath);
  EXPECT_EQ(flatRead->GetLargestPossibleRegion().GetSize(), drr->GetLargestPossibleRegion().GetSize());
  EXPECT_EQ(std::memcmp(flatRead->GetBufferPointer(), drr->GetBufferPointer(), n * sizeof(float)), 0);
  for (const auto & f : { image, json, flatPath })
  {
    std::remove(f.c_str());
  }
}

TEST(RadiographReader, AnRTImageNeedsNoGeometryOtherDICOMDoes)
{
  const auto        geometry = MakeGeometry(90);
  const auto        drr = MakeDRR();
  const std::string rt = Fresh("view.dcm");
  itk::AtomicFileWriter::WriteDRR(drr, rt, *geometry, ""); // as `lfdrr drr -o view.dcm` writes it
  const auto view = RadiographReader::ReadView(rt, nullptr);
  EXPECT_EQ(view.type, "line-integral");
  ExpectSameGeometry(*view.geometry, *geometry, "the RT Image's own geometry");
  const auto    n = drr->GetBufferedRegion().GetNumberOfPixels();
  const float * v = drr->GetBufferPointer();
  const double  slope = (*std::max_element(v, v + n) - *std::min_element(v, v + n)) / 65535.0;
  double        worst = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    worst = std::max(worst, std::abs(static_cast<double>(view.image->GetBufferPointer()[k]) - v[k]));
  }
  EXPECT_LE(worst, 0.5 * slope * (1 + 1e-9) + 4.8e-7);
  // A given geometry overrides the tags, and must fit the image.
  const auto other = MakeGeometry(0);
  EXPECT_EQ(RadiographReader::ReadView(rt, other).geometry.GetPointer(), other.GetPointer());
  ProjectionGeometry::SpacingType spacing;
  spacing[0] = spacing[1] = 3.0;
  const auto wrongSize = ProjectionGeometry::FromConventional(SAD, SID, 90, Isocenter(), { { 32, 24 } }, spacing);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadView(rt, wrongSize); }),
                      rt,
                      "the radiograph is 48x40 pixels but the geometry's detector is 32x24");

  // A DICOM image without the RT Image module (ITK's Secondary Capture): read on the given geometry, its values
  // as they are; without one, one line asks for it.
  using UShortImage = itk::Image<unsigned short, 2>;
  auto                    sc = UShortImage::New();
  UShortImage::SizeType   size = { { Columns, Rows } };
  UShortImage::RegionType region(size);
  sc->SetRegions(region);
  sc->Allocate();
  for (std::size_t k = 0; k < n; ++k)
  {
    sc->GetBufferPointer()[k] = static_cast<unsigned short>(100 + 7 * k);
  }
  const std::string secondary = Fresh("secondary_view.dcm");
  itk::WriteImage(sc, secondary);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadView(secondary, nullptr); }), secondary, "give --geometry");
  const auto scView = RadiographReader::ReadView(secondary, geometry);
  EXPECT_EQ(scView.type, "intensity");
  EXPECT_EQ(scView.geometry.GetPointer(), geometry.GetPointer());
  for (std::size_t k = 0; k < n; ++k)
  {
    ASSERT_EQ(scView.image->GetBufferPointer()[k], static_cast<float>(100 + 7 * k)) << k;
  }
  std::remove(rt.c_str());
  std::remove(secondary.c_str());
}

TEST(RadiographReader, BadRadiographsAreRefusedInOneLineNamingTheFile)
{
  const auto drr = MakeDRR();
  const auto n = drr->GetBufferedRegion().GetNumberOfPixels();
  // Missing, and a folder.
  const std::string missing = Fresh("missing.mha");
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(missing); }), missing, "no such radiograph");
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(OutputDir()); }), OutputDir(), "no such radiograph");
  // Empty, and not an image.
  const std::string empty = Fresh("empty.mha");
  WriteBytes(empty, {});
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(empty); }), empty, "empty");
  const std::string text = Fresh("text.mha");
  WriteBytes(text, std::vector<char>(64, 'x'));
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(text); }), text, "not an image");
  // A 3-D image of three slices.
  auto                 volume = VolumeType::New();
  VolumeType::SizeType volumeSize = { { Columns, Rows, 3 } };
  volume->SetRegions(VolumeType::RegionType(volumeSize));
  volume->Allocate();
  volume->FillBuffer(1.0f);
  const std::string threeD = Fresh("volume.mha");
  itk::WriteImage(volume, threeD);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(threeD); }), threeD, "must be 2-D, this image is 3-D");
  // A NaN, and an infinity.
  for (const float bad : { std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity() })
  {
    auto copy = MakeDRR();
    copy->GetBufferPointer()[n / 2] = bad;
    const std::string path = Fresh("nan.mha");
    itk::WriteImage(copy, path);
    ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(path); }), path, "NaN or infinite pixels");
    std::remove(path.c_str());
  }
  // A MetaImage whose voxels were cut short (ITK's reader would only warn).
  const std::string truncated = Fresh("truncated.mha");
  itk::WriteImage(drr, truncated);
  struct stat st;
  ASSERT_EQ(::stat(truncated.c_str(), &st), 0);
  ASSERT_EQ(::truncate(truncated.c_str(), st.st_size - 100), 0);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::Read(truncated); }), truncated, "truncated");
  // An image of another size than the geometry's detector.
  const std::string small = Fresh("small.mha");
  itk::WriteImage(MakeDRR(32, 24), small);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadView(small, MakeGeometry(0)); }),
                      small,
                      "the radiograph is 32x24 pixels but the geometry's detector is 48x40");
  EXPECT_THROW(RadiographReader::CheckForGeometry(MakeDRR(32, 24), *MakeGeometry(0), "x"), itk::ExceptionObject);
  EXPECT_NO_THROW(RadiographReader::CheckForGeometry(drr, *MakeGeometry(0), "x"));
  for (const auto & f : { empty, text, threeD, truncated, small })
  {
    std::remove(f.c_str());
  }
}

TEST(RadiographReader, AMaskIsItsNonZeroPixelsAndAnEmptyOneIsRefused)
{
  auto mask = MakeDRR(6, 4);
  std::fill(mask->GetBufferPointer(), mask->GetBufferPointer() + 24, 0.0f);
  mask->GetBufferPointer()[1] = 0.25f; // fractional
  mask->GetBufferPointer()[9] = -3.0f; // negative
  mask->GetBufferPointer()[23] = 255.0f;
  const std::string path = Fresh("mask.mha");
  itk::WriteImage(mask, path);
  const auto read = RadiographReader::ReadMask(path);
  ASSERT_EQ(read->GetBufferedRegion().GetNumberOfPixels(), 24u);
  for (unsigned int k = 0; k < 24; ++k)
  {
    EXPECT_EQ(read->GetBufferPointer()[k], (k == 1 || k == 9 || k == 23) ? 1 : 0) << k;
  }
  std::fill(mask->GetBufferPointer(), mask->GetBufferPointer() + 24, 0.0f);
  const std::string zero = Fresh("mask_zero.mha");
  itk::WriteImage(mask, zero);
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadMask(zero); }), zero, "the mask is empty");
  const std::string missing = Fresh("mask_missing.mha");
  ExpectRefusedNaming(Refusal([&] { RadiographReader::ReadMask(missing); }), missing, "no such mask");
  std::remove(path.c_str());
  std::remove(zero.c_str());
}

namespace
{
// An RT Structure Set written with GDCM: `rois` gives each structure's number, name, frame and contours (x\y\z
// triplets as text, one string a contour).
struct TestROI
{
  int                      number;
  std::string              name, frame;
  std::vector<std::string> contours;
};

void
WriteStructureSet(const std::string & path, const std::vector<TestROI> & rois,
                  const std::string & sopClass = itk::RTStructureSetFile::SOPClassUID())
{
  auto sequence = [](gdcm::DataSet & ds, uint16_t group, uint16_t element, const std::vector<gdcm::DataSet> & items) {
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems();
    sq->SetLengthToUndefined();
    for (const auto & nested : items)
    {
      gdcm::Item item;
      item.SetVLToUndefined();
      item.SetNestedDataSet(nested);
      sq->AddItem(item);
    }
    gdcm::DataElement e(gdcm::Tag(group, element));
    e.SetVR(gdcm::VR::SQ);
    e.SetValue(*sq);
    e.SetVLToUndefined();
    ds.Replace(e);
  };
  gdcm::Writer writer;
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet & ds = writer.GetFile().GetDataSet();
  SetText(ds, 0x0008, 0x0016, gdcm::VR::UI, sopClass);
  SetText(ds, 0x0008, 0x0018, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.77.1");
  SetText(ds, 0x0008, 0x0060, gdcm::VR::CS, "RTSTRUCT");
  SetText(ds, 0x3006, 0x0002, gdcm::VR::SH, "TEST");
  std::vector<gdcm::DataSet> roiItems, contourItems;
  for (const auto & roi : rois)
  {
    gdcm::DataSet item;
    SetText(item, 0x3006, 0x0022, gdcm::VR::IS, std::to_string(roi.number));
    SetText(item, 0x3006, 0x0024, gdcm::VR::UI, roi.frame);
    SetText(item, 0x3006, 0x0026, gdcm::VR::LO, roi.name);
    roiItems.push_back(item);
    if (roi.contours.empty())
    {
      continue;
    }
    std::vector<gdcm::DataSet> contours;
    for (const auto & data : roi.contours)
    {
      gdcm::DataSet contour;
      SetText(contour, 0x3006, 0x0042, gdcm::VR::CS, "CLOSED_PLANAR");
      SetText(contour, 0x3006, 0x0050, gdcm::VR::DS, data);
      contours.push_back(contour);
    }
    gdcm::DataSet roiContour;
    sequence(roiContour, 0x3006, 0x0040, contours);
    SetText(roiContour, 0x3006, 0x0084, gdcm::VR::IS, std::to_string(roi.number));
    contourItems.push_back(roiContour);
  }
  sequence(ds, 0x3006, 0x0020, roiItems);
  if (!contourItems.empty())
  {
    sequence(ds, 0x3006, 0x0039, contourItems);
  }
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}
} // namespace

TEST(RTStructureSetFile, TheBoxIsTheContoursBoundsWithTheMarginAndTheNamesComeInTheFilesOrder)
{
  const std::string path = Fresh("structures.dcm");
  // The spine's two contours: x in [-20, 15.5], y in [40, 75.25], z in {-30, 12.5} (exact in binary and in DS).
  WriteStructureSet(path,
                    { { 1, "BODY", "1.2.3.4", { "-200\\-150\\0\\200\\-150\\0\\0\\150\\0" } },
                      { 7,
                        "SPINE",
                        "1.2.3.4",
                        { "-20\\40\\-30\\15.5\\40\\-30\\0\\75.25\\-30", "-5\\45\\12.5\\5\\50\\12.5\\0\\60\\12.5" } },
                      { 9, "EMPTY", "1.2.3.4", {} } });
  const auto contents = RTStructureSetFile::Read(path);
  ASSERT_EQ(contents.rois.size(), 3u);
  EXPECT_EQ(contents.rois[1].number, 7);
  EXPECT_EQ(contents.rois[1].name, "SPINE");
  EXPECT_EQ(contents.rois[1].frameOfReferenceUID, "1.2.3.4");
  EXPECT_EQ(contents.label, "TEST");
  const auto contours = RTStructureSetFile::ReadContours(path, "SPINE");
  ASSERT_EQ(contours.size(), 2u);
  EXPECT_EQ(contours[0].points.size(), 3u);
  EXPECT_EQ(contours[0].geometricType, "CLOSED_PLANAR");
  EXPECT_EQ(contours[1].points[2][1], 60.0);
  for (const double margin : { 0.0, 10.0, 2.5 })
  {
    const auto box = RTStructureSetFile::ReadBox(path, "SPINE", margin, "1.2.3.4");
    EXPECT_EQ(box.lower[0], -20.0 - margin);
    EXPECT_EQ(box.upper[0], 15.5 + margin);
    EXPECT_EQ(box.lower[1], 40.0 - margin);
    EXPECT_EQ(box.upper[1], 75.25 + margin);
    EXPECT_EQ(box.lower[2], -30.0 - margin);
    EXPECT_EQ(box.upper[2], 12.5 + margin);
  }
  // A CT that names no frame (an MHA) says nothing against the structure's.
  EXPECT_EQ(RTStructureSetFile::ReadBox(path, "SPINE", 0.0, "").upper[2], 12.5);

  ExpectRefusedNaming(
    Refusal([&] { RTStructureSetFile::ReadBox(path, "LIVER", 10.0); }),
    path,
    "no structure named 'LIVER' in the Structure Set ROI Sequence (3006,0020); it has 'BODY', 'SPINE', 'EMPTY'");
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::ReadBox(path, "EMPTY", 10.0); }),
                      path,
                      "structure 'EMPTY' (ROI Number 9) has no item in the ROI Contour Sequence (3006,0039)");
  ExpectRefusedNaming(
    Refusal([&] { RTStructureSetFile::ReadBox(path, "SPINE", 10.0, "1.2.3.5"); }),
    path,
    "is of Frame of Reference '1.2.3.4' (Referenced Frame of Reference UID (3006,0024)), not the CT's '1.2.3.5'");
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::ReadBox(path, "SPINE", -1.0); }), path, "not a margin");
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::ReadBox(path, "SPINE", std::nan("")); }), path, "not a margin");
  ExpectRefusedNaming(
    Refusal([&] { RTStructureSetFile::ReadBox(path, "SPINE", std::numeric_limits<double>::infinity()); }),
    path,
    "not a margin");
  std::remove(path.c_str());
}

TEST(RTStructureSetFile, FilesThatAreNotStructureSetsOrHoldBadContoursAreRefusedInOneLine)
{
  const std::string reg = Fresh("structures_reg.dcm");
  WriteStructureSet(reg, { { 1, "SPINE", "1.2.3.4", { "0\\0\\0" } } }, "1.2.840.10008.5.1.4.1.1.66.1");
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::Read(reg); }),
                      reg,
                      "SOP Class UID (0008,0016) is '1.2.840.10008.5.1.4.1.1.66.1', not RT Structure Set Storage");
  const std::string pairs = Fresh("structures_pairs.dcm");
  WriteStructureSet(pairs, { { 1, "SPINE", "1.2.3.4", { "0\\0\\0\\1\\1" } } });
  ExpectRefusedNaming(
    Refusal([&] { RTStructureSetFile::ReadContours(pairs, "SPINE"); }),
    pairs,
    "Contour Data (3006,0050) of item 1 of its Contour Sequence (3006,0040) holds 5 numbers, not x\\y\\z triplets");
  const std::string text = Fresh("structures_text.dcm");
  WriteStructureSet(text, { { 1, "SPINE", "1.2.3.4", { "0\\0\\0", "1\\nan\\1" } } });
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::ReadContours(text, "SPINE"); }),
                      text,
                      "of item 2 of its Contour Sequence (3006,0040) holds 'nan' (value 2), not a number");
  const std::string missing = Fresh("structures_missing.dcm");
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::Read(missing); }), missing, "no such DICOM file");
  const std::string bytes = Fresh("structures_bytes.dcm");
  WriteBytes(bytes, std::vector<char>(300, 'x'));
  ExpectRefusedNaming(Refusal([&] { RTStructureSetFile::Read(bytes); }), bytes, "not a DICOM file");
  EXPECT_EQ(RTStructureSetFile::SplitFileAndName("a:b/c.dcm:SPINE", "--structure").second, "SPINE");
  EXPECT_EQ(RTStructureSetFile::SplitFileAndName("a:b/c.dcm:SPINE", "--structure").first, "a:b/c.dcm");
  EXPECT_NE(Refusal([] {
              RTStructureSetFile::SplitFileAndName("c.dcm", "--structure");
            }).find("--structure: 'c.dcm' is not FILE:NAME"),
            std::string::npos);
  EXPECT_NE(Refusal([] { RTStructureSetFile::SplitFileAndName("c.dcm:", "--structure"); }).find("--structure"),
            std::string::npos);
  for (const auto & f : { reg, pairs, text, bytes })
  {
    std::remove(f.c_str());
  }
}

TEST(RTStructureSetFile, AStructureSetCutAnywhereIsRefusedInOneLineNamingTheFile)
{
  // Every length from 0 to the whole file but one, in steps of 3 and at each of the last 16: one line beginning
  // with the path (DICOMFileCheck or the reader), never GDCM's assertion.
  const std::string whole = Fresh("structures_whole.dcm");
  WriteStructureSet(whole, { { 1, "SPINE", "1.2.3.4", { "-20\\40\\-30\\15.5\\40\\-30", "0\\0\\12.5" } } });
  const auto bytes = FileBytes(whole);
  ASSERT_GT(bytes.size(), 300u);
  EXPECT_EQ(RTStructureSetFile::ReadBox(whole, "SPINE", 0.0).upper[2], 12.5);
  const std::string cut = Fresh("structures_cut.dcm");
  unsigned int      refused = 0;
  for (std::size_t n = 0; n + 1 < bytes.size(); n += (n + 16 < bytes.size() ? 3 : 1))
  {
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)));
    const std::string message = Refusal([&] { RTStructureSetFile::ReadBox(cut, "SPINE", 0.0); });
    ASSERT_FALSE(message.empty()) << n << " of " << bytes.size() << " bytes read";
    EXPECT_EQ(message.rfind(cut + ":", 0), 0u) << n << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << n << ": " << message;
    ++refused;
  }
  EXPECT_GT(refused, 100u);
  std::remove(whole.c_str());
  std::remove(cut.c_str());
}
