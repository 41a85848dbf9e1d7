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
#include "itkCTRegion.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace itk
{
namespace
{
std::string
Number(double x)
{
  if (std::isinf(x))
  {
    return x > 0 ? "inf" : "-inf";
  }
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", x);
  return text;
}

// Reads a number of ToString() (inf and -inf included); false if it is none.
bool
ReadNumber(const std::string & text, double & x)
{
  if (text == "inf")
  {
    x = std::numeric_limits<double>::infinity();
    return true;
  }
  if (text == "-inf")
  {
    x = -std::numeric_limits<double>::infinity();
    return true;
  }
  char * end = nullptr;
  x = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(x);
}

std::vector<std::string>
Split(const std::string & text, char separator)
{
  std::vector<std::string> parts;
  std::string              part;
  std::istringstream       in(text);
  while (std::getline(in, part, separator))
  {
    parts.push_back(part);
  }
  if (!text.empty() && text.back() == separator)
  {
    parts.emplace_back();
  }
  return parts;
}
} // namespace

void
CTRegion::Verify() const
{
  if (std::isnan(HUMin))
  {
    lfdrrExceptionMacro("--hu-min: not a number");
  }
  if (std::isnan(HUMax))
  {
    lfdrrExceptionMacro("--hu-max: not a number");
  }
  if (HUMin == std::numeric_limits<double>::infinity())
  {
    lfdrrExceptionMacro("--hu-min: must be finite or absent");
  }
  if (HUMax == -std::numeric_limits<double>::infinity())
  {
    lfdrrExceptionMacro("--hu-max: must be finite or absent");
  }
  if (!(HUMin < HUMax))
  {
    lfdrrExceptionMacro("--hu-min " << HUMin << " / --hu-max " << HUMax
                                    << ": the HU window is empty (the minimum must lie below the maximum)");
  }
  if (HasBox)
  {
    for (unsigned int k = 0; k < 6; ++k)
    {
      if (!std::isfinite(Box[k]))
      {
        lfdrrExceptionMacro("--ct-box: value " << k + 1 << " is not a finite number");
      }
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!(Box[d] < Box[d + 3]))
      {
        lfdrrExceptionMacro("--ct-box: the box has "
                            << (Box[d] == Box[d + 3] ? "zero size" : "its minimum above its maximum") << " along "
                            << "xyz"[d] << " (" << Box[d] << " to " << Box[d + 3] << " mm)");
      }
    }
  }
  if (!(BoxTaper >= 0.0 && std::isfinite(BoxTaper)))
  {
    lfdrrExceptionMacro("--box-taper: must be a finite width of 0 mm or more, not " << BoxTaper);
  }
  if (BoxTaper > 0.0)
  {
    if (!HasBox || BoxMode != BoxModeEnum::Inside)
    {
      lfdrrExceptionMacro("--box-taper: needs a --ct-box with --box-mode inside (the taper weighs the voxels inside)");
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (BoxTaper > 0.5 * (Box[d + 3] - Box[d]))
      {
        lfdrrExceptionMacro("--box-taper: " << BoxTaper << " mm is more than half the box's side along "
                                            << "xyz"[d] << " (" << Box[d + 3] - Box[d] << " mm)");
      }
    }
  }
}

