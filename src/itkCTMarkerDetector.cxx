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
#include "itkCTMarkerDetector.h"
#include "itkCTRegion.h"
#include "itkImageFileChecks.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRTStructureSetFile.h"
#include "itkSymmetricEigenAnalysis.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace itk
{
namespace
{
// The markers in a deterministic order: by z, then y, then x of their positions.
void
SortByZYX(std::vector<CTMarker> & markers)
{
  std::stable_sort(markers.begin(), markers.end(), [](const CTMarker & a, const CTMarker & b) {
    for (int d = 2; d >= 0; --d)
    {
      if (a.position[d] != b.position[d])
      {
        return a.position[d] < b.position[d];
      }
    }
    return false;
  });
}

std::string
Describe(const Point<double, 3> & p)
{
  std::ostringstream s;
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

std::string
Trimmed(const std::string & s)
{
  const std::size_t first = s.find_first_not_of(" \t\r");
  const std::size_t last = s.find_last_not_of(" \t\r");
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}

// Whether `text` is one number (strtod's whole text); its value in `v`.
bool
ParseNumber(const std::string & text, double & v)
{
  const std::string s = Trimmed(text);
  if (s.empty())
  {
    return false;
  }
  char * stop = nullptr;
  v = std::strtod(s.c_str(), &stop);
  return *stop == '\0';
}

// What one component accumulates, in index order.
struct Component
{
  std::size_t         count{ 0 };
  double              weight{ 0.0 };
  double              weighted[3]{ 0.0, 0.0, 0.0 };
  std::vector<double> centres; // x, y, z of each voxel centre (world mm)
};
} // namespace

const double CTMarkerDetector::DefaultMaximumLengthMm = 10.0;
const double CTMarkerDetector::DefaultMinimumPeakHU = 3000.0;
const double CTMarkerDetector::DefaultMaximumDistanceMm = 60.0;

CTMarkerDetector::CTMarkerDetector()
{
  m_Isocenter.Fill(0.0);
}

void
CTMarkerDetector::SetBox(const BoxType & box)
{
  if (!m_HasBox || m_Box != box)
  {
    m_HasBox = true;
    m_Box = box;
    this->Modified();
  }
}

void
CTMarkerDetector::RemoveBox()
{
  if (m_HasBox)
  {
    m_HasBox = false;
    this->Modified();
  }
}

void
CTMarkerDetector::SetIsocenter(const PointType & isocenter)
{
  if (!m_HasIsocenter || m_Isocenter != isocenter)
  {
    m_HasIsocenter = true;
    m_Isocenter = isocenter;
    this->Modified();
  }
}

void
CTMarkerDetector::RemoveIsocenter()
{
  if (m_HasIsocenter)
  {
    m_HasIsocenter = false;
    this->Modified();
  }
}

void
CTMarkerDetector::SetRegistrationRegion(const CTRegion & region, const PointType & isocenter)
{
  this->SetIsocenter(isocenter);
  if (region.HasBox)
  {
    this->SetBox(region.Box);
  }
  else
  {
    this->RemoveBox();
  }
}

namespace
{
using LabelType = Image<unsigned int, 3>;

// Every component of the voxels at or above `thresholdHU`, component k labelled k + 1 in `labelsOut` where given.
std::vector<CTMarker>
Measure(const CTMarkerDetector::ImageType * ct, double thresholdHU, LabelType::Pointer * labelsOut)
{
  // The 26-connected components (a thin oblique seed stays one) of the voxels at or above the threshold, labelled
  // 1, 2, ... in the index order of their first voxel, by a flood fill: ITK 5.2's ConnectedComponentImageFilter sets
  // its line offsets up on an image without a buffer (ScanlineFilterCommon), undefined behaviour UBSan stops at.
  const auto &      region = ct->GetBufferedRegion();
  const std::size_t nx = region.GetSize(0), ny = region.GetSize(1), nz = region.GetSize(2);
  auto              labelImage = LabelType::New();
  labelImage->CopyInformation(ct);
  labelImage->SetRegions(region);
  labelImage->Allocate(true);
  unsigned int * label = labelImage->GetBufferPointer();
  const float *  value = ct->GetBufferPointer();
  const auto     lower = static_cast<float>(thresholdHU);
  const auto inside = [&](std::size_t k) { return value[k] >= lower && value[k] <= std::numeric_limits<float>::max(); };
  std::size_t              n = 0;
  std::vector<std::size_t> stack;
  for (std::size_t k = 0; k < nx * ny * nz; ++k)
  {
    if (label[k] != 0 || !inside(k))
    {
      continue;
    }
    label[k] = static_cast<unsigned int>(++n);
    stack.push_back(k);
    while (!stack.empty())
    {
      const std::size_t c = stack.back();
      stack.pop_back();
      const std::size_t x = c % nx, y = (c / nx) % ny, z = c / (nx * ny);
      for (std::size_t zz = z > 0 ? z - 1 : 0; zz <= std::min(z + 1, nz - 1); ++zz)
      {
        for (std::size_t yy = y > 0 ? y - 1 : 0; yy <= std::min(y + 1, ny - 1); ++yy)
        {
          for (std::size_t xx = x > 0 ? x - 1 : 0; xx <= std::min(x + 1, nx - 1); ++xx)
          {
            const std::size_t o = (zz * ny + yy) * nx + xx;
            if (label[o] == 0 && inside(o))
            {
              label[o] = static_cast<unsigned int>(n);
              stack.push_back(o);
            }
          }
        }
      }
    }
  }
  const LabelType * labels = labelImage;

  // Sums in index order (one thread): the same bits on every machine.
  std::vector<Component>                       parts(n + 1);
  std::vector<double>                          peaks(n + 1, -std::numeric_limits<double>::infinity());
  ImageRegionConstIteratorWithIndex<LabelType> it(labels, labels->GetBufferedRegion());
  const float *                                hu = ct->GetBufferPointer();
  for (; !it.IsAtEnd(); ++it)
  {
    const unsigned int label = it.Get();
    if (label == 0)
    {
      continue;
    }
    const auto &     index = it.GetIndex();
    const double     value = hu[ct->ComputeOffset(index)];
    const double     w = value - thresholdHU + 1.0;
    Component &      c = parts[label];
    Point<double, 3> p;
    ct->TransformIndexToPhysicalPoint(index, p);
    ++c.count;
    c.weight += w;
    peaks[label] = std::max(peaks[label], value);
    for (unsigned int d = 0; d < 3; ++d)
    {
      c.weighted[d] += w * p[d];
      c.centres.push_back(p[d]);
    }
  }

  const auto &          spacing = ct->GetSpacing();
  const auto &          direction = ct->GetDirection();
  const double          voxelVolume = spacing[0] * spacing[1] * spacing[2];
  std::vector<CTMarker> components;
  for (std::size_t label = 1; label <= n; ++label)
  {
    const Component & c = parts[label];
    CTMarker          marker;
    for (unsigned int d = 0; d < 3; ++d)
    {
      marker.position[d] = c.weighted[d] / c.weight;
    }
    marker.volumeMm3 = c.count * voxelVolume;
    marker.voxels = c.count;
    marker.peakHU = peaks[label];
    // The size: the extent of the voxels along the principal axis of their centres, each voxel counting its own
    // extent along that axis (so that a single voxel measures its own width).
    Matrix<double, 3, 3> covariance;
    covariance.Fill(0.0);
    double mean[3] = { 0.0, 0.0, 0.0 };
    for (std::size_t k = 0; k < c.count; ++k)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        mean[d] += c.centres[3 * k + d] / c.count;
      }
    }
    for (std::size_t k = 0; k < c.count; ++k)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        for (unsigned int b = 0; b < 3; ++b)
        {
          covariance[a][b] += (c.centres[3 * k + a] - mean[a]) * (c.centres[3 * k + b] - mean[b]);
        }
      }
    }
    Vector<double, 3>                                                                     eigenvalues(0.0);
    Matrix<double, 3, 3>                                                                  eigenvectors;
    SymmetricEigenAnalysis<Matrix<double, 3, 3>, Vector<double, 3>, Matrix<double, 3, 3>> eigen(3);
    eigen.SetOrderEigenValues(true);
    eigen.ComputeEigenValuesAndVectors(covariance, eigenvalues, eigenvectors);
    double axis[3] = { eigenvectors[2][0], eigenvectors[2][1], eigenvectors[2][2] }; // the largest eigenvalue's
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = 0; k < c.count; ++k)
    {
      double t = 0.0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        t += axis[d] * c.centres[3 * k + d];
      }
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    double voxelExtent = 0.0; // a voxel's width along the axis: sum over its edges of |axis . edge|
    for (unsigned int e = 0; e < 3; ++e)
    {
      double along = 0.0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        along += axis[d] * direction[d][e] * spacing[e];
      }
      voxelExtent += std::abs(along);
    }
    marker.sizeMm = hi - lo + voxelExtent;
    components.push_back(marker);
  }
  if (labelsOut)
  {
    *labelsOut = labelImage;
  }
  return components;
}

