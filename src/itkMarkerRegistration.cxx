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
#include "itkMarkerRegistration.h"

#include "itkLightFieldDRRCommon.h"
#include "itkMath.h"
#include "vnl/algo/vnl_svd.h"
#include "vnl/vnl_matrix.h"
#include "vnl/vnl_vector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace itk
{
namespace
{
using Matrix3 = std::array<std::array<double, 3>, 3>;
using Vec3 = std::array<double, 3>;
constexpr double Degree = Math::pi / 180.0;

Matrix3
Multiply(const Matrix3 & a, const Matrix3 & b)
{
  Matrix3 c{};
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      c[r][k] = a[r][0] * b[0][k] + a[r][1] * b[1][k] + a[r][2] * b[2][k];
    }
  }
  return c;
}

Vec3
Apply(const Matrix3 & a, const Vec3 & x)
{
  return { a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
           a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
           a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2] };
}

// The elementary rotations of the pose (radians) and their derivatives.
Matrix3
RotationX(double a, bool derivative)
{
  const double c = std::cos(a), s = std::sin(a);
  if (derivative)
  {
    return { { { 0, 0, 0 }, { 0, -s, -c }, { 0, c, -s } } };
  }
  return { { { 1, 0, 0 }, { 0, c, -s }, { 0, s, c } } };
}
Matrix3
RotationY(double a, bool derivative)
{
  const double c = std::cos(a), s = std::sin(a);
  if (derivative)
  {
    return { { { -s, 0, c }, { 0, 0, 0 }, { -c, 0, -s } } };
  }
  return { { { c, 0, s }, { 0, 1, 0 }, { -s, 0, c } } };
}
Matrix3
RotationZ(double a, bool derivative)
{
  const double c = std::cos(a), s = std::sin(a);
  if (derivative)
  {
    return { { { -s, -c, 0 }, { c, -s, 0 }, { 0, 0, 0 } } };
  }
  return { { { c, -s, 0 }, { s, c, 0 }, { 0, 0, 1 } } };
}

