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
// lfdrr geometry: writes a projection geometry from SAD, SID and a gantry angle.
#include "lfdrrCommon.h"

#include "itkRTImageFile.h"

#include <iostream>

namespace lfdrr
{
void
AddGeometryCommand(CLI::App & app)
{
  struct Options
  {
    double      sad = 1000.0;
    double      sid = 1500.0;
    double      gantry = 0.0;
    std::string detector = "512x512";
    std::string spacing = "0.8";
    std::string isocenter;
    std::string position = "HFS";
    double      couch = 0.0;
    std::string ct;
    std::string dicom;
    std::string output;
  };
  auto   options = std::make_shared<Options>();
  auto * cmd = app.add_subcommand(
    "geometry",
    "Write a projection geometry (JSON) for a gantry-mounted source and flat detector (IEC 61217). Gantry 0 puts "
    "the source above the couch, 90 to the right seen from the couch foot: for a head-first supine patient at couch "
    "0, anterior (LPS -y) and the patient's left (+x), detector columns along (cos g, sin g, 0), rows towards the "
    "feet (-z). --patient-position and --couch turn this for the patient's position and the couch angle.");
  cmd->add_option("--sad", options->sad, "Source to isocenter distance, mm")->capture_default_str();
  cmd->add_option("--sid", options->sid, "Source to detector (image) distance, mm; larger than SAD")
    ->capture_default_str();
  cmd->add_option("--gantry", options->gantry, "Gantry angle, degrees")->capture_default_str();
  cmd->add_option("--detector", options->detector, "Detector pixels NUxNV (columns x rows)")->capture_default_str();
  cmd->add_option("--spacing", options->spacing, "Detector pixel spacing SU[,SV] in mm")->capture_default_str();
  auto * iso = cmd->add_option("--isocenter", options->isocenter, "Isocenter X,Y,Z in CT world coordinates, mm");
  auto * position = cmd
                      ->add_option("--patient-position",
                                   options->position,
                                   "How the patient lies (DICOM Patient Position): HFS, FFS, HFP, FFP, HFDR, HFDL, "
                                   "FFDR or FFDL; recorded in the file")
                      ->capture_default_str();
  auto * couch = cmd
                   ->add_option("--couch",
                                options->couch,
                                "Patient support (couch) angle, degrees, counter-clockwise seen from above (IEC "
                                "61217); recorded in the file")
                   ->capture_default_str();
  auto * ct = cmd->add_option("--ct", options->ct, "Put the isocenter at the centre of this CT (file or DICOM folder)");
  iso->excludes(ct);
  auto * dicom = cmd->add_option("--from-dicom",
                                 options->dicom,
                                 "The geometry a DICOM RT Image implies (its SAD, SID, gantry angle, spacing, receptor "
                                 "position, isocenter; --isocenter where it has none), instead of --sad ... --spacing");
  dicom->excludes(position);
  dicom->excludes(couch);
  cmd->add_option("-o,--output", options->output, "Output geometry file (.json)")->required();
  cmd->callback([options, iso, ct, dicom]() {
    CheckOutputPath(options->output, { ".json" }, "--output");
    if (dicom->count() > 0)
    {
      itk::ProjectionGeometry::PointType given;
      const auto                         volume = ct->count() > 0 ? itk::CTVolumeReader::Read(options->ct) : nullptr;
      if (!options->isocenter.empty())
      {
        given = ParsePoint(options->isocenter, "--isocenter");
      }
      else if (volume)
      {
        given = itk::CTVolumeReader::Center(volume);
      }
      const bool has = iso->count() > 0 || ct->count() > 0;
      const auto geometry = ForOption(
        "--from-dicom", [&]() { return itk::RTImageFile::ReadGeometry(options->dicom, has ? &given : nullptr); });
      if (volume)
      {
        ForOption("--ct", [&]() { geometry->VerifyIsocenterInside(volume, options->ct); });
      }
      geometry->WriteJSON(options->output);
      const auto & c = geometry->GetIsocenter();
      const auto & n = geometry->GetDetectorSize();
      std::cout << "geometry written to " << options->output << " from " << options->dicom << ": isocenter (" << c[0]
                << ", " << c[1] << ", " << c[2] << ") mm, " << n[0] << "x" << n[1] << " pixels" << std::endl;
      return;
    }
    if (iso->count() == 0 && ct->count() == 0)
    {
      throw Error("--isocenter or --ct is required");
    }
    const auto        size = ParseSize(options->detector, "--detector", itk::ProjectionGeometry::MaximumDetectorSide);
    const std::size_t nSpacing = options->spacing.find(',') == std::string::npos ? 1 : 2;
    const auto        sp = ParseNumbers(options->spacing, nSpacing, "--spacing");
    itk::ProjectionGeometry::SpacingType spacing;
    spacing[0] = sp[0];
    spacing[1] = sp.back();
    if (!(spacing[0] > 0.0 && spacing[1] > 0.0))
    {
      throw Error("--spacing: the pixel spacing must be positive");
    }
    itk::ProjectionGeometry::PointType centre;
    if (!options->isocenter.empty())
    {
      centre = ParsePoint(options->isocenter, "--isocenter");
    }
    else
    {
      centre = itk::CTVolumeReader::Center(itk::CTVolumeReader::Read(options->ct));
    }
    const auto patientPosition = ForOption("--patient-position", [&]() {
      return itk::PatientPosition::FromName(options->position, "the patient position");
    });
    ForOption("--couch", [&]() { itk::PatientPosition::VerifyCouchAngle(options->couch, "the couch angle"); });
    const auto geometry = itk::ProjectionGeometry::FromConventional(options->sad,
                                                                    options->sid,
                                                                    options->gantry,
                                                                    centre,
                                                                    { { size[0], size[1] } },
                                                                    spacing,
                                                                    patientPosition,
                                                                    options->couch);
    geometry->WriteJSON(options->output);
    std::cout << "geometry written to " << options->output << ": isocenter (" << centre[0] << ", " << centre[1] << ", "
              << centre[2] << ") mm, " << size[0] << "x" << size[1] << " pixels" << std::endl;
  });
}
} // namespace lfdrr
