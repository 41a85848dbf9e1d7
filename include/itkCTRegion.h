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
#ifndef itkCTRegion_h
#define itkCTRegion_h

#include "LightFieldDRRExport.h"
#include "itkImageBase.h"
#include "itkProjectionGeometry.h"

#include <algorithm>
#include <array>
#include <limits>
#include <string>
#include <vector>

namespace itk
{
/** \class CTRegion
 * \brief The part of a CT a DRR or a registration uses: an HU window and a box (world mm).
 *
 * - The window [HUMin, HUMax] (stored values, HU for a CT; both ends included): voxels outside it do not attenuate
 *   (a bone-only DRR with HUMin 200, say). Default: every value.
 * - The box [Box[0], Box[3]] x [Box[1], Box[4]] x [Box[2], Box[5]] (world mm, the CT's frame): the part of the CT
 *   that is registered. A voxel belongs to it when its centre lies inside (faces included). With BoxMode Shadow
 *   (the default) the rays integrate the whole (windowed) CT and the box chooses the pixels compared (its shadow,
 *   ShadowOnDetector()): the radiograph holds what lies in front of and behind the box too, and so does such a
 *   DRR. With BoxMode Inside the rays integrate only the voxels in the box (the voxels outside attenuate nothing):
 *   a DRR of the box alone. Measured on the phantom, two views, a rigid pose (docs/BENCHMARKS.md): Shadow found
 *   the pose to 0.01 mm, Inside stopped 6 mm off (at the range limit), as its DRRs lack the anatomy along the
 *   rays that the radiographs hold.
 *
 * Both are baked into the attenuation volume once, when a ray caster builds it
 * (ExactRayCastInterpolateImageFunction::Initialize): the ray walk has no per-sample test. A light slab records
 * its region in its header and its CT fingerprint (LightSlabGeometry::VerifyCTRegion), so that it is used only
 * with the same region.
 *
 * Refusals (Verify) are one line naming the option: --hu-min/--hu-max (NaN, an empty window: min >= max), --ct-box
 * (NaN, zero size, min above max, or a box that misses the CT's voxels), --box-taper (negative, NaN, without a box
 * in Inside mode, or above half the box's smallest side).
 *
 * \ingroup LightFieldDRR
 */
struct LightFieldDRR_EXPORT CTRegion
{
  enum class BoxModeEnum
  {
    Inside, //!< rays integrate the voxels inside the box only
    Shadow  //!< rays integrate the whole (windowed) CT; the box chooses the pixels compared
  };

  double                HUMin{ -std::numeric_limits<double>::infinity() };
  double                HUMax{ std::numeric_limits<double>::infinity() };
  bool                  HasBox{ false };
  std::array<double, 6> Box{ { 0, 0, 0, 0, 0, 0 } }; //!< x0, y0, z0, x1, y1, z1 (world mm)
  BoxModeEnum           BoxMode{ BoxModeEnum::Shadow };
  /** With BoxMode Inside: the width (mm) over which a voxel's weight falls from 1 to 0 towards each face, inward
   * (smoothstep of the distance to the face over BoxTaper, the three axes' product). 0, the default: every voxel
   * inside weighs 1 (a hard cut). A hard cut through the anatomy draws edges into the DRR that no radiograph holds
   * (the box's faces across the vertebrae and the ribs), and gradient correlation aligns them too: measured on
   * noise-free radiographs of the chest as planned, the vertebrae box's GC optimum lies 0.44 mm from the truth with
   * a hard cut (docs/BENCHMARKS.md). */
  double BoxTaper{ 0.0 };

  /** The margin (detector pixels) added on each side of the box shadow's bounding rectangle: the box moves with
   * the pose during a registration (a few mm at most), and its edge should not cut the structures it holds. */
  static constexpr double ShadowMarginPixels = 8.0;

  /** Whether a window or a box is set. */
  bool
  IsSet() const
  {
    return this->HasWindow() || HasBox;
  }
  bool
  HasWindow() const
  {
    return HUMin != -std::numeric_limits<double>::infinity() || HUMax != std::numeric_limits<double>::infinity();
  }

  /** Throws one line naming the option (--hu-min, --hu-max, --ct-box) for a bad window or box (see the class). */
  void
  Verify() const;
  /** Verify(), and throws unless the box holds the centre of at least one voxel of the CT ("--ct-box ... lies
   * outside the CT ..."). */
  void
  Verify(const ImageBase<3> * ct) const;

  /** Whether a stored voxel value lies in the window. */
  bool
  InWindow(double v) const
  {
    return v >= HUMin && v <= HUMax;
  }
  /** How much the rays integrate the point (world mm), 0 to 1: 1 anywhere without a box or in Shadow mode; with
   * Inside 0 outside the box, 1 inside, less within BoxTaper of a face. */
  double
  Weight(const double p[3]) const
  {
    if (!HasBox || BoxMode == BoxModeEnum::Shadow)
    {
      return 1.0;
    }
    double w = 1.0;
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!(p[d] >= Box[d] && p[d] <= Box[d + 3]))
      {
        return 0.0;
      }
      if (BoxTaper > 0.0)
      {
        const double t = std::min(1.0, std::min(p[d] - Box[d], Box[d + 3] - p[d]) / BoxTaper);
        w *= t * t * (3.0 - 2.0 * t);
      }
    }
    return w;
  }

  /** "x0,y0,z0,x1,y1,z1" to a box; throws "<what>: ..." unless six finite numbers. */
  static std::array<double, 6>
  ParseBox(const std::string & text, const std::string & what = "--ct-box");
  /** "inside" or "shadow"; throws "<what>: ..." otherwise. */
  static BoxModeEnum
  ParseBoxMode(const std::string & text, const std::string & what = "--box-mode");
  static std::string
  BoxModeName(BoxModeEnum mode);

  /** A canonical text of the region, recorded in a slab's header and its CT fingerprint: "" when nothing is set,
   * else e.g. "hu[200,inf] box[-10,-10,-10,10,10,10] inside" (%.17g). FromString() reads it back. */
  std::string
  ToString() const;
  static CTRegion
  FromString(const std::string & text, const std::string & sourceName);
  /** What a message calls the region: "no HU window and no CT box" or "the HU window [200, 3000] and the CT box
   * [...] (inside)". */
  std::string
  Describe() const;

  bool
  operator==(const CTRegion & other) const
  {
    return this->ToString() == other.ToString();
  }
  bool
  operator!=(const CTRegion & other) const
  {
    return !(*this == other);
  }

  /** The box shadow on the view's detector at the identity pose: the 8 corners projected through the source,
   * their bounding rectangle grown by ShadowMarginPixels and clipped to the detector, as a use mask (1 inside;
   * row-major, the detector's size). Every pixel when no box is set. Throws if a corner lies on the source's side
   * of the focal plane (the box reaches the source). */
  std::vector<unsigned char>
  ShadowOnDetector(const ProjectionGeometry & geometry) const;
  /** The bounding rectangle ShadowOnDetector() fills, in pixels: i0, j0, i1, j1 (inclusive), clipped. */
  std::array<long long, 4>
  ShadowRectangle(const ProjectionGeometry & geometry) const;
};
} // namespace itk

#endif
