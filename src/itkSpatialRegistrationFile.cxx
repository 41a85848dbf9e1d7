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
#include "itkSpatialRegistrationFile.h"
#include "itkDICOMElements.h"
#include "itkAtomicFileWriter.h"
#include "itkDICOMFileCheck.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"

#include "itksys/SystemTools.hxx"

#include "gdcmDicts.h"
#include "gdcmGlobal.h"
#include "gdcmItem.h"
#include "gdcmReader.h"
#include "gdcmScanner.h"
#include "gdcmSequenceOfItems.h"
#include "gdcmUIDGenerator.h"
#include "gdcmWriter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <random>

namespace itk
{
namespace
{
constexpr unsigned int LongStringLength = 64; // LO and UI: at most 64 characters (PS3.5 6.2)
const auto &           Decimal = DICOMElements::Decimal;
const auto &           Now = DICOMElements::Now;
const auto &           Put = DICOMElements::Put;
const auto &           PutSequence = DICOMElements::PutSequence;
const auto &           Text = DICOMElements::Text;
const auto &           Items = DICOMElements::Items;

// A UID derived from a random (version 4) UUID, PS3.5 B.2: "2.25." and the UUID as a decimal integer, at most 44
// characters, so that a Content Description can name it.
std::string
NewShortUID()
{
  std::random_device device;
  __extension__ using Unsigned128 = unsigned __int128;
  Unsigned128 v = 0;
  for (int k = 0; k < 4; ++k)
  {
    v = (v << 32) | static_cast<std::uint32_t>(device());
  }
  v = (v & ~(Unsigned128{ 0xF } << 76)) | (Unsigned128{ 0x4 } << 76); // version 4
  v = (v & ~(Unsigned128{ 0x3 } << 62)) | (Unsigned128{ 0x2 } << 62); // variant 10
  std::string digits;
  do
  {
    digits.insert(digits.begin(), static_cast<char>('0' + static_cast<int>(v % 10)));
    v /= 10;
  } while (v != 0);
  return "2.25." + digits;
}

// A code of the Registration Method context group (CID 7100).
gdcm::DataSet
Code(const char * value, const char * meaning)
{
  gdcm::DataSet code;
  Put(code, gdcm::Tag(0x0008, 0x0100), value);
  Put(code, gdcm::Tag(0x0008, 0x0102), "DCM");
  Put(code, gdcm::Tag(0x0008, 0x0104), meaning);
  return code;
}

// One Registration Sequence item: a frame, its images and its RIGID matrix into the REG's frame.
gdcm::DataSet
RegistrationItem(const std::string & frame, const std::vector<SpatialRegistrationFile::Instance> & images,
                 const SpatialRegistrationFile::MatrixType & m, const gdcm::DataSet & code, const std::string & comment)
{
  std::string values;
  for (unsigned int r = 0; r < 4; ++r)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      values += (values.empty() ? "" : "\\") + Decimal(m[r][c]); // row by row (PS3.3 C.20.2.1.1)
    }
  }
  gdcm::DataSet matrix;
  Put(matrix, gdcm::Tag(0x3006, 0x00C6), values);
  Put(matrix, gdcm::Tag(0x0070, 0x030C), "RIGID");
  gdcm::DataSet registration;
  Put(registration, gdcm::Tag(0x3006, 0x00C8), comment);
  PutSequence(registration, gdcm::Tag(0x0070, 0x030D), { code });
  PutSequence(registration, gdcm::Tag(0x0070, 0x030A), { matrix });
  gdcm::DataSet item;
  Put(item, gdcm::Tag(0x0020, 0x0052), frame);
  if (!images.empty())
  {
    std::vector<gdcm::DataSet> references;
    for (const auto & image : images)
    {
      gdcm::DataSet reference;
      Put(reference, gdcm::Tag(0x0008, 0x1150), image.sopClassUID);
      Put(reference, gdcm::Tag(0x0008, 0x1155), image.sopInstanceUID);
      references.push_back(reference);
    }
    PutSequence(item, gdcm::Tag(0x0008, 0x1140), references);
  }
  PutSequence(item, gdcm::Tag(0x0070, 0x0309), { registration });
  return item;
}

