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
// Registration for patients lying other ways and a turned couch (docs/CONVENTIONS.md §3.1), on the DICOM chest
// (LFDRR_DATA_DIR) with radiographs rendered by plastimatch (not our renderer) on each position's geometry; the couch
// correction read out against the one of the true pose. Under CI a missing volume or plastimatch fails; elsewhere
// it skips.
#include "lfdrrDetectorSimulator.h"
#include "lfdrrTestUtilities.h"

#include "itkBinShrinkImageFilter.h"
#include "itkImageFileWriter.h"
#include "itkPatientPosition.h"
#include "itkPoseErrorMeasures.h"
#include "itkRadiographRegistration.h"

#include <sys/stat.h>

using namespace lfdrr_test;

namespace
{
using itk::PatientPosition;
using itk::ProjectionGeometry;
using Position = PatientPosition::Position;

struct WorkFolder
{
  const std::string path{ itk::PlastimatchProjector::MakeWorkFolder() };
  ~WorkFolder() { itk::PlastimatchProjector::RemoveWorkFolder(path); }
};
} // namespace

TEST(PatientPositionRealData, TwoViewsOfTheDICOMChestForEachPositionAndATurnedCouch)
{
  // The DICOM chest (512 x 512 x 141, 0.98 x 0.98 x 2 mm) binned 2 x 2 x 1 for speed; views at gantry 0 and 90,
  // 96 x 96 pixels of 2.5 mm, SAD 1000, SID 1500, for HFS, FFS, HFP and HFS with the couch at 10 degrees; one pose
  // per case within +/-4 mm, 4 degrees (seeded); each radiograph plastimatch's exact DRR as line integrals,
  // registered with MI and ray-cast DRRs from the nominal pose. The couch correction of the answer must be within
  // 0.5 mm and 0.3 degrees of the true pose's, and the pose's mTRE below 0.5 mm. Measured (plastimatch 1.9.4): mTRE
  // 0.07-0.09 mm; the couch correction within 0.075 mm and 0.03 degrees of the truth's; 10-18 s per case.
  LFDRR_REQUIRE_DATA(dicom, "chest_ct_dicom");
  if (!itk::PlastimatchProjector::IsAvailable())
  {
    if (UnderCI())
    {
      FAIL() << "plastimatch is not installed (apt-get install plastimatch)";
    }
    GTEST_SKIP() << "plastimatch is not installed";
  }
  WorkFolder folder;
  auto       shrink = itk::BinShrinkImageFilter<VolumeType, VolumeType>::New();
  shrink->SetInput(itk::CTVolumeReader::Read(dicom));
  itk::BinShrinkImageFilter<VolumeType, VolumeType>::ShrinkFactorsType factors;
  factors[0] = 2;
  factors[1] = 2;
  factors[2] = 1;
  shrink->SetShrinkFactors(factors);
  shrink->Update();
  const VolumeType::Pointer ct = shrink->GetOutput();
  ct->DisconnectPipeline();
  const std::string path = folder.path + "/chest_binned.mha";
  itk::WriteImage(ct, path);

  struct Case
  {
    Position position;
    double   couch;
  };
  const Case cases[] = {
    { Position::HFS, 0.0 }, { Position::FFS, 0.0 }, { Position::HFP, 0.0 }, { Position::HFS, 10.0 }
  };
  const auto poses = RandomPoses(3101, 4, 4.0);
  for (int c = 0; c < 4; ++c)
  {
    const auto &      truth = poses[c];
    const std::string label = std::string(PatientPosition::ToName(cases[c].position)) + " couch " +
                              std::to_string(static_cast<int>(cases[c].couch));
    auto registration = itk::RadiographRegistration::New();
    for (const double gantry : { 0.0, 90.0 })
    {
      itk::RadiographRegistration::View view;
      view.geometry = ProjectionGeometry::FromConventional(1000,
                                                           1500,
                                                           gantry,
                                                           itk::CTVolumeReader::Center(ct),
                                                           { { 96, 96 } },
                                                           ProjectionGeometry::SpacingType(2.5),
                                                           cases[c].position,
                                                           cases[c].couch);
      view.radiograph = lfdrr::RenderPlastimatch(path, ct, *view.geometry, truth, folder.path);
      view.name = label + " gantry " + std::to_string(static_cast<int>(gantry));
      registration->AddView(view);
    }
    registration->SetCT(ct);
    registration->Update();
    const auto & result = registration->GetResult();
    const auto & found = result.pose;
    const auto   expected = PatientPosition::CorrectionOf(truth, cases[c].position, cases[c].couch);
    const auto & couch = result.couch;
    const double mtre = itk::PoseErrorMeasures::MeanTargetRegistrationError(
      *registration->GetView(0).geometry, truth, found, itk::PoseErrorMeasures::TargetPoints(ct));
    const double dMm[3] = { couch.lateral - expected.lateral,
                            couch.longitudinal - expected.longitudinal,
                            couch.vertical - expected.vertical };
    const double dDeg[3] = { couch.pitch - expected.pitch, couch.roll - expected.roll, couch.yaw - expected.yaw };
    std::cout << label << ": mTRE " << mtre << " mm, " << registration->GetNumberOfEvaluations() << " DRRs, "
              << registration->GetSeconds() << " s; couch " << couch.Describe() << "; truth " << expected.Describe()
              << "; differences " << dMm[0] << " " << dMm[1] << " " << dMm[2] << " mm, " << dDeg[0] << " " << dDeg[1]
              << " " << dDeg[2] << " deg" << std::endl;
    EXPECT_EQ(couch.position, cases[c].position) << label;
    EXPECT_EQ(couch.couchDegrees, cases[c].couch) << label;
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_LT(std::abs(dMm[a]), 0.5) << label << " translation " << a;
      EXPECT_LT(std::abs(dDeg[a]), 0.3) << label << " rotation " << a;
    }
    EXPECT_LT(mtre, 0.5) << label;
  }
}