void
CTRegion::Verify(const ImageBase<3> * ct) const
{
  this->Verify();
  if (!HasBox || !ct)
  {
    return;
  }
  // The box must hold a voxel centre: the world box of the voxel centres, then the centres themselves along the
  // box's corners (a box that meets the CT's bounding box but no centre holds nothing).
  const auto & region = ct->GetLargestPossibleRegion();
  const auto & size = region.GetSize();
  double       low[3] = { 1e300, 1e300, 1e300 }, high[3] = { -1e300, -1e300, -1e300 };
  for (unsigned int c = 0; c < 8; ++c)
  {
    ContinuousIndex<double, 3> index;
    for (unsigned int d = 0; d < 3; ++d)
    {
      index[d] = region.GetIndex()[d] + ((c >> d) & 1 ? static_cast<double>(size[d]) - 1.0 : 0.0);
    }
    Point<double, 3> p;
    ct->TransformContinuousIndexToPhysicalPoint(index, p);
    for (unsigned int d = 0; d < 3; ++d)
    {
      low[d] = std::min(low[d], p[d]);
      high[d] = std::max(high[d], p[d]);
    }
  }
  bool overlaps = true;
  for (unsigned int d = 0; d < 3; ++d)
  {
    overlaps = overlaps && Box[d] <= high[d] && Box[d + 3] >= low[d];
  }
  bool holds = false;
  if (overlaps)
  {
    // The index range of the box's corners, then each voxel centre in it (the box is small or the CT axis-aligned).
    long long iLow[3], iHigh[3];
    for (unsigned int d = 0; d < 3; ++d)
    {
      iLow[d] = static_cast<long long>(size[d]);
      iHigh[d] = -1;
    }
    for (unsigned int c = 0; c < 8; ++c)
    {
      Point<double, 3> p;
      for (unsigned int d = 0; d < 3; ++d)
      {
        p[d] = (c >> d) & 1 ? Box[d + 3] : Box[d];
      }
      ContinuousIndex<double, 3> index;
      ct->TransformPhysicalPointToContinuousIndex(p, index);
      for (unsigned int d = 0; d < 3; ++d)
      {
        const double g = index[d] - region.GetIndex()[d];
        iLow[d] = std::min(iLow[d], static_cast<long long>(std::floor(g)));
        iHigh[d] = std::max(iHigh[d], static_cast<long long>(std::ceil(g)));
      }
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      iLow[d] = std::max(iLow[d], 0LL);
      iHigh[d] = std::min(iHigh[d], static_cast<long long>(size[d]) - 1);
    }
    for (long long z = iLow[2]; z <= iHigh[2] && !holds; ++z)
    {
      for (long long y = iLow[1]; y <= iHigh[1] && !holds; ++y)
      {
        for (long long x = iLow[0]; x <= iHigh[0] && !holds; ++x)
        {
          Index<3> index;
          index[0] = region.GetIndex()[0] + x;
          index[1] = region.GetIndex()[1] + y;
          index[2] = region.GetIndex()[2] + z;
          Point<double, 3> p;
          ct->TransformIndexToPhysicalPoint(index, p);
          const double q[3] = { p[0], p[1], p[2] };
          holds =
            q[0] >= Box[0] && q[0] <= Box[3] && q[1] >= Box[1] && q[1] <= Box[4] && q[2] >= Box[2] && q[2] <= Box[5];
        }
      }
    }
  }
  if (!holds)
  {
    lfdrrExceptionMacro("--ct-box " << Number(Box[0]) << "," << Number(Box[1]) << "," << Number(Box[2]) << ","
                                    << Number(Box[3]) << "," << Number(Box[4]) << "," << Number(Box[5])
                                    << ": the box lies outside the CT (its voxel centres span " << low[0] << " to "
                                    << high[0] << ", " << low[1] << " to " << high[1] << ", " << low[2] << " to "
                                    << high[2] << " mm) and holds no voxel");
  }
}

std::array<double, 6>
CTRegion::ParseBox(const std::string & text, const std::string & what)
{
  const auto parts = Split(text, ',');
  if (parts.size() != 6)
  {
    lfdrrExceptionMacro(what << " '" << text << "': expected six numbers x0,y0,z0,x1,y1,z1 (mm)");
  }
  std::array<double, 6> box{};
  for (unsigned int k = 0; k < 6; ++k)
  {
    if (!ReadNumber(parts[k], box[k]) || std::isinf(box[k]))
    {
      lfdrrExceptionMacro(what << " '" << text << "': value " << k + 1 << " ('" << parts[k]
                               << "') is not a finite number");
    }
  }
  return box;
}

CTRegion::BoxModeEnum
CTRegion::ParseBoxMode(const std::string & text, const std::string & what)
{
  if (text == "inside")
  {
    return BoxModeEnum::Inside;
  }
  if (text == "shadow")
  {
    return BoxModeEnum::Shadow;
  }
  lfdrrExceptionMacro(what << " '" << text << "': expected inside or shadow");
}

std::string
CTRegion::BoxModeName(BoxModeEnum mode)
{
  return mode == BoxModeEnum::Shadow ? "shadow" : "inside";
}

std::string
CTRegion::ToString() const
{
  std::string text;
  if (this->HasWindow())
  {
    text = "hu[" + Number(HUMin) + "," + Number(HUMax) + "]";
  }
  if (HasBox)
  {
    text += std::string(text.empty() ? "" : " ") + "box[" + Number(Box[0]);
    for (unsigned int k = 1; k < 6; ++k)
    {
      text += "," + Number(Box[k]);
    }
    text += "] " + BoxModeName(BoxMode);
    if (BoxTaper > 0.0)
    {
      text += " taper[" + Number(BoxTaper) + "]";
    }
  }
  return text;
}

CTRegion
CTRegion::FromString(const std::string & text, const std::string & sourceName)
{
  CTRegion region;
  auto     fail = [&]() { lfdrrExceptionMacro(sourceName << ": unreadable CT region '" << text << "'"); };
  for (const auto & word : Split(text, ' '))
  {
    if (word.empty())
    {
      continue;
    }
    const auto open = word.find('['), close = word.find(']');
    if (word == "inside" || word == "shadow")
    {
      region.BoxMode = ParseBoxMode(word);
      continue;
    }
    if (open == std::string::npos || close != word.size() - 1)
    {
      fail();
    }
    const auto values = Split(word.substr(open + 1, close - open - 1), ',');
    const auto key = word.substr(0, open);
    if (key == "hu" && values.size() == 2)
    {
      if (!ReadNumber(values[0], region.HUMin) || !ReadNumber(values[1], region.HUMax))
      {
        fail();
      }
    }
    else if (key == "taper" && values.size() == 1)
    {
      if (!ReadNumber(values[0], region.BoxTaper))
      {
        fail();
      }
    }
    else if (key == "box" && values.size() == 6)
    {
      region.HasBox = true;
      for (unsigned int k = 0; k < 6; ++k)
      {
        if (!ReadNumber(values[k], region.Box[k]))
        {
          fail();
        }
      }
    }
    else
    {
      fail();
    }
  }
  try
  {
    region.Verify();
  }
  catch (const ExceptionObject &)
  {
    fail();
  }
  return region;
}