double
Distance2D(const MarkerRegistration::PixelType & a, const MarkerRegistration::PixelType & b)
{
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

double
Median(std::vector<double> values)
{
  if (values.empty())
  {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string
Format(const MarkerRegistration::PointType & p)
{
  std::ostringstream s;
  s.precision(6);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

// A view as the solver uses it: detections and projections in mm at the isocenter on the detector's axes.
struct ViewData
{
  const ProjectionGeometry *                 geometry;
  double                                     scaleI; // mm at the isocenter per pixel along i
  double                                     scaleJ;
  std::vector<MarkerRegistration::PixelType> detections; // mm at the isocenter
};

// pairs[view][marker]: the detection's index, or -1.
using Pairing = std::vector<std::vector<int>>;

bool
ProjectMM(const ViewData & view, const MarkerRegistration::PoseType & pose, const MarkerRegistration::PointType & p,
          MarkerRegistration::PixelType & q, std::array<std::array<double, 6>, 2> * jacobian)
{
  MarkerRegistration::PixelType ij;
  if (!MarkerRegistration::ComputeJacobian(*view.geometry, pose, p, ij, jacobian))
  {
    return false;
  }
  q = { ij[0] * view.scaleI, ij[1] * view.scaleJ };
  if (jacobian)
  {
    for (unsigned int k = 0; k < 6; ++k)
    {
      (*jacobian)[0][k] *= view.scaleI;
      (*jacobian)[1][k] *= view.scaleJ;
    }
  }
  return true;
}

// Nearest-first one-to-one pairing of the projected markers (shifted by `shift`) within `tolerance` mm.
std::vector<int>
PairByProximity(const std::vector<std::optional<MarkerRegistration::PixelType>> & projected,
                const MarkerRegistration::PixelType & shift, const std::vector<MarkerRegistration::PixelType> & found,
                double tolerance)
{
  struct Candidate
  {
    double distance;
    int    marker;
    int    detection;
  };
  std::vector<Candidate> candidates;
  for (size_t m = 0; m < projected.size(); ++m)
  {
    if (!projected[m])
    {
      continue;
    }
    const MarkerRegistration::PixelType q{ (*projected[m])[0] + shift[0], (*projected[m])[1] + shift[1] };
    for (size_t d = 0; d < found.size(); ++d)
    {
      const double distance = Distance2D(q, found[d]);
      if (distance <= tolerance)
      {
        candidates.push_back({ distance, static_cast<int>(m), static_cast<int>(d) });
      }
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate & a, const Candidate & b) {
    return a.distance < b.distance;
  });
  std::vector<int>  pairs(projected.size(), -1);
  std::vector<bool> taken(found.size(), false);
  for (const auto & c : candidates)
  {
    if (pairs[c.marker] < 0 && !taken[c.detection])
    {
      pairs[c.marker] = c.detection;
      taken[c.detection] = true;
    }
  }
  return pairs;
}

// The layout's best in-plane shift (mm at the isocenter) mapping the projected markers onto the detections.
MarkerRegistration::PixelType
BestLayoutShift(const std::vector<std::optional<MarkerRegistration::PixelType>> & projected,
                const std::vector<MarkerRegistration::PixelType> &                found)
{
  MarkerRegistration::PixelType best{ 0.0, 0.0 };
  unsigned int                  bestCount = 0;
  double                        bestSum = std::numeric_limits<double>::infinity();
  for (size_t m = 0; m < projected.size(); ++m)
  {
    if (!projected[m])
    {
      continue;
    }
    for (size_t d = 0; d < found.size(); ++d)
    {
      const MarkerRegistration::PixelType shift{ found[d][0] - (*projected[m])[0], found[d][1] - (*projected[m])[1] };
      unsigned int                        count = 0;
      double                              sum = 0.0;
      for (const auto & q : projected)
      {
        if (!q)
        {
          continue;
        }
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto & f : found)
        {
          nearest = std::min(nearest, std::hypot((*q)[0] + shift[0] - f[0], (*q)[1] + shift[1] - f[1]));
        }
        if (nearest <= MarkerRegistration::LayoutTolerance)
        {
          ++count;
          sum += nearest;
        }
      }
      if (count > bestCount || (count == bestCount && sum < bestSum))
      {
        bestCount = count;
        bestSum = sum;
        best = shift;
      }
    }
  }
  return best;
}

struct Solution
{
  MarkerRegistration::PoseType pose;
  unsigned int                 degreesOfFreedom{ 6 };
  unsigned int                 iterations{ 0 };
  unsigned int                 pairs{ 0 };
  double                       rms{ 0.0 };
  //! (J^T W J)^-1 at the pose (its first degreesOfFreedom components): times the detections' variance, the pose's
  //! covariance
  vnl_matrix<double> inverseNormal;
  //! the residuals' variance per coordinate (mm^2): the sum of squares over the coordinates less the unknowns
  double variance{ 0.0 };
  //! the residuals per coordinate (mm at the isocenter) of the pairs used
  std::vector<double> residuals;
};

// Whether the markers in `use` that are paired somewhere hold three non-collinear points.
bool
SixDegrees(const std::vector<MarkerRegistration::PointType> & markers, const std::vector<bool> & use)
{
  std::vector<MarkerRegistration::PointType> points;
  for (size_t m = 0; m < markers.size(); ++m)
  {
    if (use[m])
    {
      points.push_back(markers[m]);
    }
  }
  if (points.size() < 3)
  {
    return false;
  }
  size_t a = 0, b = 1;
  double far = -1.0;
  for (size_t i = 0; i < points.size(); ++i)
  {
    for (size_t k = i + 1; k < points.size(); ++k)
    {
      const double d = points[i].EuclideanDistanceTo(points[k]);
      if (d > far)
      {
        far = d;
        a = i;
        b = k;
      }
    }
  }
  const auto axis = (points[b] - points[a]) / far;
  for (const auto & p : points)
  {
    const auto   w = p - points[a];
    const double along = w * axis;
    if ((w - axis * along).GetNorm() > MarkerRegistration::CollinearTolerance)
    {
      return true;
    }
  }
  return false;
}

// Levenberg-Marquardt on the Huber-weighted residuals of the pairs of the markers in `use`.
Solution
Solve(const std::vector<ViewData> & views, const std::vector<MarkerRegistration::PointType> & markers,
      const Pairing & pairs, std::vector<bool> use, const MarkerRegistration::PoseType & start)
{
  // Only the markers paired somewhere count for the degrees of freedom.
  for (size_t m = 0; m < markers.size(); ++m)
  {
    bool paired = false;
    for (size_t v = 0; v < views.size(); ++v)
    {
      paired = paired || pairs[v][m] >= 0;
    }
    use[m] = use[m] && paired;
  }
  Solution solution;
  solution.pose = start;
  solution.degreesOfFreedom = SixDegrees(markers, use) ? 6 : 3;
  const unsigned int n = solution.degreesOfFreedom;
  for (size_t v = 0; v < views.size(); ++v)
  {
    for (size_t m = 0; m < markers.size(); ++m)
    {
      solution.pairs += (use[m] && pairs[v][m] >= 0) ? 1 : 0;
    }
  }

  // The Huber cost, the weighted normal equations and the sum of squares at a pose; false: a marker behind a source.
  const auto evaluate = [&](const MarkerRegistration::PoseType & pose,
                            double &                             cost,
                            vnl_matrix<double> *                 H,
                            vnl_vector<double> *                 g,
                            double *                             squares) {
    cost = 0.0;
    if (H)
    {
      H->set_size(n, n);
      H->fill(0.0);
      g->set_size(n);
      g->fill(0.0);
    }
    double sum = 0.0;
    for (size_t v = 0; v < views.size(); ++v)
    {
      for (size_t m = 0; m < markers.size(); ++m)
      {
        if (!use[m] || pairs[v][m] < 0)
        {
          continue;
        }
        MarkerRegistration::PixelType        q;
        std::array<std::array<double, 6>, 2> J;
        if (!ProjectMM(views[v], pose, markers[m], q, H ? &J : nullptr))
        {
          return false;
        }
        const auto & d = views[v].detections[pairs[v][m]];
        const double r[2] = { q[0] - d[0], q[1] - d[1] };
        const double e = std::hypot(r[0], r[1]);
        sum += e * e;
        constexpr double k = MarkerRegistration::HuberK;
        cost += e <= k ? 0.5 * e * e : k * (e - 0.5 * k);
        if (H)
        {
          const double w = e <= k ? 1.0 : k / e;
          for (unsigned int a = 0; a < n; ++a)
          {
            for (unsigned int c = 0; c < 2; ++c)
            {
              (*g)[a] += w * J[c][a] * r[c];
              for (unsigned int b = 0; b < n; ++b)
              {
                (*H)(a, b) += w * J[c][a] * J[c][b];
              }
            }
          }
        }
      }
    }
    if (squares)
    {
      *squares = sum;
    }
    return true;
  };

  double             cost = 0.0;
  vnl_matrix<double> H;
  vnl_vector<double> g;
  if (!evaluate(solution.pose, cost, &H, &g, nullptr))
  {
    lfdrrExceptionMacro("a marker lies level with or behind a view's source at the start pose");
  }
  double lambda = 1e-3;
  for (unsigned int iteration = 0; iteration < 200; ++iteration)
  {
    solution.iterations = iteration + 1;
    bool   accepted = false;
    double step = 0.0;
    while (lambda < 1e12)
    {
      vnl_matrix<double> A = H;
      for (unsigned int a = 0; a < n; ++a)
      {
        A(a, a) += lambda * (H(a, a) + 1e-9);
      }
      const vnl_vector<double>     delta = vnl_svd<double>(A).solve(-g);
      MarkerRegistration::PoseType trial = solution.pose;
      for (unsigned int a = 0; a < n; ++a)
      {
        trial[a] += delta[a];
      }
      double trialCost = 0.0;
      if (evaluate(trial, trialCost, nullptr, nullptr, nullptr) && trialCost < cost)
      {
        step = delta.inf_norm();
        solution.pose = trial;
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
        const double decrease = cost - trialCost;
        cost = trialCost;
        evaluate(solution.pose, cost, &H, &g, nullptr);
        if (decrease <= 1e-15 * (1.0 + cost))
        {
          step = 0.0;
        }
        break;
      }
      lambda *= 10.0;
    }
    if (!accepted || step < 1e-10)
    {
      break;
    }
  }
  double squares = 0.0;
  evaluate(solution.pose, cost, &H, &g, &squares);
  solution.rms = solution.pairs > 0 ? std::sqrt(squares / solution.pairs) : 0.0;
  const double coordinates = 2.0 * solution.pairs;
  solution.variance = coordinates > n ? squares / (coordinates - n) : 0.0;
  solution.inverseNormal = vnl_svd<double>(H).pinverse();
  for (size_t v = 0; v < views.size(); ++v)
  {
    for (size_t m = 0; m < markers.size(); ++m)
    {
      MarkerRegistration::PixelType q;
      if (use[m] && pairs[v][m] >= 0 && ProjectMM(views[v], solution.pose, markers[m], q, nullptr))
      {
        solution.residuals.push_back(q[0] - views[v].detections[pairs[v][m]][0]);
        solution.residuals.push_back(q[1] - views[v].detections[pairs[v][m]][1]);
      }
    }
  }
  return solution;
}

std::vector<std::optional<MarkerRegistration::PixelType>>
ProjectAll(const ViewData & view, const MarkerRegistration::PoseType & pose,
           const std::vector<MarkerRegistration::PointType> & markers)
{
  std::vector<std::optional<MarkerRegistration::PixelType>> projected(markers.size());
  for (size_t m = 0; m < markers.size(); ++m)
  {
    MarkerRegistration::PixelType q;
    if (ProjectMM(view, pose, markers[m], q, nullptr))
    {
      projected[m] = q;
    }
  }
  return projected;
}

MarkerRegistration::PointType
Moved(const ProjectionGeometry & geometry, const MarkerRegistration::PoseType & pose,
      const MarkerRegistration::PointType & p)
{
  return geometry.MakePoseTransform(pose)->TransformPoint(p);
}
} // namespace

void
MarkerRegistration::SetCTMarkers(const std::vector<PointType> & markers)
{
  m_CTMarkers = markers;
  this->Modified();
}

void
MarkerRegistration::AddView(const ProjectionGeometry * geometry, const std::vector<PixelType> & detections)
{
  if (!geometry)
  {
    lfdrrExceptionMacro("MarkerRegistration: view " << m_Views.size() + 1 << " has no geometry");
  }
  m_Views.push_back({ geometry, detections });
  this->Modified();
}

void
MarkerRegistration::ClearViews()
{
  m_Views.clear();
  this->Modified();
}

double
MarkerRegistration::IsocenterScale(const ProjectionGeometry & geometry)
{
  const auto n = geometry.GetDetectorNormal();
  return (n * (geometry.GetIsocenter() - geometry.GetSourcePoint())) /
         (n * (geometry.GetDetectorOrigin() - geometry.GetSourcePoint()));
}

bool
MarkerRegistration::ComputeJacobian(const ProjectionGeometry & geometry, const PoseType & pose, const PointType & p,
                                    PixelType & ij, std::array<std::array<double, 6>, 2> * jacobian)
{
  const auto &  c = geometry.GetIsocenter();
  const Vec3    w{ p[0] - c[0], p[1] - c[1], p[2] - c[2] };
  const double  ax = pose[3] * Degree, ay = pose[4] * Degree, az = pose[5] * Degree;
  const Matrix3 Rx = RotationX(ax, false), Ry = RotationY(ay, false), Rz = RotationZ(az, false);
  const Vec3    rw = Apply(Multiply(Rz, Multiply(Ry, Rx)), w);
  PointType     x;
  for (unsigned int d = 0; d < 3; ++d)
  {
    x[d] = rw[d] + c[d] + pose[d];
  }
  // The ray S + lambda (x - S) meets the plane n.(y - D0) = 0 at lambda = n.(D0 - S) / n.(x - S).
  const auto & S = geometry.GetSourcePoint();
  const auto & u = geometry.GetDetectorU();
  const auto & v = geometry.GetDetectorV();
  const auto   n = geometry.GetDetectorNormal();
  const auto   d = x - S;
  const double along = n * d;
  const double toPlane = n * (geometry.GetDetectorOrigin() - S);
  if (along == 0.0 || toPlane / along <= 0.0)
  {
    return false;
  }
  const double lambda = toPlane / along;
  const auto   onPlane = S + d * lambda - geometry.GetDetectorOrigin();
  const auto & spacing = geometry.GetDetectorSpacing();
  ij[0] = (onPlane * u) / spacing[0];
  ij[1] = (onPlane * v) / spacing[1];
  if (!jacobian)
  {
    return true;
  }
  // d(onPlane.u)/dx = lambda (u - (u.d / n.d) n); likewise for v.
  Vec3 di, dj;
  for (unsigned int k = 0; k < 3; ++k)
  {
    di[k] = lambda * (u[k] - (u * d) / along * n[k]) / spacing[0];
    dj[k] = lambda * (v[k] - (v * d) / along * n[k]) / spacing[1];
  }
  // dx/dt = I; dx/d(theta) = dR/d(theta) w, per degree.
  const Matrix3 dRx = RotationX(ax, true), dRy = RotationY(ay, true), dRz = RotationZ(az, true);
  const Vec3    dx[3] = { Apply(Multiply(Rz, Multiply(Ry, dRx)), w),
                          Apply(Multiply(Rz, Multiply(dRy, Rx)), w),
                          Apply(Multiply(dRz, Multiply(Ry, Rx)), w) };
  for (unsigned int k = 0; k < 3; ++k)
  {
    (*jacobian)[0][k] = di[k];
    (*jacobian)[1][k] = dj[k];
    (*jacobian)[0][3 + k] = Degree * (di[0] * dx[k][0] + di[1] * dx[k][1] + di[2] * dx[k][2]);
    (*jacobian)[1][3 + k] = Degree * (dj[0] * dx[k][0] + dj[1] * dx[k][1] + dj[2] * dx[k][2]);
  }
  return true;
}

MarkerRegistration::PointType
MarkerRegistration::Triangulate(const std::vector<const ProjectionGeometry *> & views,
                                const std::vector<PixelType> &                  pixels)
{
  // Minimise sum |(I - d d^T)(x - S)|^2 over the rays (S, d): sum (I - d d^T) x = sum (I - d d^T) S.
  vnl_matrix<double> A(3, 3, 0.0);
  vnl_vector<double> b(3, 0.0);
  for (size_t k = 0; k < views.size(); ++k)
  {
    const auto & S = views[k]->GetSourcePoint();
    auto         d = views[k]->GetPixelCenter(pixels[k][0], pixels[k][1]) - S;
    d.Normalize();
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        const double P = (r == c ? 1.0 : 0.0) - d[r] * d[c];
        A(r, c) += P;
        b[r] += P * S[c];
      }
    }
  }
  vnl_svd<double> svd(A);
  if (views.size() < 2 || svd.sigma_min() < 1e-6 * svd.sigma_max())
  {
    lfdrrExceptionMacro("cannot triangulate a marker from parallel rays");
  }
  const auto x = svd.solve(b);
  PointType  p;
  for (unsigned int d = 0; d < 3; ++d)
  {
    p[d] = x[d];
  }
  return p;
}

