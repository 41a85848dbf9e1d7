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
// Marker detection on synthetic data whose truth is known by construction: gold seeds (1 mm x 3 mm cylinders,
// partial volume by 125 samples a voxel) implanted at random sub-voxel positions and orientations into a water body
// with bone, as a scanner shows them (saturated) for CTMarkerDetector, and as gold-like attenuation in the
// anatomy that the project's ray caster renders, through the detector model (lfdrrDetectorSimulator.h: scatter,
// blur, Poisson noise, collimator), for RadiographMarkerDetector; the seeds' projections come from
// ProjectionGeometry::ProjectToPixel. The marker list (CSV) and RT Structure Set (written with GDCM) readers, every
// refusal in one line.
#include "itkCTMarkerDetector.h"
#include "itkCTRegion.h"
#include "itkCollimatorMaskImageFilter.h"
#include "itkMultiThreaderBase.h"
#include "itkRTStructureSetFile.h"
#include "itkRadiographMarkerDetector.h"
#include "itkRadiographToLineIntegralImageFilter.h"
#include "itkRayCastDRRImageFilter.h"
#include "lfdrrDetectorSimulator.h"
#include "lfdrrSeedProjector.h"
#include "lfdrrTestUtilities.h"

#include "gdcmSequenceOfItems.h"
#include "gdcmWriter.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

using namespace lfdrr_test;
using itk::CTMarker;
using itk::CTMarkerDetector;
using itk::ProjectionGeometry;
using itk::RadiographMarker;
using itk::RadiographMarkerDetector;

namespace
{
using MaskType = itk::Image<unsigned char, 2>;

// The body: a water ellipse (0 HU; semi-axes 75 mm in x, 62 mm in y) in air (-1000 HU), a bone-like block of
// 400 HU (a spine: x in [-15, 15], y in [25, 50] mm, every z) and a dense 2000 HU cube of 8 mm at (-45, 0, -20)
// (512 mm^3: a component above the volume range). The grid: 0.8 x 0.8 x 1.0 mm, 200 x 170 x 100 voxels centred on
// the origin, with `direction` (an oblique one tests the index-to-world map).
VolumeType::Pointer
Body(const VolumeType::DirectionType & direction)
{
  VolumeType::SpacingType spacing;
  spacing[0] = 0.8;
  spacing[1] = 0.8;
  spacing[2] = 1.0;
  const VolumeType::SizeType size{ { 200, 170, 100 } };
  VolumeType::PointType      origin;
  origin.Fill(0.0);
  auto ct = MakeVolume(size, spacing, origin, direction, -1000.0f);
  // The origin that puts the grid's centre at (0, 0, 0).
  itk::ContinuousIndex<double, 3> middle;
  for (unsigned int d = 0; d < 3; ++d)
  {
    middle[d] = 0.5 * (size[d] - 1.0);
  }
  PointType centre;
  ct->TransformContinuousIndexToPhysicalPoint(middle, centre);
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = -centre[d];
  }
  ct->SetOrigin(origin);
  itk::ImageRegionIteratorWithIndex<VolumeType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    ct->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    float v = -1000.0f;
    if ((p[0] * p[0]) / (75.0 * 75.0) + (p[1] * p[1]) / (62.0 * 62.0) <= 1.0)
    {
      v = 0.0f;
    }
    if (std::abs(p[0]) <= 15.0 && p[1] >= 25.0 && p[1] <= 50.0)
    {
      v = 400.0f;
    }
    if (std::abs(p[0] + 45.0) < 4.0 && std::abs(p[1]) < 4.0 && std::abs(p[2] + 20.0) < 4.0)
    {
      v = 2000.0f;
    }
    it.Set(v);
  }
  return ct;
}

VolumeType::DirectionType
Identity()
{
  VolumeType::DirectionType d;
  d.SetIdentity();
  return d;
}

// A rotation: 30 degrees about z after 10 degrees about x.
VolumeType::DirectionType
Oblique()
{
  const double              a = 30.0 * M_PI / 180.0, b = 10.0 * M_PI / 180.0;
  VolumeType::DirectionType z, x;
  z.SetIdentity();
  x.SetIdentity();
  z[0][0] = std::cos(a);
  z[0][1] = -std::sin(a);
  z[1][0] = std::sin(a);
  z[1][1] = std::cos(a);
  x[1][1] = std::cos(b);
  x[1][2] = -std::sin(b);
  x[2][1] = std::sin(b);
  x[2][2] = std::cos(b);
  return z * x;
}

// Four seeds about the isocenter (the origin), at least 10 mm apart, in the water in front of the spine.
std::vector<lfdrr::GoldSeed>
FourSeeds(std::uint64_t seed)
{
  PointType centre;
  centre[0] = 0.0;
  centre[1] = -5.0;
  centre[2] = 0.0;
  return lfdrr::PlaceSeeds(centre, 4, 15.0, 10.0, seed);
}

// The detected marker nearest `p` and its distance.
std::pair<const CTMarker *, double>
Nearest(const std::vector<CTMarker> & markers, const PointType & p)
{
  const CTMarker * best = nullptr;
  double           distance = std::numeric_limits<double>::infinity();
  for (const auto & m : markers)
  {
    if (m.position.EuclideanDistanceTo(p) < distance)
    {
      distance = m.position.EuclideanDistanceTo(p);
      best = &m;
    }
  }
  return { best, distance };
}

