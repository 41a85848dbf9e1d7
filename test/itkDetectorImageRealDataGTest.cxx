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
// CollimatorMaskImageFilter on DRRs of the real CT volumes (../shared/data, or LFDRR_DATA_DIR), rendered by
// the exact ray caster: no border on clean DRRs (AP, lateral, 45 degrees; chest, head, abdomen), and the
// simulated blades found within 2 pixels once the DRR has gone through a detector (2 % transmission in the
// bands, Poisson noise at 4000 photons, 0.6 px blur) and RadiographToLineIntegralImageFilter.
// Under CI (CI=true) a missing volume fails the test; elsewhere it skips.
#include "itkCTVolumeReader.h"
#include "itkCollimatorMaskImageFilter.h"
#include "itkRadiographToLineIntegralImageFilter.h"
#include "itkRayCastDRRImageFilter.h"
#include "lfdrrTestUtilities.h"

#include <random>
#include <sstream>
#include <sys/stat.h>

using namespace lfdrr_test;

namespace
{
using MaskFilterType = itk::CollimatorMaskImageFilter<DRRType>;
using BordersType = MaskFilterType::BordersType;
using itk::ProjectionGeometry;


// The DRR (line integrals) at a gantry angle: SAD 1000, SID 1500, 256 x 256 pixels of 1 mm, centred on the CT.
DRRType::Pointer
Render(const VolumeType * ct, double gantry)
{
  const auto geometry = ProjectionGeometry::FromConventional(
    1000, 1500, gantry, itk::CTVolumeReader::Center(ct), { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
  auto filter = itk::RayCastDRRImageFilter<VolumeType, DRRType>::New();
  filter->SetInput(ct);
  filter->SetGeometry(geometry);
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  DRRType::Pointer drr = filter->GetOutput();
  drr->DisconnectPipeline();
  return drr;
}

// The detector's counts of line integrals p: photons exp(-p) times `transmission` in bands of the given widths
// (left, right, top, bottom), Poisson noise (seeded), then a Gaussian blur of `sigma` pixels (separable,
// truncated at 4 sigma, clamped at the image edges); then back to line integrals with I0 estimated.
DRRType::Pointer
ThroughDetector(const DRRType * p, const BordersType & bands, double transmission, double photons, double sigma,
                unsigned int seed)
{
  const auto image = CollimatedCounts(p, bands, transmission, photons, sigma, seed);
  auto       convert = itk::RadiographToLineIntegralImageFilter<DRRType>::New();
  convert->SetInput(image);
  convert->Update();
  DRRType::Pointer lineIntegrals = convert->GetOutput();
  lineIntegrals->DisconnectPipeline();
  return lineIntegrals;
}

BordersType
Borders(const DRRType * p, double minimumStep = 0.5)
{
  auto filter = MaskFilterType::New();
  filter->SetInput(p);
  filter->SetMinimumStep(minimumStep);
  filter->Update();
  return filter->GetBorders();
}

std::string
Describe(const BordersType & b)
{
  std::ostringstream s;
  s << b[0] << " " << b[1] << " " << b[2] << " " << b[3];
  return s.str();
}

// Every CT at AP, lateral and 45 degrees: clean, through the detector without blades, with 6 % bands on every
// side (15 pixels), and with asymmetric bands (10 left, none right, 20 top, 15 bottom).
void
CheckVolume(const std::string & path, const std::string & name)
{
  const auto        ct = itk::CTVolumeReader::Read(path);
  const BordersType none{ { 0, 0, 0, 0 } };
  const BordersType symmetric{ { 15, 15, 15, 15 } }; // round(0.06 x 256)
  const BordersType asymmetric{ { 10, 0, 20, 15 } };
  unsigned int      seed = 100;
  for (const double gantry : { 0.0, 90.0, 45.0 })
  {
    const auto        drr = Render(ct, gantry);
    std::stringstream view;
    view << name << " at " << gantry << " degrees";
    EXPECT_EQ(Describe(Borders(drr)), "0 0 0 0") << view.str() << ", clean DRR";
    const auto detected = ThroughDetector(drr, none, 1.0, 4000, 0.6, ++seed);
    EXPECT_EQ(Describe(Borders(detected)), "0 0 0 0") << view.str() << ", detector without blades";
    // The anatomy's steps reach 0.47 (the chest seen from the side); the other rules reject them on their own.
    EXPECT_EQ(Describe(Borders(drr, 0.0)), "0 0 0 0") << view.str() << ", clean DRR, MinimumStep 0";
    EXPECT_EQ(Describe(Borders(detected, 0.0)), "0 0 0 0") << view.str() << ", without blades, MinimumStep 0";
    for (const auto & bands : { symmetric, asymmetric })
    {
      const auto found = Borders(ThroughDetector(drr, bands, 0.02, 4000, 0.6, ++seed));
      std::cout << view.str() << ": bands " << Describe(bands) << ", borders " << Describe(found) << std::endl;
      const char * side[4] = { "left", "right", "top", "bottom" };
      for (int s = 0; s < 4; ++s)
      {
        if (bands[s] == 0)
        {
          EXPECT_EQ(found[s], 0u) << view.str() << ", bands " << Describe(bands) << ", " << side[s];
        }
        else
        {
          // Within 2 pixels of the band plus the margin (2).
          EXPECT_NEAR(static_cast<double>(found[s]), bands[s] + 2.0, 2.0)
            << view.str() << ", bands " << Describe(bands) << ", " << side[s];
        }
      }
    }
  }
}
} // namespace

TEST(DetectorImageRealData, CollimatorBordersOnTheChest)
{
  LFDRR_REQUIRE_DATA(path, "chest_ct_1p5mm.nii.gz");
  CheckVolume(path, "chest");
}

TEST(DetectorImageRealData, CollimatorBordersOnTheHead)
{
  LFDRR_REQUIRE_DATA(path, "head_ct_headsq.mha");
  CheckVolume(path, "head");
}

TEST(DetectorImageRealData, CollimatorBordersOnTheAbdomen)
{
  LFDRR_REQUIRE_DATA(path, "abdomen_ct_3mm.nii.gz");
  CheckVolume(path, "abdomen");
}
