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
#include "itkDICOMFileCheck.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"
#include "itksys/SystemTools.hxx"
#include "itkObject.h"

#include "gdcmDicts.h"
#include "gdcmGlobal.h"
#include "gdcmTrace.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <dirent.h>
#include <sys/stat.h>

namespace itk
{
namespace
{
constexpr std::uint32_t Undefined = 0xFFFFFFFFu;
constexpr std::uint32_t PixelDataTag = 0x7FE00010u;
constexpr std::uint32_t ItemTag = 0xFFFEE000u;
constexpr std::uint32_t ItemDelimitationTag = 0xFFFEE00Du;
constexpr std::uint32_t SequenceDelimitationTag = 0xFFFEE0DDu;
// The longest value of a text element the check reads (DS, IS, CS, UI): far more than any the module reads holds.
constexpr std::uint32_t MaximumTextLength = 1024;

// The elements the module reads, with the standard's VR (PS3.6).
struct KnownElement
{
  std::uint32_t tag;
  const char *  name;
  const char *  vr;
};
const KnownElement KnownElements[] = {
  { 0x00020000u, "File Meta Information Group Length", "UL" },
  { 0x00020010u, "Transfer Syntax UID", "UI" },
  { 0x00080016u, "SOP Class UID", "UI" },
  { 0x00180050u, "Slice Thickness", "DS" },
  { 0x00185100u, "Patient Position", "CS" },
  { 0x0020000Eu, "Series Instance UID", "UI" },
  { 0x00200013u, "Instance Number", "IS" },
  { 0x00200032u, "Image Position (Patient)", "DS" },
  { 0x00200037u, "Image Orientation (Patient)", "DS" },
  { 0x00280002u, "Samples per Pixel", "US" },
  { 0x00280004u, "Photometric Interpretation", "CS" },
  { 0x00280006u, "Planar Configuration", "US" },
  { 0x00280008u, "Number of Frames", "IS" },
  { 0x00280010u, "Rows", "US" },
  { 0x00280011u, "Columns", "US" },
  { 0x00280030u, "Pixel Spacing", "DS" },
  { 0x00280100u, "Bits Allocated", "US" },
  { 0x00280101u, "Bits Stored", "US" },
  { 0x00280102u, "High Bit", "US" },
  { 0x00280103u, "Pixel Representation", "US" },
  { 0x00281040u, "Pixel Intensity Relationship", "CS" },
  { 0x00281041u, "Pixel Intensity Relationship Sign", "SS" },
  { 0x00281052u, "Rescale Intercept", "DS" },
  { 0x00281053u, "Rescale Slope", "DS" },
  { 0x3002000Cu, "RT Image Plane", "CS" },
  { 0x3002000Du, "X-Ray Image Receptor Translation", "DS" },
  { 0x3002000Eu, "X-Ray Image Receptor Angle", "DS" },
  { 0x30020011u, "Image Plane Pixel Spacing", "DS" },
  { 0x30020012u, "RT Image Position", "DS" },
  { 0x30020022u, "Radiation Machine SAD", "DS" },
  { 0x30020026u, "RT Image SID", "DS" },
  { 0x300A011Eu, "Gantry Angle", "DS" },
  { 0x300A0122u, "Patient Support Angle", "DS" },
  { 0x300A012Cu, "Isocenter Position", "DS" },
  { PixelDataTag, "Pixel Data", "OB or OW" },
};

const KnownElement *
Known(std::uint32_t tag)
{
  for (const auto & k : KnownElements)
  {
    if (k.tag == tag)
    {
      return &k;
    }
  }
  return nullptr;
}

// "(0028,0010)", as GDCM and the module's other messages write a tag.
std::string
TagText(std::uint32_t tag)
{
  char text[16];
  std::snprintf(text, sizeof(text), "(%04x,%04x)", tag >> 16, tag & 0xFFFFu);
  return text;
}

// "Rows (0028,0010)" or "element (0009,1001)".
std::string
Named(std::uint32_t tag)
{
  const KnownElement * k = Known(tag);
  std::string          name = k ? k->name : "";
  if (name.empty() && (tag >> 16) % 2 == 0 && tag >> 16 != 0xFFFE)
  {
    // The dictionary's name of a public element (GDCM's dictionary is a table: nothing of the file is parsed).
    const gdcm::Tag t(static_cast<std::uint16_t>(tag >> 16), static_cast<std::uint16_t>(tag & 0xFFFFu));
    const char *    entry = gdcm::Global::GetInstance().GetDicts().GetDictEntry(t).GetName();
    name = entry ? entry : "";
  }
  if (tag == ItemTag || tag == ItemDelimitationTag || tag == SequenceDelimitationTag)
  {
    name = tag == ItemTag               ? "Item"
           : tag == ItemDelimitationTag ? "Item Delimitation Item"
                                        : "Sequence Delimitation Item";
  }
  return (name.empty() ? std::string("element") : name) + " " + TagText(tag);
}

// The VRs of PS3.5 6.2, and those whose explicit form has a 4-byte length (PS3.5 7.1.2).
bool
IsVR(const std::string & vr)
{
  static const char * const all[] = { "AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT",
                                      "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                      "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV" };
  return std::any_of(std::begin(all), std::end(all), [&](const char * v) { return vr == v; });
}
bool
HasLongLength(const std::string & vr)
{
  static const char * const long4[] = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV" };
  return std::any_of(std::begin(long4), std::end(long4), [&](const char * v) { return vr == v; });
}

std::string
Trimmed(std::string s)
{
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  std::size_t first = 0;
  while (first < s.size() && s[first] == ' ')
  {
    ++first;
  }
  return s.substr(first);
}

// A printable rendering of a value for a message (at most 40 characters, control bytes as '?').
std::string
Shown(const std::string & value)
{
  std::string out;
  for (char c : value.substr(0, 40))
  {
    out += (static_cast<unsigned char>(c) >= 32 && static_cast<unsigned char>(c) < 127) ? c : '?';
  }
  return value.size() > 40 ? out + "..." : out;
}

// The file, read at offsets within its size.
class Bytes
{
public:
  Bytes(const std::string & path, std::uint64_t size)
    : m_Path(path)
    , m_Size(size)
    , m_In(path, std::ios::binary)
  {
    if (!m_In)
    {
      lfdrrExceptionMacro(path << ": cannot open the DICOM file: " << std::strerror(errno));
    }
  }

  std::uint64_t
  Size() const
  {
    return m_Size;
  }

  // Reads n bytes at offset (the caller has checked that they lie inside the file), through a window of 64 KiB
  // so that the walk's small reads cost no system call each.
  void
  Read(std::uint64_t offset, void * out, std::size_t n)
  {
    if (n > Window / 2)
    {
      Load(offset, n, static_cast<char *>(out));
      return;
    }
    if (offset < m_WindowStart || offset + n > m_WindowStart + m_Window.size())
    {
      m_Window.resize(static_cast<std::size_t>(std::min<std::uint64_t>(Window, m_Size - offset)));
      if (m_Window.size() < n)
      {
        lfdrrExceptionMacro(m_Path << ": cannot read the DICOM file at byte " << offset
                                   << " (it changed while being read?)");
      }
      Load(offset, m_Window.size(), m_Window.data());
      m_WindowStart = offset;
    }
    std::memcpy(out, m_Window.data() + (offset - m_WindowStart), n);
  }
  std::uint16_t
  U16(std::uint64_t offset)
  {
    unsigned char b[2];
    Read(offset, b, 2);
    return static_cast<std::uint16_t>(b[0] | (b[1] << 8));
  }
  std::uint32_t
  U32(std::uint64_t offset)
  {
    unsigned char b[4];
    Read(offset, b, 4);
    return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
           (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  }
  std::string
  Text(std::uint64_t offset, std::uint32_t length)
  {
    std::string s(length, '\0');
    if (length > 0)
    {
      Read(offset, &s[0], length);
    }
    return s;
  }

private:
  static constexpr std::size_t Window = std::size_t{ 1 } << 16;

  void
  Load(std::uint64_t offset, std::size_t n, char * out)
  {
    m_In.clear();
    m_In.seekg(static_cast<std::streamoff>(offset));
    if (!m_In.read(out, static_cast<std::streamsize>(n)))
    {
      lfdrrExceptionMacro(m_Path << ": cannot read the DICOM file at byte " << offset
                                 << " (it changed while being read?)");
    }
  }

  std::string       m_Path;
  std::uint64_t     m_Size;
  std::ifstream     m_In;
  std::vector<char> m_Window;
  std::uint64_t     m_WindowStart = 0;
};

// The values found at the top level of the data set, for the image checks at its end.
struct Found
{
  bool        present = false;
  std::string vr;         // as stored (empty in implicit VR)
  std::string text;       // DS, IS, CS, UI: the value, padding removed
  long        number = 0; // US, SS, IS
};

// The one-line refusal of an element: "PATH: Rows (0028,0010) <what>".
#define LFDRR_DICOM_FAIL(tag, x) lfdrrExceptionMacro(m_Path << ": " << Named(tag) << " " << x)

class Walker
{
public:
  Walker(const std::string & path, Bytes & bytes, DICOMFileCheck::Info & info)
    : m_Path(path)
    , m_Bytes(bytes)
    , m_Info(info)
  {}

  void
  FileMetaInformation()
  {
    const std::uint64_t size = m_Bytes.Size();
    if (size < 132 || m_Bytes.Text(128, 4) != "DICM")
    {
      lfdrrExceptionMacro(
        m_Path << ": not a DICOM Part-10 file (no \"DICM\" after the 128-byte preamble, PS3.10); the module "
                  "reads DICOM only as Part-10 files");
    }
    if (size < 144)
    {
      LFDRR_DICOM_FAIL(0x00020000u, "is cut: the file ends at byte " << size << ", inside the File Meta Information");
    }
    // The group length comes first (PS3.10 7.1); files written without it (pydicom's, by default) end their
    // File Meta Information at the first element of another group, as GDCM reads them.
    const bool    hasLength = m_Bytes.U16(132) == 0x0002 && m_Bytes.U16(134) == 0x0000;
    std::uint64_t end = size;
    std::uint64_t offset = 132;
    std::uint32_t last = 0;
    if (hasLength)
    {
      if (m_Bytes.Text(136, 2) != "UL" || m_Bytes.U16(138) != 4)
      {
        LFDRR_DICOM_FAIL(0x00020000u, "is not a UL of 4 bytes in explicit VR little endian");
      }
      end = 144 + static_cast<std::uint64_t>(m_Bytes.U32(140));
      if (end > size)
      {
        LFDRR_DICOM_FAIL(0x00020000u,
                         "is " << end - 144 << " bytes but the file holds only " << size - 144 << " after it (cut?)");
      }
      offset = 144;
      last = 0x00020000u;
    }
    while (offset < end)
    {
      if (end - offset < 8)
      {
        if (!hasLength)
        {
          lfdrrExceptionMacro(m_Path << ": the file is cut at byte " << end << ", inside the File Meta Information");
        }
        LFDRR_DICOM_FAIL(0x00020000u,
                         "is wrong: an element of the File Meta Information crosses its end at byte " << end);
      }
      const std::uint32_t tag = Tag(offset);
      const std::string   vr = m_Bytes.Text(offset + 4, 2);
      if (!hasLength && tag >> 16 != 0x0002 && last != 0)
      {
        end = offset; // the data set begins
        break;
      }
      if (!hasLength && tag >> 16 != 0x0002)
      {
        lfdrrExceptionMacro(m_Path << ": the File Meta Information (group 0002) is missing after \"DICM\"");
      }
      if (tag >> 16 != 0x0002)
      {
        LFDRR_DICOM_FAIL(tag,
                         "lies inside the File Meta Information Group Length (0002,0000), which holds group 0002 only");
      }
      if (last != 0 && tag <= last)
      {
        LFDRR_DICOM_FAIL(tag, "follows " << TagText(last) << ": elements out of order or repeated");
      }
      if (!IsVR(vr))
      {
        LFDRR_DICOM_FAIL(tag,
                         "has the VR '" << Shown(vr)
                                        << "', which is not a DICOM VR (the File Meta Information is "
                                           "explicit VR little endian)");
      }
      std::uint64_t header = 8;
      std::uint32_t length = m_Bytes.U16(offset + 6);
      if (HasLongLength(vr))
      {
        if (end - offset < 12)
        {
          LFDRR_DICOM_FAIL(tag, "crosses the end of the File Meta Information at byte " << end);
        }
        header = 12;
        length = m_Bytes.U32(offset + 8);
      }
      if (length == Undefined || offset + header + length > end)
      {
        LFDRR_DICOM_FAIL(
          tag,
          "is " << (length == Undefined ? std::string("of undefined length") : std::to_string(length) + " bytes")
                << ", beyond the end of the File Meta Information at byte " << end);
      }
      if (tag == 0x00020010u)
      {
        if (length > MaximumTextLength)
        {
          LFDRR_DICOM_FAIL(tag, "is " << length << " bytes long; a UID has at most 64");
        }
        m_Info.transferSyntax = Trimmed(m_Bytes.Text(offset + header, length));
      }
      last = tag;
      offset += header + length;
    }
    if (m_Info.transferSyntax.empty())
    {
      LFDRR_DICOM_FAIL(0x00020010u, "is missing from the File Meta Information");
    }
    const std::string & ts = m_Info.transferSyntax;
    if (ts == "1.2.840.10008.1.2")
    {
      m_Info.explicitVR = false;
    }
    else if (ts == "1.2.840.10008.1.2.1")
    {
      m_Info.explicitVR = true;
    }
    else if (ts == "1.2.840.10008.1.2.2")
    {
      LFDRR_DICOM_FAIL(0x00020010u,
                       "is " << ts
                             << ", explicit VR big endian (retired); the module reads implicit or explicit "
                                "VR little endian");
    }
    else if (ts == "1.2.840.10008.1.2.1.99")
    {
      LFDRR_DICOM_FAIL(0x00020010u,
                       "is " << ts
                             << ", deflated; the module reads uncompressed DICOM (implicit or explicit VR "
                                "little endian)");
    }
    else if (ts.rfind("1.2.840.10008.1.2.4.", 0) == 0 || ts == "1.2.840.10008.1.2.5" ||
             ts.rfind("1.2.840.10008.1.2.8.", 0) == 0)
    {
      LFDRR_DICOM_FAIL(0x00020010u,
                       "is " << ts
                             << ", compressed (encapsulated) pixel data; the module reads uncompressed "
                                "DICOM (implicit or explicit VR little endian): decompress it first");
    }
    else
    {
      LFDRR_DICOM_FAIL(0x00020010u,
                       "is '" << Shown(ts)
                              << "', not a transfer syntax the module reads (implicit or explicit VR "
                                 "little endian)");
    }
    m_MetaEnd = end;
  }

  void
  DataSet()
  {
    if (m_MetaEnd == m_Bytes.Size())
    {
      // GDCM asserts (and so ends the process) reading a file that ends with its File Meta Information.
      lfdrrExceptionMacro(m_Path << ": the data set is empty: the file ends at byte " << m_MetaEnd
                                 << " with its File Meta Information (cut?)");
    }
    Elements(m_MetaEnd, m_Bytes.Size(), m_Info.explicitVR, 0, false);
  }

  Found &
  At(std::uint32_t tag)
  {
    return m_Found[Index(tag)];
  }

  [[noreturn]] void
  Fail(std::uint32_t tag, const std::string & what) const
  {
    lfdrrExceptionMacro(m_Path << ": " << Named(tag) << " " << what);
  }

private:
  std::uint32_t
  Tag(std::uint64_t offset)
  {
    return (static_cast<std::uint32_t>(m_Bytes.U16(offset)) << 16) | m_Bytes.U16(offset + 2);
  }

  static std::size_t
  Index(std::uint32_t tag)
  {
    for (std::size_t k = 0; k < std::size(KnownElements); ++k)
    {
      if (KnownElements[k].tag == tag)
      {
        return k;
      }
    }
    return std::size(KnownElements); // never: only known tags are looked up
  }

  // Walks the elements from `offset` to `end` or, with `delimited`, to the Item Delimitation Item; returns where
  // it stopped (after the delimiter).
  std::uint64_t
  Elements(std::uint64_t offset, std::uint64_t end, bool explicitVR, unsigned int depth, bool delimited)
  {
    std::uint32_t last = 0;
    bool          first = true;
    while (true)
    {
      if (!delimited && offset == end)
      {
        return end;
      }
      if (end - offset < 8)
      {
        if (delimited)
        {
          LFDRR_DICOM_FAIL(ItemTag,
                           "of undefined length is not closed: the file ends at byte "
                             << end << " without its Item Delimitation Item");
        }
        lfdrrExceptionMacro(
          m_Path << ": the data set is cut at byte " << end << ", inside the header of the element after "
                 << (first ? std::string(depth == 0 ? "the File Meta Information" : "the start of its item")
                           : TagText(last)));
      }
      const std::uint32_t tag = Tag(offset);
      if (tag >> 16 == 0xFFFE)
      {
        if (delimited && tag == ItemDelimitationTag)
        {
          if (m_Bytes.U32(offset + 4) != 0)
          {
            LFDRR_DICOM_FAIL(tag, "has a non-zero length");
          }
          return offset + 8;
        }
        LFDRR_DICOM_FAIL(tag, "(an item tag) stands where a data element is expected, at byte " << offset);
      }
      if (!first && tag <= last)
      {
        LFDRR_DICOM_FAIL(tag, "follows " << TagText(last) << ": elements out of order or repeated (PS3.5 7.1)");
      }
      if (depth == 0 && tag >> 16 == 0x0002)
      {
        LFDRR_DICOM_FAIL(tag, "(File Meta Information) stands outside the File Meta Information Group Length");
      }
      std::string   vr;
      std::uint64_t header = 8;
      std::uint32_t length = 0;
      if (explicitVR)
      {
        vr = m_Bytes.Text(offset + 4, 2);
        if (!IsVR(vr))
        {
          LFDRR_DICOM_FAIL(tag,
                           "has the VR '" << Shown(vr) << "', which is not a DICOM VR (explicit VR transfer syntax)");
        }
        if (HasLongLength(vr))
        {
          if (end - offset < 12)
          {
            lfdrrExceptionMacro(m_Path << ": the data set is cut at byte " << end << ", inside the header of "
                                       << Named(tag));
          }
          header = 12;
          length = m_Bytes.U32(offset + 8);
        }
        else
        {
          length = m_Bytes.U16(offset + 6);
        }
      }
      else
      {
        length = m_Bytes.U32(offset + 4);
      }
      const std::uint64_t value = offset + header;
      if (depth == 0)
      {
        CheckVR(tag, vr, length);
      }
      if (length == Undefined)
      {
        if (tag == PixelDataTag)
        {
          LFDRR_DICOM_FAIL(tag,
                           "is encapsulated (of undefined length), as compressed pixel data are, in the uncompressed "
                           "transfer syntax "
                             << m_Info.transferSyntax);
        }
        if (explicitVR && vr != "SQ" && vr != "UN")
        {
          LFDRR_DICOM_FAIL(tag, "is of undefined length with the VR " << vr << "; only a sequence (SQ) may be");
        }
        // An undefined-length UN is a sequence encoded in implicit VR little endian (PS3.5 6.2.2).
        offset = Sequence(tag, value, end, explicitVR && vr == "SQ", depth + 1, false);
      }
      else
      {
        if (length > end - value)
        {
          LFDRR_DICOM_FAIL(tag,
                           "is " << length << " bytes long but " << (end == m_Bytes.Size() ? "the file" : "its item")
                                 << " holds only " << end - value << " from byte " << value << " (cut?)");
        }
        if (explicitVR && vr == "SQ")
        {
          Sequence(tag, value, value + length, true, depth + 1, true);
        }
        else if ((!explicitVR || vr == "UN") && tag != PixelDataTag && length >= 8 && Tag(value) == ItemTag)
        {
          // A sequence of defined length whose VR the file does not say: GDCM reads it as one.
          Sequence(tag, value, value + length, false, depth + 1, true);
        }
        if (depth == 0)
        {
          Record(tag, vr, value, length);
        }
        offset = value + length;
      }
      last = tag;
      first = false;
    }
  }

  // Walks a sequence's items from `offset`, to `end` (defined length) or to its Sequence Delimitation Item.
  std::uint64_t
  Sequence(std::uint32_t tag, std::uint64_t offset, std::uint64_t end, bool explicitVR, unsigned int depth,
           bool defined)
  {
    if (depth > DICOMFileCheck::MaximumDepth)
    {
      LFDRR_DICOM_FAIL(tag, "nests sequences more than " << DICOMFileCheck::MaximumDepth << " deep");
    }
    while (true)
    {
      if (defined && offset == end)
      {
        return end;
      }
      if (end - offset < 8)
      {
        LFDRR_DICOM_FAIL(tag,
                         "(a sequence) is cut at byte "
                           << end
                           << (defined ? ", inside an item's header" : ", before its Sequence Delimitation Item"));
      }
      const std::uint32_t item = Tag(offset);
      const std::uint32_t length = m_Bytes.U32(offset + 4);
      if (item == SequenceDelimitationTag)
      {
        if (defined)
        {
          LFDRR_DICOM_FAIL(tag, "(a sequence of defined length) holds a Sequence Delimitation Item");
        }
        if (length != 0)
        {
          LFDRR_DICOM_FAIL(tag, "(a sequence) ends with a Sequence Delimitation Item of non-zero length");
        }
        return offset + 8;
      }
      if (item != ItemTag)
      {
        LFDRR_DICOM_FAIL(tag,
                         "(a sequence) holds " << TagText(item) << " at byte " << offset
                                               << " where an Item (fffe,e000) is expected");
      }
      if (length == Undefined)
      {
        offset = Elements(offset + 8, end, explicitVR, depth, true);
      }
      else
      {
        if (length > end - offset - 8)
        {
          LFDRR_DICOM_FAIL(tag,
                           "(a sequence) holds an item of " << length << " bytes but "
                                                            << (defined ? "the sequence" : "the file") << " holds only "
                                                            << end - offset - 8 << " after it (cut?)");
        }
        Elements(offset + 8, offset + 8 + length, explicitVR, depth, false);
        offset += 8 + length;
      }
    }
  }

  // In explicit VR, the elements the module reads must have the standard's VR.
  void
  CheckVR(std::uint32_t tag, const std::string & vr, std::uint32_t length)
  {
    const KnownElement * k = Known(tag);
    if (!k)
    {
      return;
    }
    if (!vr.empty())
    {
      const bool pixels = tag == PixelDataTag;
      if (pixels ? (vr != "OB" && vr != "OW") : vr != k->vr)
      {
        LFDRR_DICOM_FAIL(tag, "is stored as " << vr << "; the standard's VR is " << k->vr);
      }
    }
    const std::string expected = k->vr;
    if ((expected == "US" || expected == "SS") && length != 2)
    {
      LFDRR_DICOM_FAIL(tag,
                       "holds " << (length == Undefined ? std::string("a value of undefined length")
                                                        : std::to_string(length) + " bytes")
                                << "; a " << expected << " value is 2 bytes");
    }
    if ((expected == "DS" || expected == "IS" || expected == "CS" || expected == "UI") && length != Undefined &&
        length > MaximumTextLength)
    {
      LFDRR_DICOM_FAIL(tag, "is " << length << " bytes long, too long for its VR " << expected);
    }
    if ((expected == "DS" || expected == "IS" || expected == "CS" || expected == "UI") && length == Undefined)
    {
      LFDRR_DICOM_FAIL(tag, "is of undefined length; its VR is " << expected);
    }
  }

  void
  Record(std::uint32_t tag, const std::string & vr, std::uint64_t value, std::uint32_t length)
  {
    if (tag == PixelDataTag)
    {
      m_Info.hasPixelData = true;
      m_Info.pixelDataOffset = value;
      m_Info.pixelDataLength = length;
      return;
    }
    const KnownElement * k = Known(tag);
    if (!k)
    {
      return;
    }
    Found &           f = At(tag);
    const std::string expected = k->vr;
    f.present = true;
    f.vr = vr;
    if (expected == "US")
    {
      f.number = m_Bytes.U16(value);
    }
    else if (expected == "SS")
    {
      f.number = static_cast<std::int16_t>(m_Bytes.U16(value));
    }
    else if (expected == "DS" || expected == "IS" || expected == "CS" || expected == "UI")
    {
      const std::string raw = m_Bytes.Text(value, length);
      std::string       text = raw;
      while (!text.empty() && (text.back() == ' ' || text.back() == '\0'))
      {
        text.pop_back();
      }
      const char * allowed = expected == "DS"   ? "0123456789+-.eE \\"
                             : expected == "IS" ? "0123456789+- \\"
                             : expected == "UI" ? "0123456789.\\"
                                                : "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 _\\";
      const auto   bad = text.find_first_not_of(allowed);
      if (bad != std::string::npos)
      {
        LFDRR_DICOM_FAIL(tag,
                         "holds '" << Shown(Trimmed(raw)) << "', not a " << expected << " value (byte 0x" << std::hex
                                   << std::setw(2) << std::setfill('0')
                                   << static_cast<unsigned>(static_cast<unsigned char>(text[bad])) << std::dec << " at "
                                   << bad << ")");
      }
      f.text = Trimmed(text);
    }
    else if (expected == "UL")
    {
      // nothing kept
    }
  }

  std::string            m_Path;
  Bytes &                m_Bytes;
  DICOMFileCheck::Info & m_Info;
  std::uint64_t          m_MetaEnd = 0;
  Found                  m_Found[std::size(KnownElements) + 1];
};

// A DS or IS value of one number; throws naming the element when it is not one.
double
OneNumber(Walker & walker, std::uint32_t tag)
{
  const std::string & text = walker.At(tag).text;
  char *              stop = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &stop);
  if (text.empty() || stop == text.c_str() || *stop != '\0')
  {
    walker.Fail(tag, "is '" + Shown(text) + "', not one number");
  }
  return v;
}

// The image's checks, once the data set is walked.
void
CheckImage(Walker & walker, DICOMFileCheck::Info & info, const std::string & path, bool requireImage)
{
  if (walker.At(0x00080016u).present)
  {
    info.sopClassUID = walker.At(0x00080016u).text;
  }
  if (walker.At(0x0020000Eu).present)
  {
    info.seriesInstanceUID = walker.At(0x0020000Eu).text;
  }
  if (!info.hasPixelData)
  {
    if (requireImage)
    {
      walker.Fail(PixelDataTag, "is missing: the DICOM file holds no image");
    }
    // GDCM's series scanner reads the image attributes of every file, pixels or none, and aborts on Samples per
    // Pixel above 4: a file of a series folder with one is refused here.
    if (walker.At(0x00280002u).present && walker.At(0x00280002u).number > 4)
    {
      walker.Fail(0x00280002u,
                  "is " + std::to_string(walker.At(0x00280002u).number) +
                    ": a colour image; a grey-level image (1 sample a pixel) is needed");
    }
    return;
  }
  auto required = [&](std::uint32_t tag) -> long {
    if (!walker.At(tag).present)
    {
      walker.Fail(tag, "is missing; the image cannot be read without it");
    }
    return walker.At(tag).number;
  };
  if (walker.At(0x00280008u).present && !walker.At(0x00280008u).text.empty())
  {
    const double frames = OneNumber(walker, 0x00280008u);
    if (!(frames >= 1.0) || frames != std::floor(frames) || frames > 1e9)
    {
      walker.Fail(0x00280008u, "is '" + walker.At(0x00280008u).text + "', not a count of frames");
    }
    if (frames > 1.0)
    {
      walker.Fail(0x00280008u,
                  "is " + walker.At(0x00280008u).text +
                    ": a multi-frame image; the module reads one frame a file (give one radiograph "
                    "or one CT slice per file)");
    }
  }
  info.frames = 1;
  info.samplesPerPixel = static_cast<unsigned int>(required(0x00280002u));
  if (info.samplesPerPixel != 1)
  {
    walker.Fail(0x00280002u,
                "is " + std::to_string(info.samplesPerPixel) +
                  ": a colour image; a grey-level image (1 sample a pixel) is needed");
  }
  if (!walker.At(0x00280004u).present)
  {
    walker.Fail(0x00280004u, "is missing; MONOCHROME1 or MONOCHROME2 is needed");
  }
  info.photometric = walker.At(0x00280004u).text;
  if (info.photometric != "MONOCHROME1" && info.photometric != "MONOCHROME2")
  {
    walker.Fail(0x00280004u, "is '" + Shown(info.photometric) + "'; MONOCHROME1 or MONOCHROME2 is needed");
  }
  info.rows = static_cast<unsigned int>(required(0x00280010u));
  info.columns = static_cast<unsigned int>(required(0x00280011u));
  if (info.rows == 0)
  {
    walker.Fail(0x00280010u, "is 0: the image holds no pixel");
  }
  if (info.columns == 0)
  {
    walker.Fail(0x00280011u, "is 0: the image holds no pixel");
  }
  info.bitsAllocated = static_cast<unsigned int>(required(0x00280100u));
  if (info.bitsAllocated != 8 && info.bitsAllocated != 16 && info.bitsAllocated != 32)
  {
    walker.Fail(0x00280100u, "is " + std::to_string(info.bitsAllocated) + "; 8, 16 or 32 is needed");
  }
  info.bitsStored = static_cast<unsigned int>(required(0x00280101u));
  if (info.bitsStored == 0 || info.bitsStored > info.bitsAllocated)
  {
    walker.Fail(0x00280101u,
                "is " + std::to_string(info.bitsStored) + "; from 1 to Bits Allocated (" +
                  std::to_string(info.bitsAllocated) + ") is needed");
  }
  info.highBit =
    walker.At(0x00280102u).present ? static_cast<unsigned int>(walker.At(0x00280102u).number) : info.bitsStored - 1;
  if (info.highBit != info.bitsStored - 1)
  {
    walker.Fail(0x00280102u,
                "is " + std::to_string(info.highBit) + "; one less than Bits Stored (" +
                  std::to_string(info.bitsStored) + ") is needed");
  }
  info.pixelRepresentation = static_cast<unsigned int>(required(0x00280103u));
  if (info.pixelRepresentation > 1)
  {
    walker.Fail(0x00280103u,
                "is " + std::to_string(info.pixelRepresentation) + "; 0 (unsigned) or 1 (two's complement) is needed");
  }
  const std::uint64_t expected = static_cast<std::uint64_t>(info.rows) * info.columns * info.samplesPerPixel *
                                 (info.bitsAllocated / 8) * info.frames;
  const std::uint64_t length = info.pixelDataLength;
  if (length != expected && !(expected % 2 == 1 && length == expected + 1))
  {
    std::ostringstream what;
    what << "holds " << length << " bytes, but Rows x Columns x Samples per Pixel x Bits Allocated / 8 = " << info.rows
         << " x " << info.columns << " x " << info.samplesPerPixel << " x " << info.bitsAllocated / 8 << " = "
         << expected << " bytes" << (length < expected ? " (cut?)" : "");
    walker.Fail(PixelDataTag, what.str());
  }
  if (walker.At(0x00281053u).present)
  {
    info.rescaleSlope = OneNumber(walker, 0x00281053u);
    if (!std::isfinite(info.rescaleSlope) || info.rescaleSlope == 0.0)
    {
      walker.Fail(0x00281053u, "is '" + walker.At(0x00281053u).text + "'; a finite, non-zero slope is needed");
    }
  }
  if (walker.At(0x00281052u).present)
  {
    info.rescaleIntercept = OneNumber(walker, 0x00281052u);
    if (!std::isfinite(info.rescaleIntercept))
    {
      walker.Fail(0x00281052u, "is '" + walker.At(0x00281052u).text + "'; a finite intercept is needed");
    }
  }
  (void)path;
}
} // namespace

DICOMFileCheck::Info
DICOMFileCheck::Check(const std::string & path, bool requireImage)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    lfdrrExceptionMacro(path << ": no such DICOM file");
  }
  if (!S_ISREG(st.st_mode))
  {
    lfdrrExceptionMacro(path << ": not a regular file; a DICOM file is needed");
  }
  Info info;
  info.fileSize = static_cast<std::uint64_t>(st.st_size);
  Bytes  bytes(path, info.fileSize);
  Walker walker(path, bytes, info);
  walker.FileMetaInformation();
  walker.DataSet();
  CheckImage(walker, info, path, requireImage);
  return info;
}