// The Common Instance Reference module (PS3.3 C.12.2): the instances of the REG's study by series, those of other
// studies by study and series.
void
PutReferences(gdcm::DataSet & ds, const std::string & study, const std::vector<SpatialRegistrationFile::Instance> & all)
{
  using Series = std::map<std::string, std::vector<const SpatialRegistrationFile::Instance *>>;
  std::map<std::string, Series> studies;
  for (const auto & instance : all)
  {
    if (!instance.sopInstanceUID.empty() && !instance.seriesInstanceUID.empty())
    {
      studies[instance.studyInstanceUID.empty() ? study : instance.studyInstanceUID][instance.seriesInstanceUID]
        .push_back(&instance);
    }
  }
  auto seriesItems = [](const Series & series) {
    std::vector<gdcm::DataSet> items;
    for (const auto & s : series)
    {
      std::vector<gdcm::DataSet> instances;
      for (const auto * instance : s.second)
      {
        gdcm::DataSet reference;
        Put(reference, gdcm::Tag(0x0008, 0x1150), instance->sopClassUID);
        Put(reference, gdcm::Tag(0x0008, 0x1155), instance->sopInstanceUID);
        instances.push_back(reference);
      }
      gdcm::DataSet item;
      Put(item, gdcm::Tag(0x0020, 0x000E), s.first);
      PutSequence(item, gdcm::Tag(0x0008, 0x114A), instances);
      items.push_back(item);
    }
    return items;
  };
  std::vector<gdcm::DataSet> others;
  for (const auto & s : studies)
  {
    if (s.first == study)
    {
      PutSequence(ds, gdcm::Tag(0x0008, 0x1115), seriesItems(s.second));
      continue;
    }
    gdcm::DataSet item;
    Put(item, gdcm::Tag(0x0020, 0x000D), s.first);
    PutSequence(item, gdcm::Tag(0x0008, 0x1115), seriesItems(s.second));
    others.push_back(item);
  }
  if (!others.empty())
  {
    PutSequence(ds, gdcm::Tag(0x0008, 0x1200), others);
  }
}

SpatialRegistrationFile::MatrixType
ReadMatrix(const gdcm::DataSet & ds, const std::string & where)
{
  const std::string   text = Text(ds, gdcm::Tag(0x3006, 0x00C6));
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
      lfdrrExceptionMacro(where << ": Frame of Reference Transformation Matrix (3006,00c6) holds '" << item
                                << "', not a number");
    }
    values.push_back(v);
    start = end + 1;
  }
  if (values.empty())
  {
    lfdrrExceptionMacro(where << ": Frame of Reference Transformation Matrix (3006,00c6) is missing");
  }
  if (values.size() != 16)
  {
    lfdrrExceptionMacro(where << ": Frame of Reference Transformation Matrix (3006,00c6) holds " << values.size()
                              << " values, not 16");
  }
  SpatialRegistrationFile::MatrixType m;
  for (unsigned int k = 0; k < 16; ++k)
  {
    m[k / 4][k % 4] = values[k];
  }
  return m;
}

std::string
Trimmed(const char * value)
{
  std::string s = value ? value : "";
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  return s;
}
} // namespace

const SpatialRegistrationFile::Registration &
SpatialRegistrationFile::Contents::Moving() const
{
  const Registration * found = nullptr;
  std::size_t          count = 0;
  for (const auto & r : registrations)
  {
    if (r.frameOfReferenceUID != frameOfReferenceUID)
    {
      found = &r;
      ++count;
    }
  }
  if (count != 1)
  {
    lfdrrExceptionMacro(path << ": Registration Sequence (0070,0308) holds " << count
                             << " items of another Frame of Reference than the REG's own (" << frameOfReferenceUID
                             << "), not the one item of the radiographs' frame");
  }
  return *found;
}

SpatialRegistrationFile::PoseType
SpatialRegistrationFile::Contents::Pose(const PointType & isocenter) const
{
  return PoseOfMatrix(Moving().matrix, isocenter, path + ": Frame of Reference Transformation Matrix (3006,00c6)");
}

void
SpatialRegistrationFile::Contents::VerifyRegisteredFrame(const std::string & frame, const std::string & frameName) const
{
  if (!frame.empty() && frame != frameOfReferenceUID)
  {
    lfdrrExceptionMacro(path << ": the REG registers to the Frame of Reference (0020,0052) " << frameOfReferenceUID
                             << ", not " << frameName << "'s " << frame);
  }
}