void
ExpectOneLine(const std::string & message, const std::string & names, const std::string & says)
{
  EXPECT_NE(message.find(names), std::string::npos) << "'" << message << "' does not name '" << names << "'";
  EXPECT_NE(message.find(says), std::string::npos) << "'" << message << "' does not say '" << says << "'";
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

std::string
Fresh(const std::string & name)
{
  const std::string path = OutputDir() + "/markers_" + name;
  std::remove(path.c_str());
  return path;
}

std::string
WriteText(const std::string & name, const std::string & text)
{
  const std::string path = Fresh(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
} // namespace

TEST(CTMarkerDetector, SeedsFoundWithinAFifthOfAMillimetreSizesAndVolumesRightOthersRejected)
{
  for (const bool oblique : { false, true })
  {
    const auto ct = Body(oblique ? Oblique() : Identity());
    const auto seeds = FourSeeds(28);
    auto       seeded = lfdrr::SeedCT(ct, seeds);
    auto       planning = seeded.planning;
    // A seed cut short (0.6 mm x 1 mm, 0.5 mm^3) centred on a voxel: the one voxel it saturates makes less than
    // 1 mm^3.
    lfdrr::GoldSeed cut;
    planning->TransformIndexToPhysicalPoint(itk::Index<3>{ { 150, 60, 70 } }, cut.centre);
    cut.length = 0.6;
    cut.diameter = 1.0;
    lfdrr::ImplantSeeds(planning, { cut }, lfdrr::GoldScannerHU, lfdrr::GoldScannerMaximumHU, lfdrr::GoldScannerBlurMm);
    const std::string what = oblique ? "oblique CT" : "CT";

    const auto markers = CTMarkerDetector::Detect(planning, what);
    ASSERT_EQ(markers.size(), 4u) << what;
    for (std::size_t k = 0; k < markers.size(); ++k)
    {
      if (k > 0) // ordered by z (the seeds are more than 0 mm apart in z with this seed)
      {
        EXPECT_LT(markers[k - 1].position[2], markers[k].position[2]) << what;
      }
    }
    const double seedVolume = M_PI * 0.25 * 3.0; // 2.36 mm^3
    for (const auto & s : seeds)
    {
      const auto nearest = Nearest(markers, s.centre);
      ASSERT_NE(nearest.first, nullptr);
      // Tolerances: the centroid within 0.2 mm (a quarter of the in-plane voxel); the size the seed's 3 mm length
      // less 0.5 mm to 1.5 mm more (the scanner's blur blooms it; a voxel at each end is in or out); the volume of
      // the voxels at or above 1800 HU between the seed's own and three times it (blooming again).
      EXPECT_LT(nearest.second, 0.2) << what << ": seed at " << s.centre;
      EXPECT_GE(nearest.first->sizeMm, 2.5) << what << ": seed at " << s.centre;
      EXPECT_LE(nearest.first->sizeMm, 4.5) << what << ": seed at " << s.centre;
      EXPECT_GE(nearest.first->volumeMm3, seedVolume) << what << ": seed at " << s.centre;
      EXPECT_LE(nearest.first->volumeMm3, 3.0 * seedVolume) << what << ": seed at " << s.centre;
      std::cout << what << ": seed at " << s.centre << " found " << nearest.second << " mm away, size "
                << nearest.first->sizeMm << " mm, volume " << nearest.first->volumeMm3 << " mm^3" << std::endl;
    }
    // The cut seed and the dense cube are there, outside the volume range.
    const auto all = CTMarkerDetector::Components(planning);
    for (const auto & m : all)
    {
      std::cout << what << ": component at " << m.position << ", " << m.volumeMm3 << " mm^3" << std::endl;
    }
    ASSERT_EQ(all.size(), 6u) << what;
    const auto cutFound = Nearest(all, cut.centre);
    EXPECT_LT(cutFound.second, 0.5) << what;
    EXPECT_GT(cutFound.first->volumeMm3, 0.0) << what;
    EXPECT_LT(cutFound.first->volumeMm3, 1.0) << what;
    PointType cube;
    cube[0] = -45.0;
    cube[1] = 0.0;
    cube[2] = -20.0;
    const auto cubeFound = Nearest(all, cube);
    EXPECT_LT(cubeFound.second, 0.5) << what;
    EXPECT_GT(cubeFound.first->volumeMm3, 150.0) << what;
    // The 400 HU spine is below the threshold: only seeds and the cube pass it.
    const auto again = CTMarkerDetector::Detect(planning, what);
    for (std::size_t k = 0; k < markers.size(); ++k)
    {
      EXPECT_EQ(markers[k].position, again[k].position) << "deterministic";
    }
  }
}

TEST(CTMarkerDetector, RefusalsNameTheCT)
{
  const auto ct = Body(Identity());
  // No seed: the cube alone, too large.
  ExpectOneLine(Refusal([&] { CTMarkerDetector::Detect(ct, "plan.mha"); }), "plan.mha", "1 outside [1, 150] mm^3");
  ExpectOneLine(
    Refusal([&] { CTMarkerDetector::Detect(ct, "plan.mha", 5000.0); }), "plan.mha", "no voxel at or above 5000 HU");
  ExpectOneLine(
    Refusal([&] { CTMarkerDetector::Detect(ct, "plan.mha", std::nan("")); }), "plan.mha", "not a finite number");
  ExpectOneLine(
    Refusal([&] { CTMarkerDetector::Detect(ct, "plan.mha", 1800.0, 10.0, 5.0); }), "plan.mha", "not a range");
  ExpectOneLine(Refusal([&] { CTMarkerDetector::Detect(nullptr, "plan.mha"); }), "plan.mha", "no CT");
  // Two seeds 2.2 mm apart side by side (parallel, 1.2 mm of water between them): two components closer than
  // their 3 mm sizes.
  lfdrr::GoldSeed a, b;
  a.centre[0] = 0.1;
  a.centre[1] = 0.3;
  a.centre[2] = 0.2;
  a.axis[0] = 0.0;
  a.axis[2] = 1.0;
  b = a;
  b.centre[0] += 2.2;
  auto close = lfdrr::SeedCT(ct, { a, b }).planning;
  ExpectOneLine(Refusal([&] { CTMarkerDetector::Detect(close, "close.mha"); }), "close.mha", "closer than their sizes");
}

// The rules on a 1.5 mm grid (a resampled planning CT's): a water block holding a saturated seed (1 mm x 3 mm, gold
// of 40000 HU through the scanner's 0.5 mm blur, clipped at 3071 HU) 10 mm from the isocenter, a lead-like rod of
// the same gold 1 mm x 15 mm 30 mm away (within the volume range: refused as longer than 10 mm), a one-voxel speck of
// bone at 2400 HU (3.4 mm^3: refused as peaking below 3000 HU) and an ECG electrode's snap (a saturated 4 mm seed)
// 100 mm away on the skin (refused as farther than 60 mm); only the seed kept, within 0.2 mm. With a box the box
// chooses instead of the distance.
TEST(CTMarkerDetector, OnlyTheSeedKeptNotALeadABoneSpeckOrAnElectrode)
{
  PointType iso;
  iso.Fill(0.0);
  lfdrr::GoldSeed seed, rod, snap;
  seed.centre[0] = 6.1;
  seed.centre[1] = -7.3;
  seed.centre[2] = 2.9; // 10 mm from the isocenter
  seed.axis[0] = 0.3;
  seed.axis[1] = 0.5;
  seed.axis[2] = 0.8;
  rod.centre[0] = -30.2;
  rod.centre[1] = 3.1;
  rod.centre[2] = -0.4;
  rod.axis[0] = 0.2;
  rod.axis[1] = 0.1;
  rod.axis[2] = 1.0;
  rod.length = 15.0;
  snap.centre[0] = 100.3;
  snap.centre[1] = -2.2;
  snap.centre[2] = 1.7;
  snap.length = 4.0;
  constexpr double    gold = 40000.0;
  const itk::Index<3> speck{ { 90, 30, 35 } }; // (15.75, -29.25, 8.25)
  const auto          make = [&](bool withSeed) {
    auto image = VolumeType::New();
    image->SetRegions(VolumeType::SizeType{ { 160, 100, 60 } });
    image->SetSpacing(1.5);
    const double origin[3] = { -119.25, -74.25, -44.25 }; // voxel centres symmetric about 0
    image->SetOrigin(origin);
    image->Allocate();
    image->FillBuffer(0.0f);
    std::vector<lfdrr::GoldSeed> objects{ rod, snap };
    if (withSeed)
    {
      objects.push_back(seed);
    }
    lfdrr::ImplantSeeds(image, objects, gold, lfdrr::GoldScannerMaximumHU, lfdrr::GoldScannerBlurMm);
    image->SetPixel(speck, 2400.0f);
    return image;
  };
  const auto ct = make(true);

  auto detector = CTMarkerDetector::New();
  EXPECT_EQ(detector->GetMaximumLengthMm(), CTMarkerDetector::DefaultMaximumLengthMm);
  EXPECT_EQ(detector->GetMaximumLengthMm(), 10.0);
  EXPECT_EQ(detector->GetMinimumPeakHU(), 3000.0);
  EXPECT_EQ(detector->GetMaximumDistanceMm(), 60.0);
  EXPECT_FALSE(detector->GetHasIsocenter());
  // Every component there, measured.
  const auto all = CTMarkerDetector::Components(ct);
  ASSERT_EQ(all.size(), 4u);
  for (const auto & c : all)
  {
    std::cout << "component at " << c.position << ": " << c.voxels << " voxels, " << c.volumeMm3 << " mm^3, "
              << c.sizeMm << " mm long, peak " << c.peakHU << " HU" << std::endl;
  }
  const auto near = [&](const PointType & p) { return Nearest(all, p).first; };
  PointType  speckAt;
  ct->TransformIndexToPhysicalPoint(speck, speckAt);
  EXPECT_EQ(near(speckAt)->voxels, 1u);
  EXPECT_EQ(near(speckAt)->peakHU, 2400.0);
  EXPECT_EQ(near(speckAt)->sizeMm, 1.5);
  EXPECT_GE(near(rod.centre)->sizeMm, 15.0);
  EXPECT_LE(near(rod.centre)->volumeMm3, 150.0);
  EXPECT_EQ(near(seed.centre)->peakHU, 3071.0);
  EXPECT_LE(near(seed.centre)->sizeMm, 7.5) << "3 mm, its blur and a voxel";

  // No region: the electrode passes the other rules.
  auto unplaced = detector->Find(ct, "plan.mha");
  ASSERT_EQ(unplaced.size(), 2u);
  EXPECT_LT(Nearest(unplaced, seed.centre).second, 0.2);
  EXPECT_LT(Nearest(unplaced, snap.centre).second, 0.2);
  // About the isocenter: the seed alone.
  detector->SetIsocenter(iso);
  const auto markers = detector->Find(ct, "plan.mha");
  ASSERT_EQ(markers.size(), 1u);
  EXPECT_LT(markers[0].position.EuclideanDistanceTo(seed.centre), 0.2);
  std::cout << "seed found " << markers[0].position.EuclideanDistanceTo(seed.centre) << " mm from its centre"
            << std::endl;
  // Each rule is the one that refuses: loosened, its object comes back.
  detector->SetMaximumLengthMm(30.0);
  EXPECT_LT(Nearest(detector->Find(ct, "plan.mha"), rod.centre).second, 0.5);
  EXPECT_EQ(detector->Find(ct, "plan.mha").size(), 2u);
  detector->SetMaximumLengthMm(CTMarkerDetector::DefaultMaximumLengthMm);
  detector->SetMinimumPeakHU(2000.0);
  EXPECT_EQ(detector->Find(ct, "plan.mha").size(), 2u);
  detector->SetMinimumPeakHU(CTMarkerDetector::DefaultMinimumPeakHU);
  detector->SetMaximumDistanceMm(120.0);
  EXPECT_EQ(detector->Find(ct, "plan.mha").size(), 2u);
  detector->SetMaximumDistanceMm(CTMarkerDetector::DefaultMaximumDistanceMm);
  // A box about the electrode alone replaces the distance; SetRegistrationRegion takes a region's box, or the
  // isocenter without one.
  itk::CTRegion region;
  region.HasBox = true;
  region.Box = { { 90, -10, -10, 110, 10, 10 } };
  detector->SetRegistrationRegion(region, iso);
  EXPECT_TRUE(detector->GetHasBox());
  const auto boxed = detector->Find(ct, "plan.mha");
  ASSERT_EQ(boxed.size(), 1u);
  EXPECT_LT(boxed[0].position.EuclideanDistanceTo(snap.centre), 0.2);
  region.Box = { { -20, -20, -20, 0, 0, 0 } }; // none there
  detector->SetRegistrationRegion(region, iso);
  ExpectOneLine(Refusal([&] { detector->Find(ct, "plan.mha"); }), "plan.mha", "2 outside the box");
  detector->SetRegistrationRegion(itk::CTRegion(), iso);
  EXPECT_FALSE(detector->GetHasBox());
  EXPECT_EQ(detector->Find(ct, "plan.mha").size(), 1u);
  // Without the seed: refused in one line, each rule's count said.
  const auto        bare = make(false);
  const std::string message = Refusal([&] { detector->Find(bare, "plan.mha"); });
  ExpectOneLine(message, "plan.mha: no marker", "3 components");
  ExpectOneLine(message, "1 longer than 10 mm", "1 peaking below 3000 HU");
  ExpectOneLine(message, "0 outside [1, 150] mm^3", "1 farther than 60 mm from the isocenter");
  detector->SetMaximumLengthMm(0.0);
  ExpectOneLine(Refusal([&] { detector->Find(ct, "plan.mha"); }), "plan.mha", "marker rules");
}

TEST(CTMarkerDetector, ListsInOneLinePerRefusal)
{
  const std::string good =
    WriteText("good.csv", "x,y,z\n# seeds from the plan\n1.5, -2, 3e1\n\n-4,5.25,-6 # the apex\r\n7,8,9\n");
  const auto markers = CTMarkerDetector::ReadList(good);
  ASSERT_EQ(markers.size(), 3u);
  EXPECT_EQ(markers[0].position[0], 1.5);
  EXPECT_EQ(markers[0].position[1], -2.0);
  EXPECT_EQ(markers[0].position[2], 30.0);
  EXPECT_EQ(markers[1].position[1], 5.25);
  EXPECT_EQ(markers[2].position[2], 9.0);
  for (const auto & m : markers)
  {
    EXPECT_EQ(m.sizeMm, 0.0);
    EXPECT_EQ(m.volumeMm3, 0.0);
  }
  EXPECT_EQ(CTMarkerDetector::ReadList(WriteText("bare.csv", "1,2,3")).size(), 1u);
  EXPECT_EQ(CTMarkerDetector::ReadList(WriteText("bom.csv",
                                                 "\xEF\xBB\xBF"
                                                 "1,2,3\n"))
              .front()
              .position[0],
            1.0);
  struct Case
  {
    std::string name, text, where, says;
  };
  const std::vector<Case> cases = {
    { "two.csv", "x,y,z\n1,2\n", ":2", "not x,y,z" },
    { "four.csv", "1,2,3\n1,2,3,4\n", ":2", "not x,y,z" },
    { "letters.csv", "1,2,3\na,b,c\n", ":2", "not x,y,z" },
    { "header_late.csv", "# c\n1,2,3\nx,y,z\n", ":3", "not x,y,z" },
    { "nan.csv", "x,y,z\nnan,1,2\n", ":2", "x is not a finite number" },
    { "inf.csv", "1,inf,2\n", ":1", "y is not a finite number" },
    { "empty_field.csv", "1,,2\n", ":1", "not x,y,z" },
    { "only_header.csv", "x,y,z\n# nothing\n", "only_header.csv", "no marker in the list" },
    { "same.csv", "1,2,3\n4,5,6\n1,2,3.001\n", ":3", "same place as line 1" },
  };
  for (const auto & c : cases)
  {
    const std::string path = WriteText(c.name, c.text);
    ExpectOneLine(
      Refusal([&] { CTMarkerDetector::ReadList(path); }), path + (c.where[0] == ':' ? c.where : ""), c.says);
  }
  const std::string empty = WriteText("empty.csv", "");
  EXPECT_NE(Refusal([&] { CTMarkerDetector::ReadList(empty); }).find(empty), std::string::npos);
  const std::string missing = Fresh("missing.csv");
  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadList(missing); }), missing, "no such marker list");
}