void
MarkerRegistration::VerifyMarkersInside(const std::vector<PointType> & markers, const ImageBase<3> * ct,
                                        const std::string & source, double margin)
{
  const auto corners = ProjectionGeometry::ImageCorners(ct);
  PointType  low = corners[0], high = corners[0];
  for (const auto & q : corners)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      low[d] = std::min(low[d], q[d]);
      high[d] = std::max(high[d], q[d]);
    }
  }
  for (size_t m = 0; m < markers.size(); ++m)
  {
    // The CT's voxels may be oblique: test the point in continuous index space, half a voxel out at the faces.
    ContinuousIndex<double, 3> index;
    const bool finite = std::isfinite(markers[m][0]) && std::isfinite(markers[m][1]) && std::isfinite(markers[m][2]);
    bool       inside = finite;
    if (finite)
    {
      index = ct->TransformPhysicalPointToContinuousIndex<double>(markers[m]);
      const auto & region = ct->GetLargestPossibleRegion();
      for (unsigned int d = 0; d < 3; ++d)
      {
        const double slack = margin / ct->GetSpacing()[d];
        inside = inside && index[d] >= region.GetIndex(d) - 0.5 - slack &&
                 index[d] <= region.GetIndex(d) + static_cast<double>(region.GetSize(d)) - 0.5 + slack;
      }
    }
    if (!inside)
    {
      lfdrrExceptionMacro(source << ": marker " << m + 1 << " at " << Format(markers[m])
                                 << " mm lies outside the CT (x " << low[0] << " to " << high[0] << ", y " << low[1]
                                 << " to " << high[1] << ", z " << low[2] << " to " << high[2]
                                 << " mm): a list of another frame of reference or unit");
    }
  }
}

