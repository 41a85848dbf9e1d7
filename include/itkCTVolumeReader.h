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
#ifndef itkCTVolumeReader_h
#define itkCTVolumeReader_h

#include "LightFieldDRRExport.h"
#include "itkImage.h"

#include <array>
#include <string>

namespace itk
{
/** \class CTVolumeReader
 * \brief Reads a CT volume, any 3-D scalar image ITK reads or a DICOM series folder, as float Hounsfield units,
 * and checks it as the module's filters need it: 3-D, one component, voxels present, finite values, positive
 * finite spacing, a finite origin, an orthonormal direction matrix.
 *
 * What cannot be used is refused before or just after ITK's reader runs, with an ExceptionObject of one line
 * that names the file (ITK's own reader would flip an axis for a negative spacing, stop with a long message at a
 * zero one, and only warn about a truncated MetaImage).
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT CTVolumeReader
{
public:
  using ImageType = Image<float, 3>;
  using PointType = ImageType::PointType;

  /** Reads and checks the CT at `path` (a file, or a folder holding a DICOM series: its first series). */
  static ImageType::Pointer
  Read(const std::string & path);

  /** The checks Read() makes of a CT once in memory; `name` names it in the message. */
  static void
  Check(const ImageType * image, const std::string & name);

  /** Throws unless every spacing is positive and finite and the origin finite: what Check() asks of an image,
   * for a caller to ask before it gives the values to one (ITK's matrices abort on a NaN spacing). */
  static void
  CheckGrid(const ImageType::SpacingType & spacing, const ImageType::PointType & origin, const std::string & name);

  /** Throws unless the direction matrix is orthonormal (to 1e-4); ITK refuses only singular ones. */
  static void
  CheckDirection(const ImageType::DirectionType & direction, const std::string & name);

  /** The centre of the middle voxel (the isocenter a geometry "at the CT" takes), in world coordinates. */
  static PointType
  Center(const ImageBase<3> * image);
};
} // namespace itk

#endif
