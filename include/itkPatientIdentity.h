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
#ifndef itkPatientIdentity_h
#define itkPatientIdentity_h

#include "LightFieldDRRExport.h"

#include <string>

namespace itk
{
/** \class PatientIdentity
 * \brief Who and what a DICOM file is of: its patient (Patient module), study (General Study), Frame of Reference
 * and, for the file read, its series and SOP instance.
 *
 * A DRR inherits the patient, study and Frame of Reference of its CT (RTImageFile::Write); the series and SOP
 * fields describe the file an identity was read from and are never carried over. All empty for a file that is not
 * DICOM.
 *
 * SamePatientOrWhy() is the one rule by which a radiograph is taken to be of the CT's patient: the Patient IDs
 * where both files have one, else the Patient's Name and Birth Date where both have both. Files that say neither
 * cannot be compared and pass: a PNG or an MHA says no patient.
 *
 * \ingroup LightFieldDRR
 */
struct LightFieldDRR_EXPORT PatientIdentity
{
  std::string patientName, patientID, patientBirthDate, patientSex;
  std::string studyInstanceUID, studyDate, studyTime, studyID, accessionNumber, referringPhysician;
  std::string frameOfReferenceUID, positionReferenceIndicator;
  //! of the file read (the first of a series): never carried over to a DRR
  std::string seriesInstanceUID, sopInstanceUID, sopClassUID;

  /** Whether the identity names a patient (a Patient ID, or a name and a birth date). */
  bool
  NamesPatient() const;

  /** Empty when `a` and `b` may be the same patient (the same Patient ID where both have one, else the same name
   * and birth date where both have both, else nothing to compare); otherwise one line saying what differs, in
   * the files' words, `aName` and `bName` naming the files. */
  static std::string
  SamePatientOrWhy(const PatientIdentity & a, const std::string & aName, const PatientIdentity & b,
                   const std::string & bName);
};
} // namespace itk

#endif