// The centroid of each marker (component `labels[k]`) again over its voxels and those touching it (26-neighbours),
// weighted by (HU - B), B the median of the voxels two away (the tissue about it), negative weights none: the
// partial-volume rim below the threshold holds the sub-voxel position that a saturated core lacks. Kept as it was
// where B is not below the threshold (a marker within dense bone).
void
Refine(const CTMarkerDetector::ImageType * ct, const LabelType * labelImage, double thresholdHU,
       const std::vector<unsigned int> & labels, std::vector<CTMarker> & markers)
{
  const auto &      region = ct->GetBufferedRegion();
  const long        n[3] = { static_cast<long>(region.GetSize(0)),
                             static_cast<long>(region.GetSize(1)),
                             static_cast<long>(region.GetSize(2)) };
  const unsigned *  label = labelImage->GetBufferPointer();
  const float *     value = ct->GetBufferPointer();
  std::vector<long> box(6 * markers.size());
  std::vector<int>  slot(labels.empty() ? 1 : *std::max_element(labels.begin(), labels.end()) + 1, -1);
  for (std::size_t k = 0; k < labels.size(); ++k)
  {
    slot[labels[k]] = static_cast<int>(k);
    for (unsigned d = 0; d < 3; ++d)
    {
      box[6 * k + d] = n[d];
      box[6 * k + 3 + d] = -1;
    }
  }
  for (long z = 0, o = 0; z < n[2]; ++z)
  {
    for (long y = 0; y < n[1]; ++y)
    {
      for (long x = 0; x < n[0]; ++x, ++o)
      {
        const unsigned l = label[o];
        if (l == 0 || l >= slot.size() || slot[l] < 0)
        {
          continue;
        }
        long *     b = &box[6 * slot[l]];
        const long at[3] = { x, y, z };
        for (unsigned d = 0; d < 3; ++d)
        {
          b[d] = std::min(b[d], at[d]);
          b[3 + d] = std::max(b[3 + d], at[d]);
        }
      }
    }
  }
  for (std::size_t k = 0; k < markers.size(); ++k)
  {
    long lo[3], m[3];
    for (unsigned d = 0; d < 3; ++d)
    {
      lo[d] = std::max(0L, box[6 * k + d] - 2);
      m[d] = std::min(n[d] - 1, box[6 * k + 3 + d] + 2) - lo[d] + 1;
    }
    // Chebyshev distance (0, 1, 2; 3 beyond) of each voxel of the local box to the marker's voxels.
    std::vector<unsigned char> distance(m[0] * m[1] * m[2], 3);
    const auto global = [&](long x, long y, long z) { return ((z + lo[2]) * n[1] + (y + lo[1])) * n[0] + (x + lo[0]); };
    for (long z = 0; z < m[2]; ++z)
      for (long y = 0; y < m[1]; ++y)
        for (long x = 0; x < m[0]; ++x)
          if (label[global(x, y, z)] == labels[k])
          {
            for (long zz = std::max(0L, z - 2); zz <= std::min(m[2] - 1, z + 2); ++zz)
              for (long yy = std::max(0L, y - 2); yy <= std::min(m[1] - 1, y + 2); ++yy)
                for (long xx = std::max(0L, x - 2); xx <= std::min(m[0] - 1, x + 2); ++xx)
                {
                  const long      c = std::max({ std::abs(zz - z), std::abs(yy - y), std::abs(xx - x) });
                  unsigned char & dd = distance[(zz * m[1] + yy) * m[0] + xx];
                  dd = std::min<unsigned char>(dd, static_cast<unsigned char>(c));
                }
          }
    std::vector<float> ring;
    for (long z = 0; z < m[2]; ++z)
      for (long y = 0; y < m[1]; ++y)
        for (long x = 0; x < m[0]; ++x)
          if (distance[(z * m[1] + y) * m[0] + x] == 2)
          {
            ring.push_back(value[global(x, y, z)]);
          }
    if (ring.empty())
    {
      continue;
    }
    std::nth_element(ring.begin(), ring.begin() + ring.size() / 2, ring.end());
    const double background = ring[ring.size() / 2];
    if (!(background < thresholdHU))
    {
      continue;
    }
    double weight = 0.0, weighted[3] = { 0.0, 0.0, 0.0 };
    for (long z = 0; z < m[2]; ++z)
      for (long y = 0; y < m[1]; ++y)
        for (long x = 0; x < m[0]; ++x)
        {
          if (distance[(z * m[1] + y) * m[0] + x] > 1)
          {
            continue;
          }
          const double w = std::max(0.0, static_cast<double>(value[global(x, y, z)]) - background);
          if (!(w > 0.0) || !std::isfinite(w))
          {
            continue;
          }
          Point<double, 3> p;
          ct->TransformIndexToPhysicalPoint(
            Index<3>{
              { region.GetIndex(0) + x + lo[0], region.GetIndex(1) + y + lo[1], region.GetIndex(2) + z + lo[2] } },
            p);
          weight += w;
          for (unsigned d = 0; d < 3; ++d)
          {
            weighted[d] += w * p[d];
          }
        }
    if (weight > 0.0)
    {
      for (unsigned d = 0; d < 3; ++d)
      {
        markers[k].position[d] = weighted[d] / weight;
      }
    }
  }
}
} // namespace