namespace
{
void
SetText(gdcm::DataSet & ds, uint16_t group, uint16_t element, const gdcm::VR & vr, std::string value)
{
  if (value.size() % 2 != 0)
  {
    value += ' ';
  }
  gdcm::DataElement e(gdcm::Tag(group, element));
  e.SetVR(vr);
  e.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(e);
}

void
SetSequence(gdcm::DataSet & ds, uint16_t group, uint16_t element, const std::vector<gdcm::DataSet> & items)
{
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems();
  sq->SetLengthToUndefined();
  for (const auto & nested : items)
  {
    gdcm::Item item;
    item.SetVLToUndefined();
    item.SetNestedDataSet(nested);
    sq->AddItem(item);
  }
  gdcm::DataElement e(gdcm::Tag(group, element));
  e.SetVR(gdcm::VR::SQ);
  e.SetValue(*sq);
  e.SetVLToUndefined();
  ds.Replace(e);
}

// One ROI of a test RT Structure Set: its frame and its contours (Contour Geometric Type, x\y\z... text).
struct TestROI
{
  std::string                                      name, frame;
  std::vector<std::pair<std::string, std::string>> contours;
};

// An RT Structure Set written with GDCM, ROI Numbers 1, 2, ...
std::string
WriteStructureSet(const std::string & name, const std::vector<TestROI> & rois)
{
  const std::string path = Fresh(name);
  gdcm::Writer      writer;
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet & ds = writer.GetFile().GetDataSet();
  SetText(ds, 0x0008, 0x0016, gdcm::VR::UI, itk::RTStructureSetFile::SOPClassUID());
  SetText(ds, 0x0008, 0x0018, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.77.28");
  SetText(ds, 0x0008, 0x0060, gdcm::VR::CS, "RTSTRUCT");
  SetText(ds, 0x3006, 0x0002, gdcm::VR::SH, "SEEDS");
  std::vector<gdcm::DataSet> roiItems, contourItems;
  for (std::size_t k = 0; k < rois.size(); ++k)
  {
    gdcm::DataSet item;
    SetText(item, 0x3006, 0x0022, gdcm::VR::IS, std::to_string(k + 1));
    SetText(item, 0x3006, 0x0024, gdcm::VR::UI, rois[k].frame);
    SetText(item, 0x3006, 0x0026, gdcm::VR::LO, rois[k].name);
    roiItems.push_back(item);
    std::vector<gdcm::DataSet> contours;
    for (const auto & c : rois[k].contours)
    {
      gdcm::DataSet contour;
      SetText(contour, 0x3006, 0x0042, gdcm::VR::CS, c.first);
      SetText(contour, 0x3006, 0x0046, gdcm::VR::IS, std::to_string(1));
      SetText(contour, 0x3006, 0x0050, gdcm::VR::DS, c.second);
      contours.push_back(contour);
    }
    gdcm::DataSet roiContour;
    SetSequence(roiContour, 0x3006, 0x0040, contours);
    SetText(roiContour, 0x3006, 0x0084, gdcm::VR::IS, std::to_string(k + 1));
    contourItems.push_back(roiContour);
  }
  SetSequence(ds, 0x3006, 0x0020, roiItems);
  SetSequence(ds, 0x3006, 0x0039, contourItems);
  writer.SetFileName(path.c_str());
  EXPECT_TRUE(writer.Write()) << path;
  return path;
}
} // namespace

TEST(CTMarkerDetector, StructureSetPointsOfInterest)
{
  const std::string frame = "1.2.826.0.1.3680043.2.1125.1";
  const std::string path =
    WriteStructureSet("points.dcm",
                      { { "BODY", frame, { { "CLOSED_PLANAR", "-100\\-80\\0\\100\\-80\\0\\0\\80\\0" } } },
                        { "SEED1", frame, { { "POINT", "1.25\\-2.5\\30" } } },
                        { "SEED2", frame, { { "POINT", "-4\\5.5\\-6" } } },
                        { "SEED3", "", { { "POINT", "7\\8\\9.75" } } } });
  const auto markers = CTMarkerDetector::ReadStructureSetPoints(path, frame);
  ASSERT_EQ(markers.size(), 3u);
  EXPECT_EQ(markers[0].position[0], 1.25);
  EXPECT_EQ(markers[0].position[1], -2.5);
  EXPECT_EQ(markers[0].position[2], 30.0);
  EXPECT_EQ(markers[1].position[1], 5.5);
  EXPECT_EQ(markers[2].position[2], 9.75);
  EXPECT_EQ(markers[2].sizeMm, 0.0);
  EXPECT_EQ(CTMarkerDetector::ReadStructureSetPoints(path, "").size(), 3u); // the CT names no frame
  // The box reading shares the parsing: the body's box is unchanged.
  EXPECT_EQ(itk::RTStructureSetFile::ReadBox(path, "BODY", 0.0, frame).upper[1], 80.0);

  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadStructureSetPoints(path, "1.2.3.9"); }),
                path,
                "point of interest 'SEED1' is of Frame of Reference");
  const std::string none =
    WriteStructureSet("no_points.dcm", { { "BODY", frame, { { "CLOSED_PLANAR", "0\\0\\0\\1\\0\\0\\0\\1\\0" } } } });
  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadStructureSetPoints(none, frame); }), none, "no point of interest");
  const std::string same = WriteStructureSet(
    "same_points.dcm", { { "A", frame, { { "POINT", "1\\2\\3" } } }, { "B", frame, { { "POINT", "1\\2\\3" } } } });
  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadStructureSetPoints(same, frame); }), same, "same place");
  const std::string bad = WriteStructureSet("bad_points.dcm", { { "A", frame, { { "POINT", "1\\2\\x" } } } });
  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadStructureSetPoints(bad, frame); }), bad, "not a number");
  const std::string text = WriteText("not_dicom.dcm", "1,2,3\n");
  ExpectOneLine(Refusal([&] { CTMarkerDetector::ReadStructureSetPoints(text, frame); }), text, "not a DICOM file");
}