std::string
CTRegion::Describe() const
{
  std::ostringstream out;
  if (this->HasWindow())
  {
    out << "the HU window [" << Number(HUMin) << ", " << Number(HUMax) << "]";
  }
  else
  {
    out << "no HU window";
  }
  if (HasBox)
  {
    out << " and the CT box [" << Number(Box[0]) << ", " << Number(Box[1]) << ", " << Number(Box[2]) << "; "
        << Number(Box[3]) << ", " << Number(Box[4]) << ", " << Number(Box[5]) << "] mm (" << BoxModeName(BoxMode)
        << (BoxTaper > 0.0 ? ", tapered over " + Number(BoxTaper) + " mm" : std::string()) << ")";
  }
  else
  {
    out << " and no CT box";
  }
  return out.str();
}

std::array<long long, 4>
CTRegion::ShadowRectangle(const ProjectionGeometry & geometry) const
{
  const auto & n = geometry.GetDetectorSize();
  if (!HasBox)
  {
    return { { 0, 0, static_cast<long long>(n[0]) - 1, static_cast<long long>(n[1]) - 1 } };
  }
  const auto   source = geometry.GetSourcePoint();
  const auto   origin = geometry.GetDetectorOrigin();
  const auto   normal = geometry.GetDetectorNormal();
  const auto & u = geometry.GetDetectorU();
  const auto & v = geometry.GetDetectorV();
  const auto & spacing = geometry.GetDetectorSpacing();
  const double plane = (origin - source) * normal; // the detector's distance along its normal
  double       iLow = 1e300, iHigh = -1e300, jLow = 1e300, jHigh = -1e300;
  for (unsigned int c = 0; c < 8; ++c)
  {
    ProjectionGeometry::PointType p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = (c >> d) & 1 ? Box[d + 3] : Box[d];
    }
    const auto   ray = p - source;
    const double depth = ray * normal;
    if (!(depth * plane > 0.0))
    {
      lfdrrExceptionMacro("--ct-box: corner ("
                          << p[0] << ", " << p[1] << ", " << p[2]
                          << ") mm lies on the source's plane or behind it: the box has no shadow");
    }
    const auto   hit = source + ray * (plane / depth);
    const auto   offset = hit - origin;
    const double i = (offset * u) / spacing[0];
    const double j = (offset * v) / spacing[1];
    iLow = std::min(iLow, i);
    iHigh = std::max(iHigh, i);
    jLow = std::min(jLow, j);
    jHigh = std::max(jHigh, j);
  }
  // Pixel k covers [k - 1/2, k + 1/2): every pixel the rectangle touches, then the margin.
  const auto clip = [](double x, long long top) {
    return std::min(std::max(static_cast<long long>(std::floor(x)), -1LL), top + 1);
  };
  const long long i0 = clip(iLow + 0.5 - ShadowMarginPixels, static_cast<long long>(n[0]) - 1);
  const long long i1 = clip(iHigh + 0.5 + ShadowMarginPixels, static_cast<long long>(n[0]) - 1);
  const long long j0 = clip(jLow + 0.5 - ShadowMarginPixels, static_cast<long long>(n[1]) - 1);
  const long long j1 = clip(jHigh + 0.5 + ShadowMarginPixels, static_cast<long long>(n[1]) - 1);
  return { { std::max(i0, 0LL),
             std::max(j0, 0LL),
             std::min(i1, static_cast<long long>(n[0]) - 1),
             std::min(j1, static_cast<long long>(n[1]) - 1) } };
}

std::vector<unsigned char>
CTRegion::ShadowOnDetector(const ProjectionGeometry & geometry) const
{
  const auto &               n = geometry.GetDetectorSize();
  std::vector<unsigned char> use(n[0] * n[1], HasBox ? 0 : 1);
  if (!HasBox)
  {
    return use;
  }
  const auto r = this->ShadowRectangle(geometry);
  for (long long j = r[1]; j <= r[3]; ++j)
  {
    for (long long i = r[0]; i <= r[2]; ++i)
    {
      use[static_cast<std::size_t>(j) * n[0] + static_cast<std::size_t>(i)] = 1;
    }
  }
  return use;
}
} // namespace itk