std::vector<std::pair<std::string, DICOMFileCheck::Info>>
DICOMFileCheck::CheckFolder(const std::string & folder)
{
  std::vector<std::string> names;
  if (DIR * d = ::opendir(folder.c_str()))
  {
    while (const dirent * e = ::readdir(d))
    {
      const std::string n = e->d_name;
      if (n != "." && n != "..")
      {
        names.push_back(n);
      }
    }
    ::closedir(d);
  }
  else
  {
    lfdrrExceptionMacro(folder << ": cannot open the folder: " << std::strerror(errno));
  }
  std::sort(names.begin(), names.end());
  std::vector<std::pair<std::string, Info>> files;
  for (const auto & n : names)
  {
    const std::string path = folder + (folder.empty() || folder.back() == '/' ? "" : "/") + n;
    struct stat       st;
    if (::stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    {
      continue; // a dangling link or a subfolder: GDCM's scanner, not recursive, does not open either
    }
    try
    {
      files.emplace_back(path, Check(path, false));
    }
    catch (const ExceptionObject & e)
    {
      const std::string what = e.GetDescription();
      if (what.find("not a DICOM Part-10 file") != std::string::npos ||
          what.find("not a regular file") != std::string::npos)
      {
        lfdrrExceptionMacro(what << "; a DICOM series folder must hold DICOM files only");
      }
      throw;
    }
  }
  if (files.empty())
  {
    lfdrrExceptionMacro(folder << ": no DICOM series in this folder (it holds no file)");
  }
  return files;
}

std::vector<std::pair<std::string, DICOMFileCheck::Info>>
DICOMFileCheck::FirstSeries(const std::string & folder)
{
  ImageFileChecks::CheckFolderEntries(folder);
  std::map<std::string, Info> checked;
  for (auto & file : CheckFolder(folder))
  {
    checked[itksys::SystemTools::GetFilenameName(file.first)] = file.second;
  }
  QuietGDCM quiet;
  auto      names = GDCMSeriesFileNames::New();
  names->SetDirectory(folder);
  const auto &                              uids = names->GetSeriesUIDs();
  std::vector<std::pair<std::string, Info>> series;
  if (uids.empty())
  {
    return series;
  }
  for (const auto & file : names->GetFileNames(uids.front()))
  {
    const auto found = checked.find(itksys::SystemTools::GetFilenameName(file));
    if (found == checked.end())
    {
      lfdrrExceptionMacro(file << ": a file of the series that was not checked (the folder changed?)");
    }
    series.emplace_back(file, found->second);
  }
  return series;
}

DICOMFileCheck::QuietGDCM::QuietGDCM()
  : m_Debug(gdcm::Trace::GetDebugFlag())
  , m_Warning(gdcm::Trace::GetWarningFlag())
  , m_Error(gdcm::Trace::GetErrorFlag())
  , m_ITKWarnings(Object::GetGlobalWarningDisplay())
{
  gdcm::Trace::SetDebug(false);
  gdcm::Trace::SetWarning(false);
  gdcm::Trace::SetError(false);
  Object::SetGlobalWarningDisplay(false);
}

DICOMFileCheck::QuietGDCM::~QuietGDCM()
{
  gdcm::Trace::SetDebug(m_Debug);
  gdcm::Trace::SetWarning(m_Warning);
  gdcm::Trace::SetError(m_Error);
  Object::SetGlobalWarningDisplay(m_ITKWarnings);
}
} // namespace itk