std::vector<CTMarker>
CTMarkerDetector::Components(const ImageType * ct, double thresholdHU)
{
  if (ct == nullptr || ct->GetBufferedRegion().GetNumberOfPixels() == 0)
  {
    lfdrrExceptionMacro("no CT to find markers in");
  }
  return Measure(ct, thresholdHU, nullptr);
}

std::vector<CTMarker>
CTMarkerDetector::Find(const ImageType * ct, const std::string & ctName) const
{
  if (ct == nullptr || ct->GetBufferedRegion().GetNumberOfPixels() == 0)
  {
    lfdrrExceptionMacro(ctName << ": no CT to find markers in");
  }
  const double thresholdHU = m_ThresholdHU;
  if (!std::isfinite(thresholdHU))
  {
    lfdrrExceptionMacro(ctName << ": marker threshold " << thresholdHU << " HU is not a finite number");
  }
  if (!std::isfinite(m_MinimumVolumeMm3) || !std::isfinite(m_MaximumVolumeMm3) || m_MinimumVolumeMm3 < 0.0 ||
      m_MaximumVolumeMm3 < m_MinimumVolumeMm3)
  {
    lfdrrExceptionMacro(ctName << ": marker volumes [" << m_MinimumVolumeMm3 << ", " << m_MaximumVolumeMm3
                               << "] mm^3 are not a range (finite, 0 <= min <= max)");
  }
  if (!(m_MaximumLengthMm > 0.0) || std::isnan(m_MinimumPeakHU) || !(m_MaximumDistanceMm > 0.0))
  {
    lfdrrExceptionMacro(ctName << ": marker rules: a longest extent of " << m_MaximumLengthMm
                               << " mm, a distance from the isocenter of " << m_MaximumDistanceMm
                               << " mm (both above 0) and a peak of " << m_MinimumPeakHU << " HU (a number)");
  }
  if (m_HasBox)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(m_Box[d]) || !std::isfinite(m_Box[d + 3]) || m_Box[d] > m_Box[d + 3])
      {
        lfdrrExceptionMacro(ctName << ": the markers' box is not a box (finite, low <= high along "
                                   << "xyz"[d] << ")");
      }
    }
  }
  LabelType::Pointer labelImage;
  const auto         components = Measure(ct, thresholdHU, &labelImage);
  if (components.empty())
  {
    lfdrrExceptionMacro(ctName << ": no marker: no voxel at or above " << thresholdHU << " HU");
  }
  // Each rule in turn; a component refused counts against the first rule it fails.
  std::size_t               byVolume = 0, byLength = 0, byPeak = 0, byRegion = 0;
  double                    smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  std::vector<CTMarker>     markers;
  std::vector<unsigned int> kept;
  for (std::size_t k = 0; k < components.size(); ++k)
  {
    const CTMarker & c = components[k];
    smallest = std::min(smallest, c.volumeMm3);
    largest = std::max(largest, c.volumeMm3);
    bool inRegion = true;
    if (m_HasBox)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        inRegion = inRegion && c.position[d] >= m_Box[d] && c.position[d] <= m_Box[d + 3];
      }
    }
    else if (m_HasIsocenter)
    {
      inRegion = c.position.EuclideanDistanceTo(m_Isocenter) <= m_MaximumDistanceMm;
    }
    if (c.volumeMm3 < m_MinimumVolumeMm3 || c.volumeMm3 > m_MaximumVolumeMm3)
    {
      ++byVolume;
    }
    else if (c.sizeMm > m_MaximumLengthMm)
    {
      ++byLength;
    }
    else if (c.peakHU < m_MinimumPeakHU)
    {
      ++byPeak;
    }
    else if (!inRegion)
    {
      ++byRegion;
    }
    else
    {
      markers.push_back(c);
      kept.push_back(static_cast<unsigned int>(k + 1));
    }
  }
  if (markers.empty())
  {
    const std::size_t  n = components.size();
    std::ostringstream where;
    if (m_HasBox)
    {
      where << ", " << byRegion << " outside the box";
    }
    else if (m_HasIsocenter)
    {
      where << ", " << byRegion << " farther than " << m_MaximumDistanceMm << " mm from the isocenter";
    }
    lfdrrExceptionMacro(ctName << ": no marker: " << n << " component" << (n == 1 ? "" : "s") << " at or above "
                               << thresholdHU << " HU, of " << smallest << " to " << largest << " mm^3: " << byVolume
                               << " outside [" << m_MinimumVolumeMm3 << ", " << m_MaximumVolumeMm3 << "] mm^3, "
                               << byLength << " longer than " << m_MaximumLengthMm << " mm, " << byPeak
                               << " peaking below " << m_MinimumPeakHU << " HU" << where.str());
  }
  Refine(ct, labelImage, thresholdHU, kept, markers);
  SortByZYX(markers);
  CheckSeparation(markers, ctName);
  return markers;
}

