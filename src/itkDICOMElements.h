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
#ifndef itkDICOMElements_h
#define itkDICOMElements_h

#include "gdcmDataSet.h"
#include "gdcmTag.h"

#include <string>
#include <vector>

namespace itk
{
/** \class DICOMElements
 * \brief The module's few rules for DICOM elements read and written with GDCM, stated once for the RT Image, the
 * Spatial Registration and the RT Structure Set files: text values without their padding, decimal strings of at
 * most 16 characters (DS), values padded to an even length with their dictionary VR (PS3.5 6.2, 7.1), sequences of
 * undefined length, and the UTC date and time.
 *
 * Internal to the module's sources: GDCM's types stay out of the installed headers.
 *
 * \ingroup LightFieldDRR
 */
struct DICOMElements
{
  /** A decimal string of at most 16 characters (DICOM's DS), as precise as that allows; |v| < 1e-14 is 0. */
  static std::string
  Decimal(double v);
  /** Decimal() of each, joined by the value separator '\'. */
  static std::string
  Decimals(std::initializer_list<double> values);
  /** The current UTC time in strftime's `format` ("%Y%m%d" a DA, "%H%M%S" a TM). */
  static std::string
  Now(const char * format);
  /** Puts `value` as the element `tag`, with the VR of DICOM's dictionary, padded to even length (UI with a NUL,
   * other VRs with a space). */
  static void
  Put(gdcm::DataSet & ds, const gdcm::Tag & tag, std::string value);
  /** Puts the items as the sequence `tag`, of undefined length. */
  static void
  PutSequence(gdcm::DataSet & ds, const gdcm::Tag & tag, const std::vector<gdcm::DataSet> & items);
  /** The value of `tag` as text, trailing spaces and NULs removed; empty where it is absent or empty. */
  static std::string
  Text(const gdcm::DataSet & ds, const gdcm::Tag & tag);
  /** The items of the sequence `tag`; none where it is absent. */
  static std::vector<gdcm::DataSet>
  Items(const gdcm::DataSet & ds, const gdcm::Tag & tag);
};
} // namespace itk

#endif