namespace
{
ProjectionGeometry::Pointer
View(double gantry, unsigned int n)
{
  PointType iso;
  iso.Fill(0.0);
  return ProjectionGeometry::FromConventional(
    1000, 1500, gantry, iso, { { n, n } }, ProjectionGeometry::SpacingType(1.6 * 256.0 / n));
}

// The line integrals of `ct` on the n x n view `gantry` as a detector integrates them over its pixels: rays on a
// grid 1024 / n times finer, block means of those (a seed 1 mm wide is thinner than a pixel; one ray a pixel would
// alias it).
DRRType::Pointer
LineIntegrals(const VolumeType * ct, double gantry, unsigned int n)
{
  const unsigned int factor = std::max(1u, 1024u / n);
  using FilterType = itk::RayCastDRRImageFilter<VolumeType, DRRType>;
  auto filter = FilterType::New();
  filter->SetInput(ct);
  const auto fineView = View(gantry, n * factor); // the filter keeps a plain pointer
  filter->SetGeometry(fineView);
  filter->SetNumberOfThreads(2);
  filter->ConvertHUToAttenuationOn();
  filter->Update();
  const DRRType * fine = filter->GetOutput();
  auto            coarse = DRRType::New();
  View(gantry, n)->SetDetectorGridOf(coarse.GetPointer());
  coarse->SetRegions(coarse->GetLargestPossibleRegion());
  coarse->Allocate();
  const unsigned int nf = n * factor;
  for (unsigned int j = 0; j < n; ++j)
  {
    for (unsigned int i = 0; i < n; ++i)
    {
      double sum = 0.0;
      for (unsigned int b = 0; b < factor; ++b)
      {
        for (unsigned int a = 0; a < factor; ++a)
        {
          sum += fine->GetBufferPointer()[(j * factor + b) * nf + i * factor + a];
        }
      }
      coarse->GetBufferPointer()[j * n + i] = static_cast<float>(sum / (factor * factor));
    }
  }
  return coarse;
}

// The collimator mask as the registration finds it: line integrals (I0 estimated) then CollimatorMaskImageFilter.
MaskType::Pointer
CollimatorMask(const DRRType * intensities, DRRType::Pointer & lineIntegrals)
{
  auto convert = itk::RadiographToLineIntegralImageFilter<DRRType>::New();
  convert->SetInput(intensities);
  convert->Update();
  lineIntegrals = convert->GetOutput();
  auto collimator = itk::CollimatorMaskImageFilter<DRRType, MaskType>::New();
  collimator->SetInput(lineIntegrals);
  collimator->Update();
  return collimator->GetOutput();
}

// Each seed's projection matched by one detection within `tolerance` pixels; every other detection (noise
// maxima) weaker than `noiseStrength` and than every seed, so that the strongest come first; the largest error in
// `worst`, the weakest seed and the strongest other detection in `weakest` and `strongestOther`.
void
ExpectSeedsFound(const std::vector<RadiographMarker> & found, const std::vector<std::array<double, 2>> & truth,
                 double tolerance, double noiseStrength, const std::string & what, double & worst, double & weakest,
                 double & strongestOther)
{
  double seedMinimum = std::numeric_limits<double>::infinity();
  for (const auto & t : truth)
  {
    double best = std::numeric_limits<double>::infinity(), strength = 0.0;
    for (const auto & f : found)
    {
      if (std::hypot(f.i - t[0], f.j - t[1]) < best)
      {
        best = std::hypot(f.i - t[0], f.j - t[1]);
        strength = f.strength;
      }
    }
    EXPECT_LT(best, tolerance) << what << ": seed projected at (" << t[0] << ", " << t[1] << ")";
    worst = std::max(worst, best);
    seedMinimum = std::min(seedMinimum, strength);
  }
  weakest = std::min(weakest, seedMinimum);
  for (const auto & f : found)
  {
    double best = std::numeric_limits<double>::infinity();
    for (const auto & t : truth)
    {
      best = std::min(best, std::hypot(f.i - t[0], f.j - t[1]));
    }
    if (best > 2.0)
    {
      strongestOther = std::max(strongestOther, f.strength);
      EXPECT_LT(f.strength, noiseStrength) << what << ": a detection at (" << f.i << ", " << f.j << ")";
      EXPECT_LT(f.strength, seedMinimum) << what << ": a detection at (" << f.i << ", " << f.j << ")";
    }
  }
}

// The projections of `seeds` on the view `g` (fractional pixels).
std::vector<std::array<double, 2>>
Projections(const std::vector<lfdrr::GoldSeed> & seeds, const ProjectionGeometry & g)
{
  std::vector<std::array<double, 2>> ij;
  for (const auto & s : seeds)
  {
    std::array<double, 2> p{ { 0.0, 0.0 } };
    EXPECT_TRUE(g.ProjectToPixel(s.centre, p));
    ij.push_back(p);
  }
  return ij;
}

// FourSeeds() of the first seed from 28 on whose projections lie three projected seed lengths apart in both views
// (0 and 90 degrees): seeds that overlap on a view are the pairing's problem, not the detector's.
std::vector<lfdrr::GoldSeed>
SeedsApartOnBothViews()
{
  for (std::uint64_t seed = 28;; ++seed)
  {
    const auto seeds = FourSeeds(seed);
    bool       apart = true;
    for (const double gantry : { 0.0, 90.0 })
    {
      const auto   g = View(gantry, 256);
      const auto   ij = Projections(seeds, *g);
      const double size = RadiographMarkerDetector::ProjectedSizePixels(*g, 3.0);
      for (std::size_t a = 0; a < ij.size(); ++a)
      {
        for (std::size_t b = a + 1; b < ij.size(); ++b)
        {
          apart = apart && std::hypot(ij[a][0] - ij[b][0], ij[a][1] - ij[b][1]) > 3.0 * size;
        }
      }
    }
    if (apart)
    {
      return seeds;
    }
  }
}
} // namespace

