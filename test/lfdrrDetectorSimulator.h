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
#ifndef lfdrrDetectorSimulator_h
#define lfdrrDetectorSimulator_h

// The independent test bench of the detector-image registration: a radiograph simulator that starts from
// plastimatch's exact DRR (not ours, so that a registration is never our renderer agreeing with itself) and
// adds the effects of a flat-panel detector, seeded. Used by the tests and by benchmark/lfdrrDetectorBenchmark.
//
//   line integral p (plastimatch, or a test's synthetic image)
//     + couch p_c            a carbon-fibre couch top in the room frame, exact ray-slab chord
//     -> p_eff = p - b p^2   beam hardening (water-type quadratic)
//     -> P = i0 exp(-p_eff)  primary counts, times the collimator's transmission in the border bands
//     -> S = k G_30mm * P    scatter: the primary blurred by a wide Gaussian, k fixing mean S / mean P
//     -> E = G_0.6px * (P+S) the detector's blur (scintillator light spread)
//     -> I ~ Poisson(E)      quantum noise, std::mt19937_64 seeded
//
// Header-only; the functions below are the pieces, SimulateDetector and SimulateRadiograph the whole.
#include "itkCTVolumeReader.h"
#include "itkImage.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkWarpImageFilter.h"
#include "itkLightFieldDRRCommon.h"
#include "itkPlastimatchProjector.h"
#include "itkProjectionGeometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace lfdrr
{
using DetectorImageType = itk::Image<float, 2>;
using CTImageType = itk::Image<float, 3>;

/** What the simulated detector does to a line-integral image. The defaults are the effects the issue
 * measured on a kV flat panel; every one can be turned off (0, or couch = false) for tests. */
struct DetectorModel
{
  /** Expected counts of an unattenuated, open-field pixel (photons per pixel). */
  double i0{ 4000.0 };
  /** Scatter-to-primary ratio: mean scatter / mean primary over the open (non-collimated) field. */
  double scatterToPrimary{ 0.25 };
  /** Gaussian sigma (mm on the detector) of the scatter's spread: scatter is the primary blurred this wide. */
  double scatterSigma{ 30.0 };
  /** Gaussian sigma (pixels) of the detector's blur, applied to primary + scatter. */
  double blurPixels{ 0.6 };
  /** Beam hardening b of p_eff = p - b p^2 (the line integral's quadratic first-order deviation, the form of
   * water precorrection: G. T. Herman, "Correction for beam hardening in computed tomography", Phys. Med. Biol.
   * 24(1), 1979; M. Kachelriess et al., "Empirical cupping correction", Med. Phys. 33(5), 2006). 0.01 makes
   * the effect 3 % at p = 3. p_eff is held at its maximum beyond p = 1/(2b) (50) to stay monotonic. */
  double beamHardening{ 0.01 };
  /** A flat couch top absent from the CT, fixed in the room (it does not move with the pose): the box
   * y in [couchTop, couchTop + couchThickness] (LPS, +y posterior), x in couchCentreX -/+ couchWidth/2,
   * unbounded in z. */
  bool couch{ true };
  /** Thickness (mm) of the couch top. */
  double couchThickness{ 12.0 };
  /** Mean linear attenuation (/mm) of the couch top: a carbon-fibre sandwich, two ~1 mm skins of carbon fibre
   * (density ~1.6, mu/rho ~0.19 cm^2/g at 60 keV: ~0.03 /mm) around a foam core of negligible attenuation, i.e.
   * ~0.06 through 12 mm at normal incidence, 0.005 /mm averaged over the thickness. */
  double couchAttenuation{ 0.005 };
  /** y (mm) of the couch's patient-side face; NaN: SimulateRadiograph() puts it at the CT's posterior face
   * (CouchTopBelow()); SimulateDetector() refuses NaN when the couch is on. */
  double couchTop{ std::numeric_limits<double>::quiet_NaN() };
  /** Width (mm) of the couch top along x (a treatment couch is about 0.5 m wide). */
  double couchWidth{ 520.0 };
  /** x (mm) of the couch's middle; NaN: the geometry's isocenter. */
  double couchCentreX{ std::numeric_limits<double>::quiet_NaN() };
  /** Width of the collimated band on each side, as a fraction of the detector's width (columns) and height
   * (rows): round(fraction * n) pixels. */
  double collimatorFraction{ 0.06 };
  /** What the collimator's leaves let through of the primary beam. Scatter is not multiplied separately: it is
   * made from the collimated primary, so it falls off into the bands over the scatter's width, as scatter from
   * a collimated beam does. */
  double collimatorTransmission{ 0.02 };
  /** Poisson noise; off gives the expected counts. */
  bool noise{ true };
};

/** Number of pixels of the collimated band on each side of a detector side of n pixels. */
inline unsigned int
CollimatorBand(unsigned int n, double fraction)
{
  return std::min(n / 2, static_cast<unsigned int>(std::lround(std::max(0.0, fraction) * n)));
}

/** True for a pixel (i, j) in a collimated band. */
inline bool
IsCollimated(unsigned int i, unsigned int j, unsigned int nu, unsigned int nv, double fraction)
{
  const unsigned int bu = CollimatorBand(nu, fraction);
  const unsigned int bv = CollimatorBand(nv, fraction);
  return i < bu || i >= nu - bu || j < bv || j >= nv - bv;
}

/** A normalised, sampled Gaussian of sigma `sigma` (pixels), truncated at 4 sigma; {1} for sigma <= 0. */
inline std::vector<double>
GaussianKernel(double sigma)
{
  if (!(sigma > 0.0))
  {
    return { 1.0 };
  }
  const int           radius = std::max(1, static_cast<int>(std::ceil(4.0 * sigma)));
  std::vector<double> kernel(2 * radius + 1);
  double              sum = 0.0;
  for (int k = -radius; k <= radius; ++k)
  {
    kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    sum += kernel[k + radius];
  }
  for (auto & w : kernel)
  {
    w /= sum;
  }
  return kernel;
}

/** Blurs an nu x nv image (i fastest) with a separable Gaussian of sigmas (sigmaU, sigmaV) pixels, in place,
 * conserving the total: each pixel spreads its value over the pixels its kernel reaches inside the image, with
 * the kernel renormalised to them (so near an edge nothing leaks out). Inside, this is the plain convolution. */
inline void
BlurConservingTotal(std::vector<double> & image, std::size_t nu, std::size_t nv, double sigmaU, double sigmaV)
{
  const auto pass = [&image](std::size_t                 n,
                             std::size_t                 lines,
                             std::size_t                 stride,
                             std::size_t                 lineStride,
                             const std::vector<double> & kernel) {
    const long          radius = static_cast<long>(kernel.size() / 2);
    std::vector<double> line(n);
    for (std::size_t l = 0; l < lines; ++l)
    {
      double * base = image.data() + l * lineStride;
      std::fill(line.begin(), line.end(), 0.0);
      for (long i = 0; i < static_cast<long>(n); ++i)
      {
        const long lo = std::max(-radius, -i);
        const long hi = std::min(radius, static_cast<long>(n) - 1 - i);
        double     norm = 0.0;
        for (long k = lo; k <= hi; ++k)
        {
          norm += kernel[k + radius];
        }
        const double value = base[i * stride] / norm;
        for (long k = lo; k <= hi; ++k)
        {
          line[i + k] += value * kernel[k + radius];
        }
      }
      for (std::size_t i = 0; i < n; ++i)
      {
        base[i * stride] = line[i];
      }
    }
  };
  if (sigmaU > 0.0)
  {
    pass(nu, nv, 1, nu, GaussianKernel(sigmaU));
  }
  if (sigmaV > 0.0)
  {
    pass(nv, nu, nu, 1, GaussianKernel(sigmaV));
  }
}

/** Length (mm) of the segment from `source` to `pixel` inside the couch box of `model` (an exact ray-box
 * intersection by the slab method: y and x bounded, z not). */
inline double
CouchPathLength(const itk::ProjectionGeometry::PointType & source, const itk::ProjectionGeometry::PointType & pixel,
                const DetectorModel & model, double centreX)
{
  const double lo[2] = { centreX - 0.5 * model.couchWidth, model.couchTop };
  const double hi[2] = { centreX + 0.5 * model.couchWidth, model.couchTop + model.couchThickness };
  double       t0 = 0.0;
  double       t1 = 1.0;
  for (int a = 0; a < 2; ++a)
  {
    const double s = source[a];
    const double d = pixel[a] - source[a];
    if (d == 0.0)
    {
      if (s < lo[a] || s > hi[a])
      {
        return 0.0;
      }
      continue;
    }
    double ta = (lo[a] - s) / d;
    double tb = (hi[a] - s) / d;
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? (t1 - t0) * (pixel - source).GetNorm() : 0.0;
}

/** y of the posterior face of a CT's bounding box (world, mm): where a patient's couch top begins. */
inline double
CouchTopBelow(const itk::ImageBase<3> * ct)
{
  double top = -std::numeric_limits<double>::infinity();
  for (const auto & corner : itk::ProjectionGeometry::ImageCorners(ct))
  {
    top = std::max(top, corner[1]);
  }
  return top;
}

/** p - b p^2, held at its maximum 1/(4b) from p = 1/(2b) on (monotonic). */
inline double
BeamHardened(double p, double b)
{
  if (!(b > 0.0))
  {
    return p;
  }
  const double q = std::min(p, 0.5 / b);
  return q - b * q * q;
}

namespace detail
{
inline void
CheckGrid(const DetectorImageType * image, const itk::ProjectionGeometry & geometry)
{
  if (image == nullptr)
  {
    lfdrrExceptionMacro("SimulateDetector: no line-integral image");
  }
  const auto & size = image->GetBufferedRegion().GetSize();
  const auto & n = geometry.GetDetectorSize();
  if (size[0] != n[0] || size[1] != n[1])
  {
    lfdrrExceptionMacro("SimulateDetector: the line-integral image has "
                        << size[0] << " x " << size[1] << " pixels, the detector " << n[0] << " x " << n[1]);
  }
}

inline DetectorImageType::Pointer
ImageOnGridOf(const DetectorImageType * like, const std::vector<double> & values)
{
  auto image = DetectorImageType::New();
  image->CopyInformation(like);
  image->SetRegions(like->GetBufferedRegion());
  image->Allocate();
  std::transform(
    values.begin(), values.end(), image->GetBufferPointer(), [](double v) { return static_cast<float>(v); });
  return image;
}
} // namespace detail

/** The expected counts (no noise) of the detector for a line-integral image on the geometry's detector grid. */
inline std::vector<double>
ExpectedCounts(const DetectorImageType * lineIntegrals, const itk::ProjectionGeometry & geometry,
               const DetectorModel & model)
{
  detail::CheckGrid(lineIntegrals, geometry);
  if (model.couch && !std::isfinite(model.couchTop))
  {
    lfdrrExceptionMacro("SimulateDetector: the couch is on but couchTop is not set");
  }
  const unsigned int  nu = geometry.GetDetectorSize()[0];
  const unsigned int  nv = geometry.GetDetectorSize()[1];
  const double        centreX = std::isfinite(model.couchCentreX) ? model.couchCentreX : geometry.GetIsocenter()[0];
  const float *       p = lineIntegrals->GetBufferPointer();
  std::vector<double> primary(std::size_t(nu) * nv);
  for (unsigned int j = 0; j < nv; ++j)
  {
    for (unsigned int i = 0; i < nu; ++i)
    {
      const std::size_t k = i + std::size_t(nu) * j;
      double            total = p[k];
      if (model.couch)
      {
        total += model.couchAttenuation *
                 CouchPathLength(geometry.GetSourcePoint(), geometry.GetPixelCenter(i, j), model, centreX);
      }
      primary[k] = model.i0 * std::exp(-BeamHardened(total, model.beamHardening));
      if (IsCollimated(i, j, nu, nv, model.collimatorFraction))
      {
        primary[k] *= model.collimatorTransmission;
      }
    }
  }
  std::vector<double> expected = primary;
  if (model.scatterToPrimary > 0.0)
  {
    std::vector<double> scatter = primary;
    const auto &        spacing = geometry.GetDetectorSpacing();
    BlurConservingTotal(scatter, nu, nv, model.scatterSigma / spacing[0], model.scatterSigma / spacing[1]);
    double sumPrimary = 0.0, sumScatter = 0.0;
    for (unsigned int j = 0; j < nv; ++j)
    {
      for (unsigned int i = 0; i < nu; ++i)
      {
        if (!IsCollimated(i, j, nu, nv, model.collimatorFraction))
        {
          sumPrimary += primary[i + std::size_t(nu) * j];
          sumScatter += scatter[i + std::size_t(nu) * j];
        }
      }
    }
    const double scale = sumScatter > 0.0 ? model.scatterToPrimary * sumPrimary / sumScatter : 0.0;
    for (std::size_t k = 0; k < expected.size(); ++k)
    {
      expected[k] += scale * scatter[k];
    }
  }
  BlurConservingTotal(expected, nu, nv, model.blurPixels, model.blurPixels);
  return expected;
}

/** The detector's image (float counts, on the grid of `lineIntegrals`) of a line-integral image: ExpectedCounts()
 * with Poisson noise drawn from std::mt19937_64(seed), pixel by pixel in buffer order, so one seed gives one image
 * (for one standard library). */
inline DetectorImageType::Pointer
SimulateDetector(const DetectorImageType * lineIntegrals, const itk::ProjectionGeometry & geometry,
                 const DetectorModel & model, std::uint64_t seed)
{
  std::vector<double> counts = ExpectedCounts(lineIntegrals, geometry, model);
  if (model.noise)
  {
    std::mt19937_64 rng(seed);
    for (auto & c : counts)
    {
      c = c > 0.0 ? static_cast<double>(std::poisson_distribution<long long>(c)(rng)) : 0.0;
    }
  }
  return detail::ImageOnGridOf(lineIntegrals, counts);
}

/** The path of a copy of `ct` that plastimatch reads correctly: `ctPath` itself when the direction matrix is the
 * identity; otherwise, for a signed permutation (flipped or swapped axes), an exact identity-direction copy
 * written to `<workFolder>/ct_identity_direction.mha`: the same voxels with the indices reversed along flipped
 * axes and the origin moved so that every voxel keeps its physical position (no interpolation). plastimatch
 * ignores the direction matrix. Throws for an oblique direction, which no copy without resampling can fix. */
inline std::string
IdentityDirectionCopy(const std::string & ctPath, const CTImageType * ct, const std::string & workFolder)
{
  const auto & direction = ct->GetDirection();
  bool         identity = true;
  // axisOf[r]: the CT axis along world axis r; flip[r]: whether it runs backwards.
  int  axisOf[3] = { -1, -1, -1 };
  bool flip[3] = { false, false, false };
  for (unsigned int a = 0; a < 3; ++a)
  {
    int row = -1;
    for (unsigned int r = 0; r < 3; ++r)
    {
      identity = identity && std::abs(direction[r][a] - (r == a ? 1.0 : 0.0)) < 1e-9;
      if (std::abs(std::abs(direction[r][a]) - 1.0) < 1e-6)
      {
        row = static_cast<int>(r);
      }
      else if (std::abs(direction[r][a]) > 1e-6)
      {
        lfdrrExceptionMacro(ctPath << ": an oblique direction matrix; plastimatch would ignore it");
      }
    }
    if (row < 0 || axisOf[row] >= 0)
    {
      lfdrrExceptionMacro(ctPath << ": the direction matrix is not a signed permutation");
    }
    axisOf[row] = static_cast<int>(a);
    flip[row] = direction[row][a] < 0.0;
  }
  if (identity)
  {
    return ctPath;
  }
  const auto &             size = ct->GetLargestPossibleRegion().GetSize();
  CTImageType::SizeType    outSize;
  CTImageType::SpacingType outSpacing;
  CTImageType::IndexType   corner; // the CT index that becomes the copy's index 0
  for (unsigned int r = 0; r < 3; ++r)
  {
    const int a = axisOf[r];
    outSize[r] = size[a];
    outSpacing[r] = ct->GetSpacing()[a];
    corner[a] = flip[r] ? static_cast<long>(size[a]) - 1 : 0;
  }
  CTImageType::PointType origin;
  ct->TransformIndexToPhysicalPoint(corner, origin);
  auto copy = CTImageType::New();
  copy->SetRegions(CTImageType::RegionType(outSize));
  copy->SetSpacing(outSpacing);
  copy->SetOrigin(origin);
  copy->Allocate();
  itk::ImageRegionConstIteratorWithIndex<CTImageType> it(ct, ct->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto &           index = it.GetIndex();
    CTImageType::IndexType out;
    for (unsigned int r = 0; r < 3; ++r)
    {
      const int a = axisOf[r];
      out[r] = flip[r] ? static_cast<long>(size[a]) - 1 - index[a] : index[a];
    }
    copy->SetPixel(out, it.Get());
  }
  const std::string path = workFolder + "/ct_identity_direction.mha";
  itk::WriteImage(copy, path);
  return path;
}

/** plastimatch's line integrals -P preprocess (its default) are sum(l_cm * 0.022 (1 + HU/1000)), HU > -800:
 * lengths in cm with a mu in /mm. Times this factor they are line integrals (dimensionless) with plastimatch's
 * mu_water = 0.022 /mm; our ray caster's default is 0.02 /mm, so the two differ by about 1.1 (less in lung,
 * which plastimatch counts as air below -800 HU). Measured on a water cube with plastimatch 1.9.4. */
constexpr double PlastimatchToLineIntegral = 10.0;

/** plastimatch's exact DRR (`plastimatch drr -i exact`, its own HU conversion) of the CT in `ctPath` (read as
 * `ct`) at `pose`, on the geometry's detector grid, as line integrals (PlastimatchToLineIntegral). A CT with a
 * flipped or permuted direction matrix is rendered from IdentityDirectionCopy() in `workFolder`. Throws when
 * plastimatch is missing or fails. */
inline DetectorImageType::Pointer
RenderPlastimatch(const std::string & ctPath, const CTImageType * ct, const itk::ProjectionGeometry & geometry,
                  const itk::ProjectionGeometry::PoseType & pose, const std::string & workFolder)
{
  const std::string path = IdentityDirectionCopy(ctPath, ct, workFolder);
  auto              drr = itk::PlastimatchProjector::Render(path, geometry, pose, workFolder);
  if (!drr)
  {
    lfdrrExceptionMacro(path << ": plastimatch drr failed"
                             << (itk::PlastimatchProjector::IsAvailable() ? "" : " (plastimatch is not installed)"));
  }
  float * value = drr->GetBufferPointer();
  for (std::size_t k = 0; k < drr->GetBufferedRegion().GetNumberOfPixels(); ++k)
  {
    value[k] = static_cast<float>(value[k] * PlastimatchToLineIntegral);
  }
  return drr;
}

/** A simulated radiograph in detector intensities: RenderPlastimatch() then SimulateDetector(). The couch top,
 * when the model leaves it unset, lies at the CT's posterior face (CouchTopBelow()) in the room frame. */
inline DetectorImageType::Pointer
SimulateRadiograph(const std::string & ctPath, const CTImageType * ct, const itk::ProjectionGeometry & geometry,
                   const itk::ProjectionGeometry::PoseType & pose, const DetectorModel & model, std::uint64_t seed,
                   const std::string & workFolder)
{
  DetectorModel placed = model;
  if (placed.couch && !std::isfinite(placed.couchTop))
  {
    placed.couchTop = CouchTopBelow(ct);
  }
  return SimulateDetector(RenderPlastimatch(ctPath, ct, geometry, pose, workFolder), geometry, placed, seed);
}

/** A breathing-like deformation of the CT that leaves one bone rigid: the "treatment-day" anatomy whose radiographs
 * a registration of the planning CT is to match on that bone. Tissue displacement u(p) (mm, LPS):
 *
 *   u(p) = w(p) m(p) ( 0, -anterior a(y), -inferior b(z) )
 *
 * - a(y) = S((yPost - y) / (yPost - yAnt)): 0 at the CT's posterior face, 1 at its anterior face (the chest wall
 *   rises, -y is anterior);
 * - b(z) = S((zSup - z) / (zSup - zInf)): 0 at the CT's superior face, 1 at its inferior face (the diaphragm and
 *   the lower chest descend, -z is inferior);
 * - w(p) = S(d(p) / decay), d the distance (mm) from p to the rigid box: exactly 0 inside it (the bone does not
 *   move), 1 from `decay` mm away;
 * - m(p) = 1 - modulation (1 + sin(k . p + phi)) / 2 in [1 - modulation, 1], the seeded part: a wave of random
 *   direction k (wavelength 150 to 300 mm) and phase phi (std::mt19937_64);
 * - S(t) = 3 t^2 - 2 t^3 on [0, 1] (0 below, 1 above): smooth, so the warp folds nothing.
 *
 * The largest anterior displacement is `anterior` mm, the largest inferior one `inferior` mm; neither is exceeded.
 * The CT's faces are those of its voxel centres' bounding box (world mm; the CT's direction is ignored for them). */
struct BreathingDeformation
{
  double                anterior{ 6.0 };                  //!< mm, at the anterior face
  double                inferior{ 12.0 };                 //!< mm, at the inferior face
  std::array<double, 6> rigidBox{ { 0, 0, 0, 0, 0, 0 } }; //!< x0, y0, z0, x1, y1, z1 (world mm): does not move
  double                decay{ 40.0 };      //!< mm from the box over which the motion rises to its full value
  double                modulation{ 0.15 }; //!< the seeded wave's depth
  std::uint64_t         seed{ 1 };
};

/** The world bounds of the voxel centres of `ct`: x0, y0, z0, x1, y1, z1. */
inline std::array<double, 6>
VoxelCentreBounds(const itk::ImageBase<3> * ct)
{
  std::array<double, 6> b{ { std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity() } };
  const auto &          region = ct->GetLargestPossibleRegion();
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    itk::ImageBase<3>::IndexType index;
    for (unsigned int i = 0; i < 3; ++i)
    {
      index[i] = region.GetIndex()[i] + (((corner >> i) & 1u) ? static_cast<long>(region.GetSize()[i]) - 1 : 0);
    }
    itk::ImageBase<3>::PointType p;
    ct->TransformIndexToPhysicalPoint(index, p);
    for (unsigned int i = 0; i < 3; ++i)
    {
      b[i] = std::min(b[i], p[i]);
      b[i + 3] = std::max(b[i + 3], p[i]);
    }
  }
  return b;
}

/** The breathing motion of one CT: BreathingDeformation evaluated at points (see there). */
class BreathingMotion
{
public:
  BreathingMotion(const BreathingDeformation & d, const std::array<double, 6> & ctBounds)
    : m_D(d)
    , m_Bounds(ctBounds)
  {
    for (unsigned int i = 0; i < 3; ++i)
    {
      if (!(d.rigidBox[i] <= d.rigidBox[i + 3]))
      {
        lfdrrExceptionMacro("rigid box: x0,y0,z0 must not lie above x1,y1,z1");
      }
    }
    if (!(d.decay > 0.0) || !(d.modulation >= 0.0 && d.modulation <= 1.0) || !(d.anterior >= 0.0) ||
        !(d.inferior >= 0.0))
    {
      lfdrrExceptionMacro("breathing deformation: decay > 0, modulation in [0, 1], amplitudes >= 0");
    }
    std::mt19937_64                        random(d.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // A direction uniform on the sphere, a wavelength in [150, 300] mm, a phase in [0, 2 pi).
    const double z = 2.0 * unit(random) - 1.0, phi = 2.0 * itk::Math::pi * unit(random);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double wavelength = 150.0 + 150.0 * unit(random);
    const double k = 2.0 * itk::Math::pi / wavelength;
    m_K = { { k * r * std::cos(phi), k * r * std::sin(phi), k * z } };
    m_Phase = 2.0 * itk::Math::pi * unit(random);
  }

  static double
  Smooth(double t)
  {
    t = std::min(1.0, std::max(0.0, t));
    return t * t * (3.0 - 2.0 * t);
  }

  /** Distance (mm) from p to the rigid box, 0 inside. */
  double
  DistanceToRigidBox(const double p[3]) const
  {
    double d2 = 0.0;
    for (unsigned int i = 0; i < 3; ++i)
    {
      const double out = std::max({ m_D.rigidBox[i] - p[i], 0.0, p[i] - m_D.rigidBox[i + 3] });
      d2 += out * out;
    }
    return std::sqrt(d2);
  }

  /** The tissue displacement u(p) (mm): where the anatomy at p on the planning day lies on the treatment day,
   * minus p. */
  std::array<double, 3>
  Displacement(const double p[3]) const
  {
    const double w = Smooth(this->DistanceToRigidBox(p) / m_D.decay);
    if (w == 0.0)
    {
      return { { 0.0, 0.0, 0.0 } };
    }
    const double wave = std::sin(m_K[0] * p[0] + m_K[1] * p[1] + m_K[2] * p[2] + m_Phase);
    const double m = 1.0 - m_D.modulation * 0.5 * (1.0 + wave);
    const double yAnt = m_Bounds[1], yPost = m_Bounds[4], zInf = m_Bounds[2], zSup = m_Bounds[5];
    const double a = yPost > yAnt ? Smooth((yPost - p[1]) / (yPost - yAnt)) : 0.0;
    const double b = zSup > zInf ? Smooth((zSup - p[2]) / (zSup - zInf)) : 0.0;
    return { { 0.0, -m_D.anterior * a * w * m, -m_D.inferior * b * w * m } };
  }

private:
  BreathingDeformation  m_D;
  std::array<double, 6> m_Bounds;
  std::array<double, 3> m_K{ { 0, 0, 0 } };
  double                m_Phase{ 0.0 };
};

using DisplacementFieldType = itk::Image<itk::Vector<double, 3>, 3>;

/** The warp field of WarpImageFilter on the CT's grid, D(q) = -u(q): the filter reads the output at q from the
 * input at q + D(q), so the treatment-day CT at q is the planning CT at q - u(q), the anatomy moved by u to first
 * order (exactly where u is constant; inside the rigid box, where u = 0, the two CTs are the same voxels). */
inline DisplacementFieldType::Pointer
BreathingWarpField(const CTImageType * ct, const BreathingDeformation & d)
{
  const BreathingMotion motion(d, VoxelCentreBounds(ct));
  auto                  field = DisplacementFieldType::New();
  field->CopyInformation(ct);
  field->SetRegions(ct->GetLargestPossibleRegion());
  field->Allocate();
  itk::ImageRegionIteratorWithIndex<DisplacementFieldType> it(field, field->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    CTImageType::PointType q;
    field->TransformIndexToPhysicalPoint(it.GetIndex(), q);
    const auto                       u = motion.Displacement(q.GetDataPointer());
    DisplacementFieldType::PixelType v;
    for (unsigned int i = 0; i < 3; ++i)
    {
      v[i] = -u[i];
    }
    it.Set(v);
  }
  return field;
}

/** The treatment-day CT: `ct` warped by the breathing motion with ITK's WarpImageFilter (linear interpolation,
 * -1000 HU where the field reads outside the CT), on the CT's grid. */
inline CTImageType::Pointer
BreathingCT(const CTImageType * ct, const BreathingDeformation & d)
{
  auto warp = itk::WarpImageFilter<CTImageType, CTImageType, DisplacementFieldType>::New();
  warp->SetInput(ct);
  warp->SetDisplacementField(BreathingWarpField(ct, d));
  warp->SetOutputParametersFromImage(ct);
  warp->SetEdgePaddingValue(-1000.0f);
  warp->Update();
  CTImageType::Pointer out = warp->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** BreathingCT() written to `<workFolder>/ct_breathing.mha`, for plastimatch; returns the path. */
inline std::string
WriteBreathingCT(const CTImageType * ct, const BreathingDeformation & d, const std::string & workFolder)
{
  const std::string path = workFolder + "/ct_breathing.mha";
  itk::WriteImage(BreathingCT(ct, d), path);
  return path;
}

/** The mTRE points of a box (x0, y0, z0, x1, y1, z1, world mm): a 5 x 5 x 5 grid from 10 % to 90 % of each of its
 * sides, as PoseErrorMeasures::TargetPoints places them over a whole CT. */
inline std::vector<itk::ProjectionGeometry::PointType>
BoxTargetPoints(const std::array<double, 6> & box)
{
  std::vector<itk::ProjectionGeometry::PointType> points;
  for (int z = 0; z < 5; ++z)
  {
    for (int y = 0; y < 5; ++y)
    {
      for (int x = 0; x < 5; ++x)
      {
        const int                          q[3] = { x, y, z };
        itk::ProjectionGeometry::PointType p;
        for (unsigned int d = 0; d < 3; ++d)
        {
          p[d] = box[d] + (box[d + 3] - box[d]) * (0.1 + 0.2 * q[d]);
        }
        points.push_back(p);
      }
    }
  }
  return points;
}

/** The chest CT of the real-data tests (chest_ct_1p5mm.nii.gz, LPS): a box about its thoracic spine, vertebral
 * bodies and posterior elements (read off its axial and sagittal slices), the whole height of the CT. */
constexpr std::array<double, 6> ChestSpineBox{ { -22.0, -135.0, 540.0, 16.0, -66.0, 787.0 } };
/** The vertebrae of ChestSpineBox alone, the box that registers them: its anterior face 16 mm further back, behind
 * the vertebral bodies' front (y about -117 mm), so that it holds none of the contrast-filled left atrium (about
 * 490 HU, reaching y = -122 mm at z = 665 mm), which ChestSpineBox cuts. */
constexpr std::array<double, 6> ChestVertebraeBox{ { -22.0, -119.0, 540.0, 16.0, -66.0, 787.0 } };
// Gold seeds: the test bench of marker detection and registration. A seed is a gold cylinder (1 mm x 3 mm by
// default) implanted into two copies of a CT: the planning CT, as a scanner shows it, and the anatomy the
// radiographs are rendered from, where it attenuates as a dense metal does. Voxels take the seed's volume fraction
// f (5 x 5 x 5 samples a voxel): the partial volume at its edges.

/** What the planning CT's reconstruction gives a voxel full of gold before the scanner's 12-bit range clips it to
 * GoldScannerMaximumHU; the seed is seen through the scanner's blur (GoldScannerBlurMm): its core saturates, as
 * seeds do on a CT (their blooming), and its edges keep partial values, f x 8000 HU above the tissue with f the
 * blurred seed fraction. */
constexpr double GoldScannerHU = 8000.0;
/** The Gaussian sigma (mm) of the planning scanner's point spread (a FWHM of 1.2 mm, a body CT's resolution). */
constexpr double GoldScannerBlurMm = 0.5;
/** The largest value a 12-bit CT stores (HU): a seed saturates at it. */
constexpr double GoldScannerMaximumHU = 3071.0;
/** Gold in the radiographs' anatomy (HU equivalent): mu = 0.02 (1 + 200000/1000) = 4.0 /mm with the ray caster's
 * water (4.4 /mm with plastimatch's), under half of gold's 8.7 /mm at 60 keV (19.3 g/cm^3 x 4.5 cm^2/g): a seed's
 * line integral across its 1 mm is about 3, not 7, fainter than gold so that detection is not tested at a contrast
 * easier than a real seed's. Float CTs hold it (a 16-bit CT would not). */
constexpr double GoldRadiographHU = 200000.0;

/** One seed: its centre (world mm), the direction of its length (any length, not zero), its size (mm). */
struct GoldSeed
{
  itk::Point<double, 3>  centre;
  itk::Vector<double, 3> axis{ 1.0 };
  double                 length{ 3.0 };
  double                 diameter{ 1.0 };
};

/** `count` seeds about `centre`, seeded: each centre uniform in a cube of side 2 `spread` mm about it (at least
 * `separation` mm from the others), each axis uniform on the sphere; 1 mm x 3 mm. Throws after 10000 draws where
 * they do not fit. */
inline std::vector<GoldSeed>
PlaceSeeds(const itk::Point<double, 3> & centre, unsigned int count, double spread, double separation,
           std::uint64_t seed)
{
  std::mt19937_64                        random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double>       normal;
  std::vector<GoldSeed>                  seeds;
  for (int draw = 0; seeds.size() < count; ++draw)
  {
    if (draw > 10000)
    {
      lfdrrExceptionMacro("PlaceSeeds: " << count << " seeds " << separation << " mm apart do not fit " << 2 * spread
                                         << " mm");
    }
    GoldSeed s;
    for (unsigned int d = 0; d < 3; ++d)
    {
      s.centre[d] = centre[d] + spread * uniform(random);
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      s.axis[d] = normal(random);
    }
    bool apart = s.axis.GetNorm() > 1e-6;
    for (const auto & other : seeds)
    {
      apart = apart && s.centre.EuclideanDistanceTo(other.centre) >= separation;
    }
    if (apart)
    {
      s.axis.Normalize();
      seeds.push_back(s);
    }
  }
  return seeds;
}

/** The fraction of the voxel at `index` of `image` inside the cylinder `s`, by 5 x 5 x 5 samples; with `blur` > 0
 * (mm) the cylinder seen through a Gaussian of that sigma: at each sample the product of the Gaussian's mass within
 * the seed's length and within its diameter (the radial part as across a slab of that width, an approximation good
 * to a few percent of the peak). */
inline double
SeedFraction(const itk::ImageBase<3> * image, const itk::Index<3> & index, const GoldSeed & s, double blur = 0.0)
{
  constexpr int          n = 5;
  itk::Vector<double, 3> axis = s.axis;
  axis.Normalize();
  const double radius = 0.5 * s.diameter, half = 0.5 * s.length;
  auto         within = [blur](double x, double h) { // the mass of N(x, blur^2) in [-h, h]
    if (blur <= 0.0)
    {
              return std::abs(x) <= h ? 1.0 : 0.0;
    }
    const double k = 1.0 / (blur * std::sqrt(2.0));
    return 0.5 * (std::erf((h - x) * k) + std::erf((h + x) * k));
  };
  double sum = 0.0;
  for (int a = 0; a < n; ++a)
  {
    for (int b = 0; b < n; ++b)
    {
      for (int c = 0; c < n; ++c)
      {
        itk::ContinuousIndex<double, 3> q;
        q[0] = index[0] - 0.5 + (a + 0.5) / n;
        q[1] = index[1] - 0.5 + (b + 0.5) / n;
        q[2] = index[2] - 0.5 + (c + 0.5) / n;
        itk::Point<double, 3> p;
        image->TransformContinuousIndexToPhysicalPoint(q, p);
        const itk::Vector<double, 3> r = p - s.centre;
        const double                 t = r * axis;
        const double                 radial = std::sqrt(std::max(0.0, r.GetSquaredNorm() - t * t));
        sum +=
          blur > 0.0 ? within(t, half) * within(radial, radius) : (std::abs(t) <= half && radial <= radius ? 1.0 : 0.0);
      }
    }
  }
  return sum / (n * n * n);
}

/** Implants `seeds` into `ct` in place: each voxel v becomes min(maximum, v + f (hu - v)), f its seed fraction
 * (SeedFraction, blurred by `blur` mm). GoldScannerHU, GoldScannerMaximumHU and GoldScannerBlurMm give the planning
 * CT; GoldRadiographHU, no maximum (infinity) and no blur the radiographs' anatomy (the detector model blurs). */
inline void
ImplantSeeds(CTImageType * ct, const std::vector<GoldSeed> & seeds, double hu,
             double maximum = std::numeric_limits<double>::infinity(), double blur = 0.0)
{
  const auto region = ct->GetLargestPossibleRegion();
  for (const auto & s : seeds)
  {
    // The voxels about the seed's bounding sphere.
    const double  reach = 0.5 * std::hypot(s.length, s.diameter) + 1e-9;
    itk::Index<3> lo, hi;
    for (int corner = 0; corner < 8; ++corner)
    {
      itk::Point<double, 3> p;
      for (unsigned int d = 0; d < 3; ++d)
      {
        p[d] = s.centre[d] + ((corner >> d) & 1 ? reach : -reach);
      }
      itk::ContinuousIndex<double, 3> q;
      ct->TransformPhysicalPointToContinuousIndex(p, q);
      for (unsigned int d = 0; d < 3; ++d)
      {
        const auto l = static_cast<itk::IndexValueType>(std::floor(q[d])) - 1;
        const auto h = static_cast<itk::IndexValueType>(std::ceil(q[d])) + 1;
        lo[d] = corner == 0 ? l : std::min(lo[d], l);
        hi[d] = corner == 0 ? h : std::max(hi[d], h);
      }
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      lo[d] = std::max(lo[d], region.GetIndex(d));
      hi[d] = std::min(hi[d], region.GetIndex(d) + static_cast<itk::IndexValueType>(region.GetSize(d)) - 1);
    }
    itk::Index<3> index;
    for (index[2] = lo[2]; index[2] <= hi[2]; ++index[2])
    {
      for (index[1] = lo[1]; index[1] <= hi[1]; ++index[1])
      {
        for (index[0] = lo[0]; index[0] <= hi[0]; ++index[0])
        {
          const double f = SeedFraction(ct, index, s, blur);
          if (f > 1e-4)
          {
            const double v = ct->GetPixel(index);
            ct->SetPixel(index, static_cast<float>(std::min(maximum, v + f * (hu - v))));
          }
        }
      }
    }
  }
}

/** A CT with seeds: the planning CT (GoldScannerHU through GoldScannerBlurMm, saturated at GoldScannerMaximumHU) and
 * the radiographs' anatomy (GoldRadiographHU), the seeds where each has them. */
struct SeededCT
{
  CTImageType::Pointer  planning;
  CTImageType::Pointer  anatomy;
  std::vector<GoldSeed> planningSeeds;
  std::vector<GoldSeed> anatomySeeds; //!< the planning seeds, the migrated one moved
};

/** Implants `seeds` into copies of `ct`; seed number `migrated` (none where out of range, -1 say) lies `shift` mm
 * away in the anatomy: the seed that migrated between planning and treatment. */
inline SeededCT
SeedCT(const CTImageType * ct, const std::vector<GoldSeed> & seeds, int migrated = -1,
       const itk::Vector<double, 3> & shift = itk::Vector<double, 3>(0.0))
{
  auto copy = [ct]() {
    auto image = CTImageType::New();
    image->CopyInformation(ct);
    image->SetRegions(ct->GetLargestPossibleRegion());
    image->Allocate();
    std::copy(ct->GetBufferPointer(),
              ct->GetBufferPointer() + ct->GetBufferedRegion().GetNumberOfPixels(),
              image->GetBufferPointer());
    return image;
  };
  SeededCT result;
  result.planningSeeds = seeds;
  result.anatomySeeds = seeds;
  if (migrated >= 0 && migrated < static_cast<int>(seeds.size()))
  {
    result.anatomySeeds[migrated].centre += shift;
  }
  result.planning = copy();
  ImplantSeeds(result.planning, result.planningSeeds, GoldScannerHU, GoldScannerMaximumHU, GoldScannerBlurMm);
  result.anatomy = copy();
  ImplantSeeds(result.anatomy, result.anatomySeeds, GoldRadiographHU);
  return result;
}

} // namespace lfdrr

#endif
