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
#include "itkRTStructureSetFile.h"
#include "itkDICOMElements.h"
#include "itkDICOMFileCheck.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRTImageFile.h"

#include "gdcmReader.h"
#include "gdcmSequenceOfItems.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace itk
{
namespace
{
const auto & Text = DICOMElements::Text;
const auto & Items = DICOMElements::Items;

std::string
Stripped(const std::string & s)
{
  const std::size_t first = s.find_first_not_of(' ');
  const std::size_t last = s.find_last_not_of(' ');
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}

// An IS value; throws, beginning with `where`, unless it is an integer.
int
Integer(const std::string & text, const std::string & where)
{
  const std::string s = Stripped(text);
  char *            stop = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &stop, 10);
  if (s.empty() || *stop != '\0' || errno != 0 || v < std::numeric_limits<int>::min() ||
      v > std::numeric_limits<int>::max())
  {
    lfdrrExceptionMacro(where << " is '" << text << "', not an integer");
  }
  return static_cast<int>(v);
}

// Reads the RT Structure Set at `path` after DICOMFileCheck, refusing another SOP Class.
void
ReadFile(const std::string & path, gdcm::Reader & reader)
{
  ImageFileChecks::CheckReadableFile(path, "DICOM file");
  if (!RTImageFile::IsDICOM(path))
  {
    lfdrrExceptionMacro(path << ": not a DICOM file");
  }
  DICOMFileCheck::Check(path, false); // before GDCM parses it
  DICOMFileCheck::QuietGDCM quiet;
  reader.SetFileName(path.c_str());
  if (!reader.Read())
  {
    lfdrrExceptionMacro(path << ": GDCM cannot read this DICOM file");
  }
  const std::string sopClass = Text(reader.GetFile().GetDataSet(), gdcm::Tag(0x0008, 0x0016));
  if (sopClass != RTStructureSetFile::SOPClassUID())
  {
    lfdrrExceptionMacro(path << ": SOP Class UID (0008,0016) is '" << sopClass << "', not RT Structure Set Storage ("
                             << RTStructureSetFile::SOPClassUID() << ")");
  }
}

RTStructureSetFile::Contents
ReadContents(const std::string & path, const gdcm::DataSet & ds)
{
  RTStructureSetFile::Contents c;
  c.path = path;
  c.sopInstanceUID = Text(ds, gdcm::Tag(0x0008, 0x0018));
  c.label = Text(ds, gdcm::Tag(0x3006, 0x0002));
  // The file's frames: a ROI that names none is of the file's one frame, where it has exactly one.
  std::string fileFrame;
  const auto  frames = Items(ds, gdcm::Tag(0x3006, 0x0010));
  if (frames.size() == 1)
  {
    fileFrame = Text(frames.front(), gdcm::Tag(0x0020, 0x0052));
  }
  if (fileFrame.empty())
  {
    fileFrame = Text(ds, gdcm::Tag(0x0020, 0x0052)); // the Frame of Reference module, where the file has one
  }
  const auto rois = Items(ds, gdcm::Tag(0x3006, 0x0020));
  if (rois.empty())
  {
    lfdrrExceptionMacro(path << ": Structure Set ROI Sequence (3006,0020) is missing or empty");
  }
  for (std::size_t k = 0; k < rois.size(); ++k)
  {
    const std::string where =
      path + ": item " + std::to_string(k + 1) + " of the Structure Set ROI Sequence (3006,0020)";
    RTStructureSetFile::ROI roi;
    roi.number = Integer(Text(rois[k], gdcm::Tag(0x3006, 0x0022)), where + ": ROI Number (3006,0022)");
    roi.name = Stripped(Text(rois[k], gdcm::Tag(0x3006, 0x0026)));
    roi.frameOfReferenceUID = Text(rois[k], gdcm::Tag(0x3006, 0x0024));
    if (roi.frameOfReferenceUID.empty())
    {
      roi.frameOfReferenceUID = fileFrame;
    }
    c.rois.push_back(roi);
  }
  return c;
}

// The numbers of a DS list "a\b\c..."; throws, beginning with `where`, at one that is not a finite number.
std::vector<double>
Numbers(const std::string & text, const std::string & where)
{
  std::vector<double> values;
  std::size_t         start = 0;
  while (!text.empty() && start <= text.size())
  {
    const std::size_t end = std::min(text.find('\\', start), text.size());
    const std::string item = Stripped(text.substr(start, end - start));
    char *            stop = nullptr;
    const double      v = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(v))
    {
      lfdrrExceptionMacro(where << " holds '" << item << "' (value " << values.size() + 1 << "), not a number");
    }
    values.push_back(v);
    start = end + 1;
  }
  return values;
}
} // namespace