TEST(RadiographMarkerDetector, ProjectedSeedsFoundWithinAThirdOfAPixelNoEdgesCornersOrCollimator)
{
  const auto ct = Body(Identity());
  const auto seeded = lfdrr::SeedCT(ct, SeedsApartOnBothViews());
  for (const unsigned int n : { 256u, 512u })
  {
    for (const double gantry : { 0.0, 90.0 })
    {
      const auto        g = View(gantry, n);
      const auto        truth = Projections(seeded.anatomySeeds, *g);
      const std::string view = std::to_string(n) + "^2, gantry " + std::to_string(static_cast<int>(gantry));
      const auto        p = LineIntegrals(seeded.anatomy, gantry, n);
      // Tolerances: each seed within 0.35 pixel of its projection (measured: 0.32 at worst, a seed beside the spine),
      // noiseless line integrals and through the detector
      // model alike; at the default 4 noises a few noise maxima pass (a 4-sigma threshold over 65536 pixels), all
      // weaker than 6 noises and than every seed; at 6 noises the seeds alone. Bone edges, the cube's and the
      // body's corners and the collimator give nothing.
      double worst = 0.0, weakest = std::numeric_limits<double>::infinity(), other = 0.0;
      ExpectSeedsFound(RadiographMarkerDetector::Detect(p, *g, 3.0, true),
                       truth,
                       0.35,
                       6.0,
                       view + ", line integrals",
                       worst,
                       weakest,
                       other);
      EXPECT_EQ(other, 0.0) << view << ": a noiseless DRR has no noise maxima";
      std::cout << view << ", line integrals: worst " << worst << " px, weakest seed " << weakest << std::endl;
      worst = 0.0;
      weakest = std::numeric_limits<double>::infinity();
      lfdrr::DetectorModel model;
      model.couchTop = lfdrr::CouchTopBelow(ct);
      for (std::uint64_t noise = 1; noise <= 3; ++noise)
      {
        const auto        intensities = lfdrr::SimulateDetector(p, *g, model, 1000 * n + 10 * gantry + noise);
        DRRType::Pointer  converted;
        const auto        mask = CollimatorMask(intensities, converted);
        const std::string at = view + ", noise " + std::to_string(noise);
        const auto        found = RadiographMarkerDetector::Detect(intensities, *g, 3.0, false, mask);
        ExpectSeedsFound(found, truth, 0.35, 6.0, at + ", detector intensities", worst, weakest, other);
        ExpectSeedsFound(RadiographMarkerDetector::Detect(converted, *g, 3.0, true, mask),
                         truth,
                         0.35,
                         6.0,
                         at + ", detector as line integrals",
                         worst,
                         weakest,
                         other);
        EXPECT_EQ(RadiographMarkerDetector::Detect(intensities, *g, 3.0, false, mask, 6.0).size(), truth.size())
          << at << ": at 6 noises, the seeds alone";
        // Deterministic, whatever the thread count.
        const auto threads = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
        itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
        const auto serial = RadiographMarkerDetector::Detect(intensities, *g, 3.0, false, mask);
        itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
        ASSERT_EQ(serial.size(), found.size()) << at;
        for (std::size_t k = 0; k < found.size(); ++k)
        {
          EXPECT_EQ(serial[k].i, found[k].i) << at;
          EXPECT_EQ(serial[k].j, found[k].j) << at;
          EXPECT_EQ(serial[k].strength, found[k].strength) << at;
        }
      }
      std::cout << view << ", detector model: worst " << worst << " px, weakest seed " << weakest
                << ", strongest other detection " << other << std::endl;
    }
  }
}