std::vector<CTMarker>
CTMarkerDetector::Detect(const ImageType * ct, const std::string & ctName, double thresholdHU, double minVolumeMm3,
                         double maxVolumeMm3)
{
  auto detector = CTMarkerDetector::New();
  detector->SetThresholdHU(thresholdHU);
  detector->SetMinimumVolumeMm3(minVolumeMm3);
  detector->SetMaximumVolumeMm3(maxVolumeMm3);
  return detector->Find(ct, ctName);
}

void
CTMarkerDetector::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "ThresholdHU: " << m_ThresholdHU << "\n"
     << indent << "Volume: [" << m_MinimumVolumeMm3 << ", " << m_MaximumVolumeMm3 << "] mm^3\n"
     << indent << "MaximumLengthMm: " << m_MaximumLengthMm << "\n"
     << indent << "MinimumPeakHU: " << m_MinimumPeakHU << "\n"
     << indent << "MaximumDistanceMm: " << m_MaximumDistanceMm << "\n";
  if (m_HasBox)
  {
    os << indent << "Box: " << m_Box[0] << ", " << m_Box[1] << ", " << m_Box[2] << " to " << m_Box[3] << ", "
       << m_Box[4] << ", " << m_Box[5] << "\n";
  }
  if (m_HasIsocenter)
  {
    os << indent << "Isocenter: " << m_Isocenter << "\n";
  }
}

