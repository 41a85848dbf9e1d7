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
#ifndef itkDICOMFileCheck_h
#define itkDICOMFileCheck_h

#include "LightFieldDRRExport.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace itk
{
/** \class DICOMFileCheck
 * \brief Validates a DICOM Part-10 file with plain C++ before GDCM parses it, so that a cut, damaged or odd file
 * is refused with one line instead of an assertion of GDCM's (which ends the process), a silently wrong image or
 * an allocation of the size a header claims.
 *
 * What a file must be to pass (PS3.10 and PS3.5):
 * - the 128-byte preamble and "DICM"; the File Meta Information (group 0002) in explicit VR little endian, its
 *   Group Length (0002,0000) present and every element inside it;
 * - the Transfer Syntax (0002,0010) implicit VR little endian (1.2.840.10008.1.2) or explicit VR little endian
 *   (1.2.840.10008.1.2.1), the two the module's readers support (the module writes explicit VR little endian; the
 *   CT series it is tested on are implicit). Compressed (encapsulated), deflated and big-endian syntaxes are
 *   refused with one line that says so;
 * - the data set walked to its end: tags ascending, every length inside the file (and inside its sequence or
 *   item), sequences and items of defined and undefined length, nested at most MaximumDepth deep;
 * - in explicit syntaxes, the elements the module reads stored with the standard's VR (Rows, Columns, Bits
 *   Allocated, Samples per Pixel ... US; RT Image SID, Rescale Slope ... DS), and, in every syntax, US values of
 *   2 bytes and DS/IS values of decimal-string characters only;
 * - when the file holds an image (Pixel Data, 7FE0,0010): one frame, Samples per Pixel 1, Photometric
 *   Interpretation MONOCHROME1 or MONOCHROME2, Bits Allocated 8, 16 or 32, Bits Stored and High Bit within it,
 *   Pixel Data of defined length Rows x Columns x Samples per Pixel x Bits Allocated / 8 x Number of Frames bytes
 *   (one pad byte allowed for an odd count); Rescale Slope (0028,1053) finite and non-zero, Rescale Intercept
 *   (0028,1052) finite.
 *
 * Check() throws an ExceptionObject of one line, "PATH: <element name> (gggg,eeee) <what is wrong>" (or
 * "PATH: <what is wrong>" for the file as a whole), and returns what it found otherwise. It reads the elements'
 * headers and the few values it checks; it allocates nothing in proportion to what the file claims.
 *
 * QuietGDCM silences GDCM's trace and ITK's warnings for the lifetime of a reading and restores them afterwards.
 *
 * \sa RTImageFile, CTVolumeReader, ImageFileChecks
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT DICOMFileCheck
{
public:
  /** How deep sequences may nest (a sequence inside an item of a sequence ... counts one a level). */
  static constexpr unsigned int MaximumDepth = 16;

  /** What a checked file holds: the image's description (zero where the file has no Pixel Data), the Modality
   * LUT and where the pixels are. */
  struct Info
  {
    std::string   transferSyntax;           // its UID, padding removed
    bool          explicitVR{ true };       // false for implicit VR little endian
    std::string   sopClassUID;              // (0008,0016)
    std::string   seriesInstanceUID;        // (0020,000E)
    std::string   photometric;              // (0028,0004): MONOCHROME1 or MONOCHROME2
    unsigned int  rows{ 0 };                // (0028,0010)
    unsigned int  columns{ 0 };             // (0028,0011)
    unsigned int  samplesPerPixel{ 0 };     // (0028,0002)
    unsigned int  bitsAllocated{ 0 };       // (0028,0100)
    unsigned int  bitsStored{ 0 };          // (0028,0101)
    unsigned int  highBit{ 0 };             // (0028,0102)
    unsigned int  pixelRepresentation{ 0 }; // (0028,0103): 0 unsigned, 1 two's complement
    unsigned int  frames{ 1 };              // (0028,0008), 1 when absent
    double        rescaleSlope{ 1.0 };      // (0028,1053), 1 when absent
    double        rescaleIntercept{ 0.0 };  // (0028,1052), 0 when absent
    bool          hasPixelData{ false };
    std::uint64_t pixelDataOffset{ 0 }; // the first byte of the Pixel Data value in the file
    std::uint64_t pixelDataLength{ 0 }; // its length as stored (the expected count, or one more)
    std::uint64_t fileSize{ 0 };
  };

  /** Checks the file at `path` as described above; with `requireImage` a file without Pixel Data is refused too
   * ("holds no image"). Throws one line naming the file and the element. */
  static Info
  Check(const std::string & path, bool requireImage = true);

  /** Checks every regular file of the folder `folder` (not its subfolders) as DICOM with Check(path, false):
   * GDCM's series scanner (GDCMSeriesFileNames) parses every file it finds there, so each must be a DICOM
   * Part-10 file that passes; a file that is not is refused, naming it. Returns the files and what they hold, in
   * the order of their names; throws when the folder holds no file. */
  static std::vector<std::pair<std::string, Info>>
  CheckFolder(const std::string & folder);

  /** The files of the first DICOM series in `folder`, in GDCM's series order (GDCMSeriesFileNames), with what
   * Check() found in each: the folder's entries checked first (a FIFO would block GDCM's scanner; CheckFolder()).
   * Empty when GDCM finds no series; throws for a file of the series that was not checked (the folder changed
   * meanwhile). The one place the module reads a folder as a series (the CT, its identity, its instances). */
  static std::vector<std::pair<std::string, Info>>
  FirstSeries(const std::string & folder);

  /** While one exists, GDCM's trace (debug, warning and error output) and ITK's global warning display are off;
   * the destructor restores what was there before. Not for use from several threads at once. */
  class LightFieldDRR_EXPORT QuietGDCM
  {
  public:
    QuietGDCM();
    ~QuietGDCM();
    QuietGDCM(const QuietGDCM &) = delete;
    QuietGDCM &
    operator=(const QuietGDCM &) = delete;

  private:
    bool m_Debug, m_Warning, m_Error, m_ITKWarnings;
  };
};
} // namespace itk

#endif
