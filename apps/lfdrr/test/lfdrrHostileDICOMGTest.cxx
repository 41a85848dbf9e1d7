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
// Damaged DICOM files against every lfdrr reader of DICOM (docs/RELIABILITY.md, "DICOM files"): each run must
// exit 1 (not be ended by a signal, as GDCM's assertions ended it), print one line naming the file and the
// problem, and leave the folder as it was.
#include "lfdrrCommandLineTest.h"

#include <filesystem>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <unistd.h>

using namespace lfdrr_test;

namespace
{
class HostileDICOM : public CommandLine
{
protected:
  std::vector<char> good;

  void
  SetUp() override
  {
    CommandLine::SetUp();
    MakePhantomAndGeometry();
    ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o good.dcm").status, 0);
    ASSERT_EQ(Run("drr --ct ct.mha --geometry g.json -o pr.mha").status, 0);
    std::ifstream in(dir + "/good.dcm", std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    ASSERT_GT(good.size(), 1500u);
  }

  void
  Write(const std::string & name, const std::vector<char> & bytes) const
  {
    std::ofstream out(dir + "/" + name, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  // good.dcm cut to `length` bytes.
  std::vector<char>
  Cut(std::size_t length) const
  {
    return std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(length));
  }
};

// The damaged files, each with what its message must say.
struct Damaged
{
  std::string name, problem;
};
} // namespace

TEST_F(HostileDICOM, EveryReaderRefusesADamagedFileInOneLine)
{
  const std::size_t pixels = 2 * 32 * 24; // the Pixel Data of a 32x24 RT Image, its last element
  std::vector<char> claims = good;        // Rows and Columns claimed 16384 x 16384 in a 3 KB file
  const uint16_t    huge = 16384;
  std::size_t       patched = 0;
  for (std::size_t k = 0; k + 10 <= claims.size() - pixels; ++k)
  {
    // Rows (0028,0010) and Columns (0028,0011), explicit VR "US", length 2.
    if (std::memcmp(&claims[k], "\x28\x00\x10\x00US\x02\x00", 8) == 0 ||
        std::memcmp(&claims[k], "\x28\x00\x11\x00US\x02\x00", 8) == 0)
    {
      std::memcpy(&claims[k + 8], &huge, 2);
      ++patched;
    }
  }
  ASSERT_EQ(patched, 2u);
  Write("cut132.dcm", Cut(132));
  Write("cut200.dcm", Cut(200));
  Write("cut400.dcm", Cut(400));
  Write("cutpixels.dcm", Cut(good.size() - pixels / 2));
  Write("huge.dcm", claims);
  const std::vector<Damaged> files = {
    { "cut132.dcm", "File Meta Information Group Length (0002,0000) is cut" },
    { "cut200.dcm", "(cut?)" },
    { "cut400.dcm", "(cut?)" },
    { "cutpixels.dcm", "Pixel Data (7fe0,0010) is 1536 bytes long but the file holds only 768" },
    { "huge.dcm",
      "Pixel Data (7fe0,0010) holds 1536 bytes, but Rows x Columns x Samples per Pixel x Bits Allocated / "
      "8 = 16384 x 16384 x 1 x 2 = 536870912 bytes" },
  };
  // The good file passes where the damaged ones are refused, so the refusals are the damage's.
  ASSERT_EQ(Run("geometry --from-dicom good.dcm -o from.json").status, 0);
  std::remove((dir + "/from.json").c_str());
  for (const auto & f : files)
  {
    ExpectRefused("geometry --from-dicom " + f.name + " -o out.json", f.name, f.problem);
    ExpectRefused("register --ct ct.mha -o out.json --xray " + f.name, f.name, f.problem);
    ExpectRefused("register --ct ct.mha --xray pr.mha -o out.json --geometry " + f.name, f.name, f.problem);
    ExpectRefused("register --ct ct.mha --xray good.dcm -o out.json --mask " + f.name, f.name, f.problem);
  }
}

TEST_F(HostileDICOM, ASeriesFolderWithOneSliceCutIsRefused)
{
  // Three slices of the test CT series (implicit VR little endian, 512 x 512), then the middle one cut.
  const std::string source = DataDir() + "/chest_ct_dicom";
  if (!Exists(source + "/00-slice070.dcm"))
  {
    GTEST_SKIP() << "no test CT series at " << source;
  }
  std::filesystem::create_directory(dir + "/series");
  for (const char * name : { "00-slice070.dcm", "00-slice071.dcm", "00-slice072.dcm" })
  {
    std::filesystem::copy_file(source + "/" + name, dir + "/series/" + name);
  }
  // A geometry whose isocenter lies inside these three slices (the folder's centre).
  ASSERT_EQ(Run("geometry --sad 1000 --sid 1500 --detector 32x24 --spacing 8 --ct series -o gs.json").status, 0);
  const auto r = Run("drr --ct series --geometry gs.json -o whole.mha");
  ASSERT_EQ(r.status, 0) << r.err;
  std::remove((dir + "/whole.mha").c_str());
  const std::string slice = dir + "/series/00-slice071.dcm";
  ASSERT_EQ(::truncate(slice.c_str(), 300000), 0); // about half of its 512 x 512 x 2 bytes of pixels
  ExpectRefused("drr --ct series --geometry gs.json -o out.mha",
                "series/00-slice071.dcm",
                "Pixel Data (7fe0,0010) is 524288 bytes long but the file holds only");
  ExpectRefused("drr --ct series/00-slice071.dcm --geometry gs.json -o out.mha",
                "series/00-slice071.dcm",
                "Pixel Data (7fe0,0010) is 524288 bytes long but the file holds only");
  ASSERT_EQ(::truncate(slice.c_str(), 200), 0);
  ExpectRefused("drr --ct series --geometry gs.json -o out.mha", "series/00-slice071.dcm", "(cut?)");
}