SpatialRegistrationFile::MatrixType
SpatialRegistrationFile::MatrixOfPose(const PoseType & pose, const PointType & isocenter)
{
  auto geometry = ProjectionGeometry::New();
  geometry->SetIsocenter(isocenter);
  const auto   motion = geometry->MakePoseTransform(pose); // G(v): p -> A p + b
  const auto & a = motion->GetMatrix();
  const auto & b = motion->GetOffset();
  MatrixType   m;
  m.Fill(0.0);
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m[r][c] = a[c][r]; // the inverse of a rotation is its transpose
      m[r][3] -= a[c][r] * b[c];
    }
  }
  m[3][3] = 1.0;
  return m;
}

SpatialRegistrationFile::PoseType
SpatialRegistrationFile::PoseOfMatrix(const MatrixType & m, const PointType & isocenter, const std::string & what)
{
  for (unsigned int c = 0; c < 4; ++c)
  {
    if (std::abs(m[3][c] - (c == 3 ? 1.0 : 0.0)) > RigidTolerance)
    {
      lfdrrExceptionMacro(what << " is not rigid: its last row is not (0, 0, 0, 1)");
    }
  }
  double worst = 0.0;
  for (unsigned int i = 0; i < 3; ++i)
  {
    for (unsigned int j = 0; j < 3; ++j)
    {
      double dot = 0.0;
      for (unsigned int k = 0; k < 3; ++k)
      {
        dot += m[k][i] * m[k][j];
      }
      worst = std::max(worst, std::abs(dot - (i == j ? 1.0 : 0.0)));
    }
  }
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (worst > RigidTolerance || det < 0.0)
  {
    lfdrrExceptionMacro(what << " is not rigid: its 3 x 3 part is not a rotation (off orthonormal by " << worst
                             << ", determinant " << det << ")");
  }
  // G = M^-1: rotation A = the transpose of M's, offset b = -A o (o: M's translation column).
  double a[3][3];
  double b[3];
  for (unsigned int r = 0; r < 3; ++r)
  {
    b[r] = 0.0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      a[r][c] = m[c][r];
    }
  }
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      b[r] -= a[r][c] * m[c][3];
    }
  }
  // A = Rz Ry Rx: A[2][0] = -sin(ry), A[2][1] = cos(ry) sin(rx), A[2][2] = cos(ry) cos(rx), A[1][0] = sin(rz)
  // cos(ry), A[0][0] = cos(rz) cos(ry).
  constexpr double degree = 180.0 / Math::pi;
  const double     ry = std::asin(std::max(-1.0, std::min(1.0, -a[2][0])));
  double           rx = 0.0;
  double           rz = 0.0;
  if (std::cos(ry) > 1e-9)
  {
    rx = std::atan2(a[2][1], a[2][2]);
    rz = std::atan2(a[1][0], a[0][0]);
  }
  else
  {
    rz = std::atan2(-a[0][1], a[1][1]); // ry = +/-90 degrees: only rz - rx (or rz + rx) is known; rx = 0
  }
  // G(p) = A p + b = A (p - c) + c + t, so t = b - c + A c.
  PoseType pose;
  for (unsigned int r = 0; r < 3; ++r)
  {
    double ac = 0.0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      ac += a[r][c] * isocenter[c];
    }
    pose[r] = b[r] - isocenter[r] + ac;
  }
  pose[3] = rx * degree;
  pose[4] = ry * degree;
  pose[5] = rz * degree;
  return pose;
}