const RTStructureSetFile::ROI &
RTStructureSetFile::Contents::Find(const std::string & name) const
{
  const std::string wanted = Stripped(name);
  for (const auto & roi : rois)
  {
    if (roi.name == wanted)
    {
      return roi;
    }
  }
  std::string names;
  for (const auto & roi : rois)
  {
    names += (names.empty() ? "'" : ", '") + roi.name + "'";
  }
  lfdrrExceptionMacro(path << ": no structure named '" << wanted << "' in the Structure Set ROI Sequence (3006,0020); "
                           << "it has " << names);
}

RTStructureSetFile::Contents
RTStructureSetFile::Read(const std::string & path)
{
  gdcm::Reader reader;
  ReadFile(path, reader);
  return ReadContents(path, reader.GetFile().GetDataSet());
}

namespace
{
// The contours of `roi` in the data set `ds` of the file at `path`; `found` tells whether the ROI Contour Sequence
// has an item for it.
std::vector<RTStructureSetFile::Contour>
ContoursOf(const std::string & path, const gdcm::DataSet & ds, const RTStructureSetFile::ROI & roi, bool & found)
{
  const std::string structure = path + ": structure '" + roi.name + "' (ROI Number " + std::to_string(roi.number) + ")";
  std::vector<RTStructureSetFile::Contour> contours;
  found = false;
  const auto items = Items(ds, gdcm::Tag(0x3006, 0x0039));
  for (std::size_t k = 0; k < items.size(); ++k)
  {
    const std::string where = path + ": item " + std::to_string(k + 1) + " of the ROI Contour Sequence (3006,0039)";
    if (Integer(Text(items[k], gdcm::Tag(0x3006, 0x0084)), where + ": Referenced ROI Number (3006,0084)") != roi.number)
    {
      continue;
    }
    found = true;
    const auto sequence = Items(items[k], gdcm::Tag(0x3006, 0x0040));
    for (std::size_t j = 0; j < sequence.size(); ++j)
    {
      const std::string at = structure + ": Contour Data (3006,0050) of item " + std::to_string(j + 1) +
                             " of its Contour Sequence (3006,0040)";
      const auto values = Numbers(Text(sequence[j], gdcm::Tag(0x3006, 0x0050)), at);
      if (values.size() % 3 != 0)
      {
        lfdrrExceptionMacro(at << " holds " << values.size() << " numbers, not x\\y\\z triplets");
      }
      RTStructureSetFile::Contour contour;
      contour.geometricType = Stripped(Text(sequence[j], gdcm::Tag(0x3006, 0x0042)));
      for (std::size_t i = 0; i < values.size(); i += 3)
      {
        contour.points.push_back(RTStructureSetFile::PointType{ { values[i], values[i + 1], values[i + 2] } });
      }
      if (!contour.points.empty())
      {
        contours.push_back(contour);
      }
    }
  }
  return contours;
}
} // namespace