void
CTMarkerDetector::CheckSeparation(const std::vector<CTMarker> & markers, const std::string & what)
{
  for (std::size_t a = 0; a < markers.size(); ++a)
  {
    for (std::size_t b = a + 1; b < markers.size(); ++b)
    {
      const double distance = markers[a].position.EuclideanDistanceTo(markers[b].position);
      if (markers[a].sizeMm <= 0.0 && markers[b].sizeMm <= 0.0)
      {
        if (distance < SamePlaceMm)
        {
          lfdrrExceptionMacro(what << ": markers " << a + 1 << " and " << b + 1 << " are at the same place "
                                   << Describe(markers[a].position));
        }
        continue;
      }
      const double sa = markers[a].sizeMm > 0.0 ? markers[a].sizeMm : DefaultMarkerSizeMm;
      const double sb = markers[b].sizeMm > 0.0 ? markers[b].sizeMm : DefaultMarkerSizeMm;
      if (distance < 0.5 * (sa + sb))
      {
        lfdrrExceptionMacro(what << ": markers at " << Describe(markers[a].position) << " and "
                                 << Describe(markers[b].position) << " are " << distance
                                 << " mm apart, closer than their sizes (" << sa << " and " << sb
                                 << " mm): they cannot be told apart");
      }
    }
  }
}