std::vector<SpatialRegistrationFile::Instance>
SpatialRegistrationFile::ReadInstances(const std::string & path)
{
  std::vector<std::string>  files;
  DICOMFileCheck::QuietGDCM quiet;
  if (itksys::SystemTools::FileIsDirectory(path))
  {
    for (const auto & file : DICOMFileCheck::FirstSeries(path))
    {
      files.push_back(file.first);
    }
    if (files.empty())
    {
      return {};
    }
  }
  else
  {
    if (!RTImageFile::IsDICOM(path))
    {
      return {};
    }
    DICOMFileCheck::Check(path, false);
    files.push_back(path);
  }
  const gdcm::Tag study(0x0020, 0x000D), series(0x0020, 0x000E), sopClass(0x0008, 0x0016), sop(0x0008, 0x0018);
  gdcm::Scanner   scanner;
  for (const auto & tag : { study, series, sopClass, sop })
  {
    scanner.AddTag(tag);
  }
  if (!scanner.Scan(files))
  {
    lfdrrExceptionMacro(path << ": GDCM cannot read the DICOM files' UIDs");
  }
  std::vector<Instance> instances;
  for (const auto & file : files)
  {
    Instance i;
    i.studyInstanceUID = Trimmed(scanner.GetValue(file.c_str(), study));
    i.seriesInstanceUID = Trimmed(scanner.GetValue(file.c_str(), series));
    i.sopClassUID = Trimmed(scanner.GetValue(file.c_str(), sopClass));
    i.sopInstanceUID = Trimmed(scanner.GetValue(file.c_str(), sop));
    if (i.sopInstanceUID.empty() || i.seriesInstanceUID.empty() || i.sopClassUID.empty())
    {
      lfdrrExceptionMacro(file << ": the DICOM file lacks its SOP Class (0008,0016), SOP Instance (0008,0018) or "
                                  "Series Instance UID (0020,000e)");
    }
    instances.push_back(i);
  }
  return instances;
}

const std::vector<std::string> &
SpatialRegistrationFile::Extensions()
{
  static const std::vector<std::string> extensions = { ".dcm" };
  return extensions;
}

std::string
SpatialRegistrationFile::Write(const std::string & path, const PoseType & pose, const PointType & isocenter,
                               const Identity & ct, const std::vector<Identity> & views,
                               const std::vector<Instance> & ctInstances, const std::vector<Instance> & viewInstances,
                               const std::string & description)
{
  ImageFileChecks::CheckOutputPath(path, Extensions());
  if (description.size() > LongStringLength)
  {
    lfdrrExceptionMacro("the description of a REG holds at most " << LongStringLength << " characters, not "
                                                                  << description.size());
  }
  for (double v : pose)
  {
    if (!std::isfinite(v))
    {
      lfdrrExceptionMacro("a REG of a pose that is not finite cannot be written");
    }
  }
  // The radiographs' frame: theirs where they name one that is not the CT's, else a new one.
  std::string moving;
  std::size_t movingView = 0;
  for (std::size_t k = 0; k < views.size(); ++k)
  {
    const std::string & frame = views[k].frameOfReferenceUID;
    if (frame.empty() || frame == ct.frameOfReferenceUID)
    {
      continue;
    }
    if (moving.empty())
    {
      moving = frame;
      movingView = k;
    }
    else if (frame != moving)
    {
      lfdrrExceptionMacro("view " << k + 1 << "'s Frame of Reference UID (0020,0052) " << frame << " is not view "
                                  << movingView + 1 << "'s " << moving
                                  << ": views registered at one pose lie in one frame");
    }
  }
  const bool         madeFrame = moving.empty();
  gdcm::UIDGenerator uid;
  Identity           fields = ct;
  const std::string  date = Now("%Y%m%d");
  const std::string  time = Now("%H%M%S");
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
  if (madeFrame)
  {
    moving = NewShortUID();
  }
  const std::string label = description.empty() ? std::string("LightFieldDRR 2D-3D registration") : description;
  const std::string content = madeFrame ? "new radiograph FoR " + moving : label;
  const MatrixType  matrix = MatrixOfPose(pose, isocenter);
  MatrixType        identity;
  identity.SetIdentity();

  AtomicFileWriter::Write(path, [&](const std::string & temporary) {
    gdcm::Writer writer;
    writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    gdcm::DataSet & ds = writer.GetFile().GetDataSet();
    auto            put = [&ds](uint16_t group, uint16_t element, const std::string & value) {
      Put(ds, gdcm::Tag(group, element), value);
    };
    // SOP Common
    put(0x0008, 0x0016, SOPClassUID());
    put(0x0008, 0x0018, uid.Generate());
    put(0x0008, 0x0012, date);
    put(0x0008, 0x0013, time);
    // Patient, General Study, Frame of Reference: the CT's.
    put(0x0010, 0x0010, fields.patientName);
    put(0x0010, 0x0020, fields.patientID);
    put(0x0010, 0x0030, fields.patientBirthDate);
    put(0x0010, 0x0040, fields.patientSex);
    put(0x0020, 0x000D, fields.studyInstanceUID);
    put(0x0008, 0x0020, fields.studyDate);
    put(0x0008, 0x0030, fields.studyTime);
    put(0x0020, 0x0010, fields.studyID);
    put(0x0008, 0x0050, fields.accessionNumber);
    put(0x0008, 0x0090, fields.referringPhysician);
    put(0x0020, 0x0052, fields.frameOfReferenceUID);
    put(0x0020, 0x1040, fields.positionReferenceIndicator);
    // General Series, Spatial Registration Series, General Equipment
    put(0x0008, 0x0060, "REG");
    put(0x0020, 0x000E, uid.Generate());
    put(0x0020, 0x0011, "1");
    put(0x0020, 0x0060, ""); // Laterality, type 2C: a registration is of no one side
    put(0x0008, 0x103E, label);
    put(0x0008, 0x0070, "LightFieldDRR");
    // Spatial Registration: Content Identification, Content Date and Time, the Registration Sequence.
    put(0x0020, 0x0013, "1");
    put(0x0070, 0x0080, "LFDRR_REGISTER");
    put(0x0070, 0x0081, content);
    put(0x0070, 0x0084, "");
    put(0x0008, 0x0023, date);
    put(0x0008, 0x0033, time);
    PutSequence(ds,
                gdcm::Tag(0x0070, 0x0308),
                { RegistrationItem(fields.frameOfReferenceUID,
                                   ctInstances,
                                   identity,
                                   Code("125021", "Frame of Reference Identity"),
                                   "the CT's frame: identity"),
                  RegistrationItem(moving,
                                   viewInstances,
                                   matrix,
                                   Code("125024", "Image Content-based Alignment"),
                                   "radiographs to CT: the pose's inverse") });
    std::vector<Instance> referenced = ctInstances;
    referenced.insert(referenced.end(), viewInstances.begin(), viewInstances.end());
    PutReferences(ds, fields.studyInstanceUID, referenced);
    writer.SetFileName(temporary.c_str());
    if (!writer.Write())
    {
      lfdrrExceptionMacro(path << ": cannot write the REG");
    }
    // Read back: a file cut by a full disk or holding other numbers is not renamed onto the target.
    const Contents back = Read(temporary);
    const auto &   written = back.Moving().matrix;
    for (unsigned int r = 0; r < 4; ++r)
    {
      for (unsigned int c = 0; c < 4; ++c)
      {
        if (!(std::abs(written[r][c] - matrix[r][c]) <= 1e-9 * std::max(1.0, std::abs(matrix[r][c]))))
        {
          lfdrrExceptionMacro(path << ": cannot write (the REG came out with other values)");
        }
      }
    }
  });
  return moving;
}