std::vector<CTMarker>
MarkerRegistration::ReadCTMarkers(const std::string & what, const Image<float, 3> * ct, const std::string & ctName,
                                  const std::string & ctFrameOfReferenceUID, const CTMarkerDetector * detector)
{
  if (!ct)
  {
    lfdrrExceptionMacro("markers need the CT (" << what << ")");
  }
  if (what == "auto")
  {
    return detector ? detector->Find(ct, ctName) : CTMarkerDetector::Detect(ct, ctName);
  }
  std::vector<CTMarker> markers;
  const bool            csv = what.size() >= 4 &&
                   (what.compare(what.size() - 4, 4, ".csv") == 0 || what.compare(what.size() - 4, 4, ".CSV") == 0);
  markers =
    csv ? CTMarkerDetector::ReadList(what) : CTMarkerDetector::ReadStructureSetPoints(what, ctFrameOfReferenceUID);
  std::vector<PointType> points;
  for (const auto & m : markers)
  {
    points.push_back(m.position);
  }
  VerifyMarkersInside(points, ct, what, 5.0);
  return markers;
}

void
MarkerRegistration::Update()
{
  const auto   begin = std::chrono::steady_clock::now();
  const size_t M = m_CTMarkers.size();
  const size_t V = m_Views.size();
  if (M == 0)
  {
    lfdrrExceptionMacro("no markers in the CT");
  }
  if (V == 0)
  {
    lfdrrExceptionMacro("no view to find the markers on");
  }
  for (size_t m = 0; m < M; ++m)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(m_CTMarkers[m][d]))
      {
        lfdrrExceptionMacro("CT marker " << m + 1 << " is not a finite point");
      }
    }
    for (size_t k = 0; k < m; ++k)
    {
      const double distance = m_CTMarkers[m].EuclideanDistanceTo(m_CTMarkers[k]);
      if (distance < m_MarkerSize)
      {
        lfdrrExceptionMacro("CT markers " << k + 1 << " and " << m + 1 << " are " << distance
                                          << " mm apart, closer than their size (" << m_MarkerSize << " mm)");
      }
    }
  }
  for (double value : m_InitialPose)
  {
    if (!std::isfinite(value))
    {
      lfdrrExceptionMacro("the markers' start pose is not finite");
    }
  }
  std::vector<const ProjectionGeometry *> geometries;
  std::vector<ViewData>                   views;
  unsigned int                            totalFound = 0;
  for (size_t v = 0; v < V; ++v)
  {
    const auto & view = m_Views[v];
    view.geometry->Validate();
    geometries.push_back(view.geometry.GetPointer());
    const double scale = IsocenterScale(*view.geometry);
    ViewData     data{ view.geometry.GetPointer(),
                   view.geometry->GetDetectorSpacing()[0] * scale,
                   view.geometry->GetDetectorSpacing()[1] * scale,
                   {} };
    for (const auto & ij : view.detections)
    {
      if (!std::isfinite(ij[0]) || !std::isfinite(ij[1]))
      {
        lfdrrExceptionMacro("view " << v + 1 << ": a marker found at a pixel that is not finite");
      }
      data.detections.push_back({ ij[0] * data.scaleI, ij[1] * data.scaleJ });
    }
    // The strongest first (RadiographMarkerDetector's order): the rest are anatomy more often than markers.
    data.detections.resize(std::min(data.detections.size(), MaximumDetectionsPerMarker * M + 4));
    totalFound += static_cast<unsigned int>(view.detections.size());
    views.push_back(std::move(data));
  }
  if (V > 1)
  {
    ProjectionGeometry::VerifyViews(geometries);
  }
  const auto perViewCounts = [&](const Pairing * pairs) {
    std::ostringstream s;
    for (size_t v = 0; v < V; ++v)
    {
      s << (v ? ", " : "") << "view " << v + 1 << ": " << m_Views[v].detections.size() << " found";
      if (pairs)
      {
        s << ", " << std::count_if((*pairs)[v].begin(), (*pairs)[v].end(), [](int d) { return d >= 0; }) << " paired";
      }
    }
    return s.str();
  };
  if (totalFound < 2)
  {
    lfdrrExceptionMacro("fewer than two markers found on the radiographs (" << perViewCounts(nullptr) << ")");
  }

  // Pairing: the layout's shift at the start pose, then proximity; then pose and proximity until stable.
  Pairing pairs(V);
  if (V >= 2)
  {
    // A translation per (marker, detection in view 1, detection in view 2): the one that puts the marker on the
    // point the two detections' rays meet nearest, scored over every view.
    PoseType     best = m_InitialPose;
    unsigned int bestCount = 0;
    double       bestSum = std::numeric_limits<double>::infinity();
    for (size_t m = 0; m < M; ++m)
    {
      const PointType at = Moved(*geometries[0], m_InitialPose, m_CTMarkers[m]);
      for (size_t a = 0; a < views[0].detections.size(); ++a)
      {
        for (size_t b = 0; b < views[1].detections.size(); ++b)
        {
          PointType x;
          try
          {
            x = Triangulate({ geometries[0], geometries[1] }, { m_Views[0].detections[a], m_Views[1].detections[b] });
          }
          catch (const ExceptionObject &)
          {
            continue; // parallel rays
          }
          PoseType hypothesis = m_InitialPose;
          for (unsigned int d = 0; d < 3; ++d)
          {
            hypothesis[d] += x[d] - at[d];
          }
          unsigned int count = 0;
          double       sum = 0.0;
          for (size_t v = 0; v < V; ++v)
          {
            for (const auto & q : ProjectAll(views[v], hypothesis, m_CTMarkers))
            {
              if (!q)
              {
                continue;
              }
              double nearest = std::numeric_limits<double>::infinity();
              for (const auto & f : views[v].detections)
              {
                nearest = std::min(nearest, Distance2D(*q, f));
              }
              if (nearest <= LayoutTolerance)
              {
                ++count;
                sum += nearest;
              }
            }
          }
          if (count > bestCount || (count == bestCount && sum < bestSum))
          {
            bestCount = count;
            bestSum = sum;
            best = hypothesis;
          }
        }
      }
    }
    for (size_t v = 0; v < V; ++v)
    {
      pairs[v] =
        PairByProximity(ProjectAll(views[v], best, m_CTMarkers), { 0.0, 0.0 }, views[v].detections, ProximityTolerance);
    }
  }
  else
  {
    const auto projected = ProjectAll(views[0], m_InitialPose, m_CTMarkers);
    pairs[0] = PairByProximity(
      projected, BestLayoutShift(projected, views[0].detections), views[0].detections, ProximityTolerance);
  }
  const auto pairedMarkers = [&](const std::vector<bool> & use) {
    unsigned int count = 0;
    for (size_t m = 0; m < M; ++m)
    {
      bool paired = false;
      for (size_t v = 0; v < V; ++v)
      {
        paired = paired || pairs[v][m] >= 0;
      }
      count += (use[m] && paired) ? 1 : 0;
    }
    return count;
  };
  const std::vector<bool> all(M, true);
  const auto              refuseUnlessTwo = [&]() {
    if (pairedMarkers(all) < 2)
    {
      lfdrrExceptionMacro("fewer than two markers paired in all views together (" << perViewCounts(&pairs) << "; " << M
                                                                                  << " in the CT)");
    }
  };
  refuseUnlessTwo();
  Solution solution = Solve(views, m_CTMarkers, pairs, all, m_InitialPose);
  for (unsigned int round = 0; round < 10; ++round)
  {
    Pairing again(V);
    for (size_t v = 0; v < V; ++v)
    {
      again[v] = PairByProximity(
        ProjectAll(views[v], solution.pose, m_CTMarkers), { 0.0, 0.0 }, views[v].detections, ProximityTolerance);
    }
    if (again == pairs)
    {
      break;
    }
    pairs = again;
    refuseUnlessTwo();
    solution = Solve(views, m_CTMarkers, pairs, all, m_InitialPose);
  }

  // Triangulation: each marker paired in two or more views.
  m_Result = Result();
  m_Result.initialPose = m_InitialPose;
  m_Result.markers.resize(M);
  for (size_t m = 0; m < M; ++m)
  {
    auto & marker = m_Result.markers[m];
    marker.ct = m_CTMarkers[m];
    marker.found.resize(V);
    marker.predicted.resize(V);
    std::vector<const ProjectionGeometry *> seenBy;
    std::vector<PixelType>                  pixels;
    for (size_t v = 0; v < V; ++v)
    {
      if (pairs[v][m] >= 0)
      {
        marker.found[v] = m_Views[v].detections[pairs[v][m]];
        seenBy.push_back(geometries[v]);
        pixels.push_back(*marker.found[v]);
      }
    }
    if (seenBy.size() >= 2)
    {
      try
      {
        marker.triangulated = Triangulate(seenBy, pixels);
      }
      catch (const ExceptionObject &)
      {
        // Parallel rays (two views from one direction) say nothing about depth: not triangulated.
      }
    }
  }

  // Migrated markers: each triangulated marker left out in turn; the farthest off, if beyond the threshold, moved.
  std::vector<bool> use(M, true);
  const auto &      geometry = *geometries[0];
  while (true)
  {
    std::vector<size_t> triangulated;
    for (size_t m = 0; m < M; ++m)
    {
      if (use[m] && m_Result.markers[m].triangulated)
      {
        triangulated.push_back(m);
      }
    }
    // Leaving one out must leave three for a six-degree pose: with fewer the rotations are held, and a good marker
    // left out lands millimetres off.
    if (triangulated.size() < 4)
    {
      break;
    }
    // The detections' noise (mm per coordinate) from the pose of all the markers in use, robustly (1.4826 x the
    // median absolute residual, a moved marker's residuals beyond it), over the coordinates less the unknowns.
    double noise = 0.0;
    {
      std::vector<double> absolute;
      for (const double r : solution.residuals)
      {
        absolute.push_back(std::abs(r));
      }
      const double coordinates = static_cast<double>(absolute.size());
      noise = coordinates > solution.degreesOfFreedom
                ? 1.4826 * Median(absolute) * std::sqrt(coordinates / (coordinates - solution.degreesOfFreedom))
                : 0.0;
    }
    double worst = -1.0, worstMedian = 0.0, worstRatio = -1.0;
    size_t worstMarker = M;
    for (size_t m : triangulated)
    {
      std::vector<bool> without = use;
      without[m] = false;
      if (pairedMarkers(without) < 2)
      {
        continue;
      }
      const Solution loo = Solve(views, m_CTMarkers, pairs, without, solution.pose);
      if (loo.degreesOfFreedom != 6)
      {
        continue;
      }
      const PointType predicted = Moved(geometry, loo.pose, m_CTMarkers[m]);
      const double    off = predicted.EuclideanDistanceTo(*m_Result.markers[m].triangulated);
      // How far the pose of the others puts it by their detections' noise alone (the square root of the trace of
      // its predicted position's covariance, G C G^T, G by central differences): three markers nearly in a line
      // with the views hold a rotation weakly, and a good marker left out lands millimetres off.
      double spread = 0.0;
      {
        std::array<Vector<double, 3>, 6> G;
        for (unsigned int a = 0; a < loo.degreesOfFreedom; ++a)
        {
          constexpr double h = 1e-3;
          PoseType         plus = loo.pose, minus = loo.pose;
          plus[a] += h;
          minus[a] -= h;
          G[a] = (Moved(geometry, plus, m_CTMarkers[m]) - Moved(geometry, minus, m_CTMarkers[m])) / (2.0 * h);
        }
        for (unsigned int a = 0; a < loo.degreesOfFreedom; ++a)
        {
          for (unsigned int b = 0; b < loo.degreesOfFreedom; ++b)
          {
            spread += (G[a] * G[b]) * loo.inverseNormal(a, b);
          }
        }
        // The noise: the others' own estimate, at least that of all (a few markers' residuals, fitted by as many
        // unknowns, say little of it).
        spread = std::sqrt(std::max(0.0, spread) * std::max(loo.variance, noise * noise));
      }
      std::vector<double> others;
      for (size_t k : triangulated)
      {
        if (k != m)
        {
          others.push_back(
            Moved(geometry, loo.pose, m_CTMarkers[k]).EuclideanDistanceTo(*m_Result.markers[k].triangulated));
        }
      }
      // The one that stands out most against the others' median (not the farthest: a pose fitted to a moved
      // marker may put a good one, left out, farther off than the moved one ever is).
      const double median = std::max(Median(others), spread);
      const double ratio = off / std::max(median, 1e-6);
      if (ratio > worstRatio)
      {
        worstRatio = ratio;
        worst = off;
        worstMedian = median;
        worstMarker = m;
      }
    }
    if (worstMarker == M || !(worst > MovedDistance && worst > MovedRatio * worstMedian))
    {
      break;
    }
    use[worstMarker] = false;
    m_Result.markers[worstMarker].moved = true;
    solution = Solve(views, m_CTMarkers, pairs, use, solution.pose);
  }

  m_Result.pose = solution.pose;
  m_Result.degreesOfFreedom = solution.degreesOfFreedom;
  m_Result.iterations = solution.iterations;
  m_Result.pairs = solution.pairs;
  m_Result.rmsResidual = solution.rms;
  for (size_t v = 0; v < V; ++v)
  {
    m_Result.detections.push_back(static_cast<unsigned int>(m_Views[v].detections.size()));
  }
  for (size_t m = 0; m < M; ++m)
  {
    auto & marker = m_Result.markers[m];
    double squares = 0.0;
    int    count = 0;
    for (size_t v = 0; v < V; ++v)
    {
      PixelType ij;
      if (ComputeJacobian(*geometries[v], solution.pose, m_CTMarkers[m], ij, nullptr))
      {
        marker.predicted[v] = ij;
        if (marker.found[v])
        {
          const double di = (ij[0] - (*marker.found[v])[0]) * views[v].scaleI;
          const double dj = (ij[1] - (*marker.found[v])[1]) * views[v].scaleJ;
          squares += di * di + dj * dj;
          ++count;
        }
      }
    }
    marker.residual = count > 0 ? std::sqrt(squares / count) : std::numeric_limits<double>::quiet_NaN();
    marker.offset = marker.triangulated
                      ? Moved(geometry, solution.pose, m_CTMarkers[m]).EuclideanDistanceTo(*marker.triangulated)
                      : std::numeric_limits<double>::quiet_NaN();
    if (marker.moved)
    {
      std::ostringstream s;
      s.precision(3);
      s << "marker " << m + 1 << " moved: " << marker.offset << " mm from where the pose puts its CT position "
        << Format(marker.ct) << " (left out of the pose)";
      m_Result.notes.push_back(s.str());
    }
  }
  if (m_Result.degreesOfFreedom == 3)
  {
    std::ostringstream s;
    s << "translations only: " << pairedMarkers(use)
      << " marker(s) paired and kept, fewer than three non-collinear (rotations held at the start)";
    m_Result.notes.push_back(s.str());
  }
  m_Result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

void
MarkerRegistration::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "CTMarkers: " << m_CTMarkers.size() << std::endl;
  os << indent << "MarkerSize: " << m_MarkerSize << std::endl;
  os << indent << "Views: " << m_Views.size() << std::endl;
}
} // namespace itk