TEST(RadiographMarkerDetector, RefusalsAndTimePerRadiograph)
{
  const auto g = View(0.0, 256);
  auto       image = DRRType::New();
  g->SetDetectorGridOf(image.GetPointer());
  image->SetRegions(image->GetLargestPossibleRegion());
  image->Allocate();
  image->FillBuffer(1.0f);
  auto mask = MaskType::New();
  mask->SetRegions(MaskType::SizeType{ { 128, 256 } });
  mask->Allocate();
  mask->FillBuffer(1);
  ExpectOneLine(
    Refusal([&] { RadiographMarkerDetector::Detect(nullptr, *g, 3.0, true); }), "marker detection", "no radiograph");
  ExpectOneLine(Refusal([&] { RadiographMarkerDetector::Detect(image, *View(0.0, 512), 3.0, true); }),
                "marker detection",
                "its geometry's detector 512 x 512");
  ExpectOneLine(Refusal([&] { RadiographMarkerDetector::Detect(image, *g, 3.0, true, mask); }),
                "marker detection",
                "the mask has 128 x 256 pixels");
  ExpectOneLine(Refusal([&] { RadiographMarkerDetector::Detect(image, *g, 3.0, true, nullptr, 0.0); }),
                "marker detection",
                "not a positive number");
  image->FillBuffer(0.0f);
  ExpectOneLine(Refusal([&] { RadiographMarkerDetector::Detect(image, *g, 3.0, false); }),
                "marker detection",
                "no positive intensity");
  EXPECT_TRUE(RadiographMarkerDetector::Detect(image, *g, 3.0, true).empty()) << "a flat image has no marker";

  // The time per radiograph (detector intensities with the collimator mask), 2 threads, docs/BENCHMARKS.md.
  const auto ct = Body(Identity());
  const auto seeded = lfdrr::SeedCT(ct, SeedsApartOnBothViews());
  const auto threads = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(2);
  for (const unsigned int n : { 256u, 512u })
  {
    const auto           view = View(0.0, n);
    lfdrr::DetectorModel model;
    model.couchTop = lfdrr::CouchTopBelow(ct);
    const auto       intensities = lfdrr::SimulateDetector(LineIntegrals(seeded.anatomy, 0.0, n), *view, model, 7);
    DRRType::Pointer converted;
    const auto       collimator = CollimatorMask(intensities, converted);
    const int        runs = 10;
    const auto       start = std::chrono::steady_clock::now();
    std::size_t      found = 0;
    for (int r = 0; r < runs; ++r)
    {
      found += RadiographMarkerDetector::Detect(intensities, *view, 3.0, false, collimator).size();
    }
    const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / runs;
    EXPECT_GE(found, 4u * runs);
    std::cout << "marker detection, " << n << "^2, 2 threads: " << ms << " ms per radiograph" << std::endl;
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
}

TEST(GoldSeedBench, TheMigratedSeedMovesInTheAnatomyAloneAndThePlanningCTSaturates)
{
  const auto             ct = Body(Identity());
  const auto             seeds = FourSeeds(28);
  itk::Vector<double, 3> shift;
  shift[0] = 6.0;
  shift[1] = 0.0;
  shift[2] = 0.0;
  const auto seeded = lfdrr::SeedCT(ct, seeds, 2, shift);
  ASSERT_EQ(seeded.planningSeeds.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k)
  {
    EXPECT_EQ(seeded.planningSeeds[k].centre, seeds[k].centre);
    EXPECT_EQ(seeded.anatomySeeds[k].centre, k == 2 ? seeds[k].centre + shift : seeds[k].centre);
  }
  const float * planning = seeded.planning->GetBufferPointer();
  const float * anatomy = seeded.anatomy->GetBufferPointer();
  const auto    n = seeded.planning->GetBufferedRegion().GetNumberOfPixels();
  EXPECT_EQ(*std::max_element(planning, planning + n), 3071.0f) << "the planning CT saturates";
  EXPECT_GT(*std::max_element(anatomy, anatomy + n), 0.5 * lfdrr::GoldRadiographHU) << "gold in the anatomy";
  // Each CT's seeds where it has them (the detector is the CT's; 0.2 mm as above).
  for (const bool treatment : { false, true })
  {
    const auto markers = CTMarkerDetector::Detect(treatment ? seeded.anatomy : seeded.planning, "bench");
    ASSERT_EQ(markers.size(), 4u);
    for (const auto & s : treatment ? seeded.anatomySeeds : seeded.planningSeeds)
    {
      EXPECT_LT(Nearest(markers, s.centre).second, 0.2) << (treatment ? "anatomy" : "planning");
    }
  }
}

// Seeds seen side on, their tops flat between two pixels, on a background sloping across them (a seed over the
// spine's or the heart's edge, as on the chest's AP view): line integrals, 256^2 at 1 mm, SAD 1000, SID 1500 (a seed
// 4.5 pixels long, 1.5 wide). Rasterised analytically (8 x 8 samples a pixel): each pixel the mean of a 1 mm x 3 mm
// rod's chord, 1.0 at its axis, over a ramp of 0.06 a pixel. A 3 x 3 Hessian gave these seeds a ratio of 0.1 (the
// threshold was 0.2) and the ramp a drop of 0.07 of the mean 0.33 on one side of the ring; found within 0.3 pixel,
// and nothing else (noiseless).
TEST(RadiographMarkerDetector, SideOnSeedsOnASlopeFound)
{
  PointType iso;
  iso.Fill(0.0);
  const auto g =
    ProjectionGeometry::FromConventional(1000, 1500, 0.0, iso, { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
  auto image = DRRType::New();
  g->SetDetectorGridOf(image.GetPointer());
  image->SetRegions(image->GetLargestPossibleRegion());
  image->Allocate();
  struct Rod
  {
    double i, j, angle, length;
  };
  // Near half a pixel (at exactly half, the noiseless response ties between pixels and has no strict maximum).
  const Rod rods[] = { { 80.46, 80.53, 0.0, 4.5 }, { 170.54, 90.02, 90.0, 4.5 }, { 120.3, 170.6, 20.0, 4.5 } };

  const double width = 1.5, slope = 0.06;
  for (long j = 0; j < 256; ++j)
  {
    for (long i = 0; i < 256; ++i)
    {
      double sum = 0.0;
      for (int b = 0; b < 8; ++b)
      {
        for (int a = 0; a < 8; ++a)
        {
          const double x = i - 0.5 + (a + 0.5) / 8.0, y = j - 0.5 + (b + 0.5) / 8.0;
          for (const auto & rod : rods)
          {
            const double c = std::cos(rod.angle * M_PI / 180.0), s = std::sin(rod.angle * M_PI / 180.0);
            const double along = c * (x - rod.i) + s * (y - rod.j), across = -s * (x - rod.i) + c * (y - rod.j);
            if (std::abs(along) <= 0.5 * rod.length && std::abs(across) < 0.5 * width)
            {
              sum += std::sqrt(1.0 - 4.0 * across * across / (width * width));
            }
          }
        }
      }
      image->GetBufferPointer()[j * 256 + i] = static_cast<float>(slope * i + sum / 64.0);
    }
  }
  const auto found = RadiographMarkerDetector::Detect(image, *g, 3.0, true);
  for (const auto & f : found)
  {
    std::cout << "side-on seed bench: (" << f.i << ", " << f.j << "), " << f.strength << " noises" << std::endl;
  }
  ASSERT_EQ(found.size(), 3u);
  for (size_t k = 0; k < 3; ++k)
  {
    double nearest = 1e9;
    for (const auto & f : found)
    {
      nearest = std::min(nearest, std::hypot(f.i - rods[k].i, f.j - rods[k].j));
    }
    EXPECT_LT(nearest, 0.3) << "seed " << k;
  }
}

// Seeds seen end on (along the AP beam: a disc 1.5 pixels across, its line integral 0.3 at most, lfdrrSeedProjector.h)
// on a background sloping 0.05 a pixel, as -ln I behind the mediastinum does: across the isolation ring's radius the
// slope rises more than the smoothed seed is high, so the ring's upper side lies above the seed; the ring is a
// plane's, and with the slope taken out every point lies below it (without, none is found). Each found within 0.3
// pixel, nothing else.
TEST(RadiographMarkerDetector, EndOnSeedsOnASteepSlopeFound)
{
  PointType iso;
  iso.Fill(0.0);
  const auto g =
    ProjectionGeometry::FromConventional(1000, 1500, 0.0, iso, { { 256, 256 } }, ProjectionGeometry::SpacingType(1.0));
  auto background = DRRType::New();
  g->SetDetectorGridOf(background.GetPointer());
  background->SetRegions(background->GetLargestPossibleRegion());
  background->Allocate();
  for (long j = 0; j < 256; ++j)
  {
    for (long i = 0; i < 256; ++i)
    {
      background->GetBufferPointer()[j * 256 + i] = static_cast<float>(0.05 * i + 0.02 * j);
    }
  }
  std::vector<lfdrr::GoldSeed> seeds(3);
  const double                 x[3] = { -40.3, 0.2, 30.1 }, z[3] = { 30.2, -0.4, -35.3 };
  for (int k = 0; k < 3; ++k)
  {
    seeds[k].centre[0] = x[k];
    seeds[k].centre[1] = 0.0;
    seeds[k].centre[2] = z[k];
    seeds[k].axis[0] = 0.0;
    seeds[k].axis[1] = 1.0;
    seeds[k].axis[2] = 0.0;
  }
  const auto image = lfdrr::AddSeedLineIntegrals(background, *g, { { 0, 0, 0, 0, 0, 0 } }, seeds, 0.1);
  const auto found = RadiographMarkerDetector::Detect(image, *g, 3.0, true);
  for (const auto & f : found)
  {
    std::cout << "end-on seed bench: (" << f.i << ", " << f.j << "), " << f.strength << " noises" << std::endl;
  }
  const auto truth = Projections(seeds, *g);
  EXPECT_EQ(found.size(), 3u);
  for (const auto & t : truth)
  {
    double nearest = 1e9;
    for (const auto & f : found)
    {
      nearest = std::min(nearest, std::hypot(f.i - t[0], f.j - t[1]));
    }
    EXPECT_LT(nearest, 0.3) << "seed at (" << t[0] << ", " << t[1] << ")";
  }
}