std::string
SpatialRegistrationFile::WriteForFiles(const std::string & path, const PoseType & pose, const PointType & isocenter,
                                       const std::string & ctPath, const std::vector<std::string> & viewPaths,
                                       const std::string & description)
{
  ImageFileChecks::CheckOutputPath(path, Extensions()); // before the files are read
  Identity              ct;
  std::vector<Instance> ctInstances, viewInstances;
  if (!ctPath.empty())
  {
    ct = RTImageFile::ReadIdentity(ctPath);
    ctInstances = ReadInstances(ctPath);
  }
  std::vector<Identity> views;
  for (const auto & view : viewPaths)
  {
    if (RTImageFile::IsDICOM(view))
    {
      views.push_back(RTImageFile::ReadIdentity(view));
      const auto instances = ReadInstances(view);
      viewInstances.insert(viewInstances.end(), instances.begin(), instances.end());
    }
    else
    {
      views.emplace_back();
    }
  }
  return Write(path, pose, isocenter, ct, views, ctInstances, viewInstances, description);
}

SpatialRegistrationFile::Contents
SpatialRegistrationFile::Read(const std::string & path)
{
  ImageFileChecks::CheckReadableFile(path, "DICOM file");
  if (!RTImageFile::IsDICOM(path))
  {
    lfdrrExceptionMacro(path << ": not a DICOM file");
  }
  DICOMFileCheck::Check(path, false); // before GDCM parses it
  DICOMFileCheck::QuietGDCM quiet;
  gdcm::Reader              reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read())
  {
    lfdrrExceptionMacro(path << ": GDCM cannot read this DICOM file");
  }
  const gdcm::DataSet & ds = reader.GetFile().GetDataSet();
  Contents              c;
  c.path = path;
  const std::string sopClass = Text(ds, gdcm::Tag(0x0008, 0x0016));
  if (sopClass != SOPClassUID())
  {
    lfdrrExceptionMacro(path << ": SOP Class UID (0008,0016) is '" << sopClass
                             << "', not Spatial Registration Storage (" << SOPClassUID() << ")");
  }
  c.sopInstanceUID = Text(ds, gdcm::Tag(0x0008, 0x0018));
  c.frameOfReferenceUID = Text(ds, gdcm::Tag(0x0020, 0x0052));
  if (c.frameOfReferenceUID.empty())
  {
    lfdrrExceptionMacro(path << ": Frame of Reference UID (0020,0052) is missing");
  }
  c.studyInstanceUID = Text(ds, gdcm::Tag(0x0020, 0x000D));
  c.patientID = Text(ds, gdcm::Tag(0x0010, 0x0020));
  c.contentDescription = Text(ds, gdcm::Tag(0x0070, 0x0081));
  const auto items = Items(ds, gdcm::Tag(0x0070, 0x0308));
  if (items.empty())
  {
    lfdrrExceptionMacro(path << ": Registration Sequence (0070,0308) is missing or empty");
  }
  for (std::size_t k = 0; k < items.size(); ++k)
  {
    const std::string where = path + ": item " + std::to_string(k + 1) + " of the Registration Sequence (0070,0308)";
    Registration      r;
    r.frameOfReferenceUID = Text(items[k], gdcm::Tag(0x0020, 0x0052));
    for (const auto & image : Items(items[k], gdcm::Tag(0x0008, 0x1140)))
    {
      r.images.push_back(Text(image, gdcm::Tag(0x0008, 0x1155)));
    }
    const auto registrations = Items(items[k], gdcm::Tag(0x0070, 0x0309));
    if (registrations.empty())
    {
      lfdrrExceptionMacro(where << ": Matrix Registration Sequence (0070,0309) is missing or empty");
    }
    const auto matrices = Items(registrations.front(), gdcm::Tag(0x0070, 0x030A));
    if (matrices.empty())
    {
      lfdrrExceptionMacro(where << ": Matrix Sequence (0070,030a) is missing or empty");
    }
    r.matrix.SetIdentity();
    int generality = 0; // RIGID, RIGID_SCALE, AFFINE
    for (const auto & m : matrices)
    {
      r.matrix = ReadMatrix(m, where) * r.matrix; // applied in the order of the sequence
      const std::string type = Text(m, gdcm::Tag(0x0070, 0x030C));
      const int         g = type == "RIGID" ? 0 : type == "RIGID_SCALE" ? 1 : type == "AFFINE" ? 2 : -1;
      if (g < 0)
      {
        lfdrrExceptionMacro(where << ": Frame of Reference Transformation Matrix Type (0070,030c) is '" << type
                                  << "', not RIGID, RIGID_SCALE or AFFINE");
      }
      generality = std::max(generality, g);
    }
    r.matrixType = generality == 0 ? "RIGID" : generality == 1 ? "RIGID_SCALE" : "AFFINE";
    c.registrations.push_back(r);
  }
  auto readSeries = [&c](const gdcm::DataSet & parent, const std::string & study) {
    for (const auto & series : Items(parent, gdcm::Tag(0x0008, 0x1115)))
    {
      for (const auto & instance : Items(series, gdcm::Tag(0x0008, 0x114A)))
      {
        c.instances.push_back({ study,
                                Text(series, gdcm::Tag(0x0020, 0x000E)),
                                Text(instance, gdcm::Tag(0x0008, 0x1150)),
                                Text(instance, gdcm::Tag(0x0008, 0x1155)) });
      }
    }
  };
  readSeries(ds, c.studyInstanceUID);
  for (const auto & study : Items(ds, gdcm::Tag(0x0008, 0x1200)))
  {
    readSeries(study, Text(study, gdcm::Tag(0x0020, 0x000D)));
  }
  return c;
}
} // namespace itk