std::vector<CTMarker>
CTMarkerDetector::ReadList(const std::string & csvPath)
{
  ImageFileChecks::CheckReadableFile(csvPath, "marker list");
  std::ifstream in(csvPath, std::ios::binary);
  if (!in)
  {
    lfdrrExceptionMacro(csvPath << ": cannot open the marker list");
  }
  std::vector<CTMarker> markers;
  std::vector<int>      lineOf;
  std::string           line;
  int                   number = 0;
  bool                  headerAllowed = true;
  while (std::getline(in, line))
  {
    ++number;
    if (number == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
    {
      line.erase(0, 3); // a UTF-8 byte order mark, as spreadsheets write
    }
    const std::string where = csvPath + ":" + std::to_string(number);
    const std::size_t hash = line.find('#');
    const std::string text = Trimmed(hash == std::string::npos ? line : line.substr(0, hash));
    if (text.empty())
    {
      continue;
    }
    std::vector<std::string> fields;
    std::size_t              start = 0;
    while (true)
    {
      const std::size_t comma = text.find(',', start);
      fields.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos)
      {
        break;
      }
      start = comma + 1;
    }
    double v[3] = { 0.0, 0.0, 0.0 };
    bool   numbers = fields.size() == 3;
    bool   anyNumber = false;
    for (std::size_t k = 0; k < fields.size(); ++k)
    {
      double     value = 0.0;
      const bool parsed = ParseNumber(fields[k], value);
      anyNumber = anyNumber || parsed;
      if (k < 3)
      {
        v[k] = value;
      }
      numbers = numbers && parsed;
    }
    if (headerAllowed && !anyNumber && markers.empty())
    {
      headerAllowed = false; // one header line, before the first marker
      continue;
    }
    headerAllowed = false;
    if (!numbers)
    {
      lfdrrExceptionMacro(where << ": '" << text << "' is not x,y,z (three numbers, CT world mm)");
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(v[d]))
      {
        lfdrrExceptionMacro(where << ": '" << text << "': "
                                  << "xyz"[d] << " is not a finite number");
      }
    }
    for (std::size_t k = 0; k < markers.size(); ++k)
    {
      const Point<double, 3> p{ { v[0], v[1], v[2] } };
      if (markers[k].position.EuclideanDistanceTo(p) < SamePlaceMm)
      {
        lfdrrExceptionMacro(where << ": marker " << Describe(p) << " is at the same place as line " << lineOf[k]
                                  << "'s");
      }
    }
    CTMarker marker;
    marker.position = Point<double, 3>{ { v[0], v[1], v[2] } };
    markers.push_back(marker);
    lineOf.push_back(number);
  }
  if (in.bad())
  {
    lfdrrExceptionMacro(csvPath << ": read error in the marker list");
  }
  if (markers.empty())
  {
    lfdrrExceptionMacro(csvPath << ": no marker in the list (x,y,z lines, CT world mm)");
  }
  return markers;
}

std::vector<CTMarker>
CTMarkerDetector::ReadStructureSetPoints(const std::string & path, const std::string & ctFrameOfReferenceUID)
{
  std::vector<CTMarker> markers;
  for (const auto & structure : RTStructureSetFile::ReadStructures(path))
  {
    bool any = false;
    for (const auto & contour : structure.contours)
    {
      if (contour.geometricType != "POINT")
      {
        continue;
      }
      if (!any && !ctFrameOfReferenceUID.empty() && !structure.roi.frameOfReferenceUID.empty() &&
          structure.roi.frameOfReferenceUID != ctFrameOfReferenceUID)
      {
        lfdrrExceptionMacro(path << ": point of interest '" << structure.roi.name << "' is of Frame of Reference '"
                                 << structure.roi.frameOfReferenceUID
                                 << "' (Referenced Frame of Reference UID (3006,0024)), not the CT's '"
                                 << ctFrameOfReferenceUID << "' (0020,0052)");
      }
      any = true;
      for (const auto & p : contour.points)
      {
        CTMarker marker;
        marker.position = p;
        markers.push_back(marker);
      }
    }
  }
  if (markers.empty())
  {
    lfdrrExceptionMacro(path << ": no point of interest (a contour whose Contour Geometric Type (3006,0042) is POINT)");
  }
  CheckSeparation(markers, path);
  return markers;
}
} // namespace itk