std::vector<RTStructureSetFile::Contour>
RTStructureSetFile::ReadContours(const std::string & path, const std::string & name)
{
  gdcm::Reader reader;
  ReadFile(path, reader);
  const gdcm::DataSet & ds = reader.GetFile().GetDataSet();
  const Contents        contents = ReadContents(path, ds);
  const ROI &           roi = contents.Find(name);
  const std::string structure = path + ": structure '" + roi.name + "' (ROI Number " + std::to_string(roi.number) + ")";
  bool              found = false;
  const auto        contours = ContoursOf(path, ds, roi, found);
  if (!found)
  {
    lfdrrExceptionMacro(structure << " has no item in the ROI Contour Sequence (3006,0039): no contours");
  }
  if (contours.empty())
  {
    lfdrrExceptionMacro(
      structure << " has no Contour Data (3006,0050) in its Contour Sequence (3006,0040): no contours");
  }
  return contours;
}

std::vector<RTStructureSetFile::Structure>
RTStructureSetFile::ReadStructures(const std::string & path)
{
  gdcm::Reader reader;
  ReadFile(path, reader);
  const gdcm::DataSet &  ds = reader.GetFile().GetDataSet();
  std::vector<Structure> structures;
  for (const auto & roi : ReadContents(path, ds).rois)
  {
    bool found = false;
    structures.push_back(Structure{ roi, ContoursOf(path, ds, roi, found) });
  }
  return structures;
}

RTStructureSetFile::Box
RTStructureSetFile::BoundsOf(const std::vector<Contour> & contours, double margin, const std::string & what)
{
  if (!std::isfinite(margin) || margin < 0.0)
  {
    lfdrrExceptionMacro(what << ": " << margin << " mm is not a margin (a finite number of mm, 0 or more)");
  }
  Box  box;
  bool any = false;
  for (const auto & contour : contours)
  {
    for (const auto & p : contour.points)
    {
      for (unsigned int i = 0; i < 3; ++i)
      {
        box.lower[i] = any ? std::min(box.lower[i], p[i]) : p[i];
        box.upper[i] = any ? std::max(box.upper[i], p[i]) : p[i];
      }
      any = true;
    }
  }
  if (!any)
  {
    lfdrrExceptionMacro(what << ": no contour points to bound");
  }
  for (unsigned int i = 0; i < 3; ++i)
  {
    box.lower[i] -= margin;
    box.upper[i] += margin;
  }
  return box;
}

RTStructureSetFile::Box
RTStructureSetFile::ReadBox(const std::string & path, const std::string & name, double margin,
                            const std::string & ctFrameOfReference)
{
  if (!std::isfinite(margin) || margin < 0.0)
  {
    lfdrrExceptionMacro(path << ": margin " << margin << " mm about structure '" << name
                             << "' is not a margin (a finite number of mm, 0 or more)");
  }
  const ROI roi = Read(path).Find(name);
  if (!ctFrameOfReference.empty() && !roi.frameOfReferenceUID.empty() && roi.frameOfReferenceUID != ctFrameOfReference)
  {
    lfdrrExceptionMacro(path << ": structure '" << roi.name << "' is of Frame of Reference '" << roi.frameOfReferenceUID
                             << "' (Referenced Frame of Reference UID (3006,0024)), not the CT's '"
                             << ctFrameOfReference << "' (0020,0052)");
  }
  return BoundsOf(ReadContours(path, name), margin, path + ": margin");
}

RTStructureSetFile::Box
RTStructureSetFile::ReadBoxForCT(const std::string & path, const std::string & name, double margin,
                                 const std::string & ctPath)
{
  return ReadBox(
    path, name, margin, ctPath.empty() ? std::string() : RTImageFile::ReadIdentity(ctPath).frameOfReferenceUID);
}

std::pair<std::string, std::string>
RTStructureSetFile::SplitFileAndName(const std::string & text, const std::string & option)
{
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
  {
    lfdrrExceptionMacro(option << ": '" << text << "' is not FILE:NAME (an RT Structure Set and a structure's name)");
  }
  return { text.substr(0, colon), text.substr(colon + 1) };
}
} // namespace itk
