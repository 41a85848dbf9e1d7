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
#include "itkRadiographRegistration.h"
#include "itkRadiographMarkerDetector.h"
#include "itkPoseErrorMeasures.h"
#include "itkExactRayCastInterpolateImageFunction.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldInterpolateImageFunction.h"
#include "itkRayCastCorrection.h"
#include "itkRegistrationPyramid.h"
#include "itkRegistrationResultJSON.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace itk
{
namespace
{
// Bone-dark: the line integrals negated, so that bone is bright as in a DRR.
void
InvertView(RadiographPreparation::PreparedView & view)
{
  using RadiographType = RadiographRegistration::RadiographType;
  const float *     a = view.lineIntegrals->GetBufferPointer();
  const std::size_t n = view.use.size();
  auto              inverted = RadiographType::New();
  inverted->CopyInformation(view.lineIntegrals);
  inverted->SetRegions(view.lineIntegrals->GetLargestPossibleRegion());
  inverted->Allocate();
  std::transform(a, a + n, inverted->GetBufferPointer(), [](float v) { return -v; });
  view.lineIntegrals = inverted;
  RadiographPreparation::MakeFixedImageAndMask(view);
}
} // namespace

// ReuseAcrossUpdates: each view's polarity as an Update() decided it, and what it was decided for (the views'
// objects are held, so that a new object at an old address is not taken for the old one).
struct RadiographRegistration::Reused
{
  struct ViewPolarity
  {
    ProjectionGeometry::ConstPointer geometry;
    LightSlab::ConstPointer          slab;
    MaskImageType::ConstPointer      mask;
    RadiographPreparation::ROIType   roi;
    double                           correlation{ 0.0 };
    bool                             inverted{ false };
  };
  std::vector<ViewPolarity> views;
  CTImageType::ConstPointer ct;
  Settings                  settings;
  bool                      factory{ false }; // an interpolator factory set: one cannot compare two
  bool                      convertHUToAttenuation{ true };
  double                    waterAttenuation{ 0.0 };

  // Whether what decides a polarity (the preparation, the renderer; not the start) is as it was.
  bool
  Matches(const RadiographRegistration & r) const
  {
    const Settings & a = settings;
    const Settings & b = r.m_Settings;
    // The region as CTRegion compares it (its canonical text: every field that changes a DRR, the taper included).
    if (views.size() != r.m_Views.size() || ct != r.m_CT || factory != static_cast<bool>(r.m_InterpolatorFactory) ||
        convertHUToAttenuation != r.m_ConvertHUToAttenuation || waterAttenuation != r.m_WaterAttenuation ||
        a.radiograph != b.radiograph || a.i0 != b.i0 || a.collimator != b.collimator || a.ctRegion != b.ctRegion)
    {
      return false;
    }
    for (std::size_t k = 0; k < views.size(); ++k)
    {
      const ViewPolarity & v = views[k];
      const View &         w = r.m_Views[k];
      if (v.geometry != w.geometry || v.slab != w.slab || v.mask != w.mask || v.roi != w.roi)
      {
        return false;
      }
    }
    return true;
  }
};

RadiographRegistration::RadiographRegistration()
  : m_Optimizer(PowellOptimizer::New())
{}

RadiographRegistration::PoseType
RadiographRegistration::TurnedPose(const PoseType & pose, unsigned int axis, double degrees,
                                   const std::array<double, 3> & offset)
{
  if (axis > 2)
  {
    lfdrrExceptionMacro("the axis of a turn is 0 (x), 1 (y) or 2 (z), not " << axis);
  }
  // The turn w about the point c + d moves the pose's translation by -w x d, to first order.
  double w[3] = { 0.0, 0.0, 0.0 };
  w[axis] = degrees * Math::pi / 180.0;
  const double shift[3] = { w[1] * offset[2] - w[2] * offset[1],
                            w[2] * offset[0] - w[0] * offset[2],
                            w[0] * offset[1] - w[1] * offset[0] };
  PoseType     turned = pose;
  turned[3 + axis] += degrees;
  for (int a = 0; a < 3; ++a)
  {
    turned[a] -= shift[a];
  }
  return turned;
}

void
RadiographRegistration::SetTrustRegion(const RangeType & halfWidths)
{
  for (const double h : halfWidths)
  {
    if (!(h > 0.0 && std::isfinite(h)))
    {
      lfdrrExceptionMacro("the trust region's half-widths must be positive and finite, not " << h);
    }
  }
  m_TrustRegion = halfWidths;
  this->Modified();
}

void
RadiographRegistration::ClearTrustRegion()
{
  m_TrustRegion.reset();
  this->Modified();
}

void
RadiographRegistration::AddView(const View & view)
{
  if (m_Views.size() >= MultiViewMetricType::MaximumNumberOfViews)
  {
    lfdrrExceptionMacro("at most " << MultiViewMetricType::MaximumNumberOfViews << " views");
  }
  m_Views.push_back(view);
  this->Modified();
}

void
RadiographRegistration::RemoveAllViews()
{
  m_Views.clear();
  m_Result.views.clear();
  this->Modified();
}

auto
RadiographRegistration::GetView(unsigned int view) const -> const View &
{
  if (view >= m_Views.size())
  {
    lfdrrExceptionMacro("there is no view " << view + 1 << " (" << m_Views.size() << " views)");
  }
  return m_Views[view];
}

auto
RadiographRegistration::GetViewResult(unsigned int view) const -> const ViewResult &
{
  if (view >= m_Result.views.size())
  {
    lfdrrExceptionMacro("there is no result of view " << view + 1 << ": Update() first");
  }
  return m_Result.views[view];
}

// The one-view shorthand edits view 0.
void
RadiographRegistration::SetSlab(const LightSlab * slab)
{
  if (m_Views.empty())
  {
    m_Views.emplace_back();
  }
  m_Views[0].slab = slab;
  this->Modified();
}

const LightSlab *
RadiographRegistration::GetSlab() const
{
  return m_Views.empty() ? nullptr : m_Views[0].slab.GetPointer();
}

void
RadiographRegistration::SetRadiograph(const RadiographType * radiograph)
{
  if (m_Views.empty())
  {
    m_Views.emplace_back();
  }
  m_Views[0].radiograph = radiograph;
  this->Modified();
}

auto
RadiographRegistration::GetRadiograph() const -> const RadiographType *
{
  return m_Views.empty() ? nullptr : m_Views[0].radiograph.GetPointer();
}

void
RadiographRegistration::SetGeometry(const ProjectionGeometry * geometry)
{
  if (m_Views.empty())
  {
    m_Views.emplace_back();
  }
  m_Views[0].geometry = geometry;
  this->Modified();
}

const ProjectionGeometry *
RadiographRegistration::GetGeometry() const
{
  return m_Views.empty() ? nullptr : m_Views[0].geometry.GetPointer();
}

void
RadiographRegistration::SetSlabName(const std::string & name)
{
  if (m_Views.empty())
  {
    m_Views.emplace_back();
  }
  m_Views[0].slabName = name;
  this->Modified();
}

void
RadiographRegistration::SetSettings(const Settings & settings)
{
  settings.Verify();
  m_Settings = settings;
  this->Modified();
}

RadiographRegistration::Settings
RadiographRegistration::GetSettings() const
{
  return m_Settings;
}

RadiographRegistration::MethodEnum
RadiographRegistration::GetMethod() const
{
  if (m_Views.empty() || !m_Views[0].slab)
  {
    return MethodEnum::RayCast;
  }
  return m_CT && m_Settings.numberOfCorrections > 0 ? MethodEnum::CorrectedLightField : MethodEnum::LightField;
}

std::string
RadiographRegistration::GetMetricName() const
{
  return m_Settings.similarity +
         (m_Settings.refinementSimilarity && *m_Settings.refinementSimilarity != m_Settings.similarity
            ? "+" + *m_Settings.refinementSimilarity
            : std::string());
}

void
RadiographRegistration::ParseMetricName(const std::string & name, std::string & similarity,
                                        std::optional<std::string> & refinementSimilarity)
{
  Settings::ParseMetricName(name, similarity, refinementSimilarity);
}

std::string
RadiographRegistration::GetResultAsJSON(const PoseType * truePose) const
{
  if (!truePose || m_Views.empty())
  {
    return RegistrationResultJSON::Format(m_Result, truePose);
  }
  // The errors a physicist reads: per axis, at the isocenter, and over the CT's target points where the CT is here.
  return RegistrationResultJSON::Format(m_Result,
                                        truePose,
                                        m_Views.front().geometry,
                                        m_CT ? PoseErrorMeasures::TargetPoints(m_CT)
                                             : std::vector<ProjectionGeometry::PointType>{});
}

void
RadiographRegistration::VerifyInputs() const
{
  if (m_Views.empty())
  {
    lfdrrExceptionMacro("registration needs a radiograph, its geometry and a CT or a light slab");
  }
  m_Settings.Verify(); // as SetSettings did: Update() holds every rule it relies on
  const bool slabs = static_cast<bool>(m_Views[0].slab);
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    const View &      view = m_Views[k];
    const std::string name = m_Views.size() > 1 ? "view " + std::to_string(k + 1) + ": " : std::string();
    if (!view.geometry || !view.radiograph)
    {
      lfdrrExceptionMacro(name << "registration needs a radiograph and its geometry");
    }
    if (!slabs && !m_CT)
    {
      lfdrrExceptionMacro(name << "registration needs a CT or a light slab");
    }
    if (static_cast<bool>(view.slab) != slabs)
    {
      lfdrrExceptionMacro("either every view has a light slab or none: view 1 "
                          << (slabs ? "has" : "has none") << ", view " << k + 1 << (slabs ? " has none" : " has one"));
    }
    if (!(view.weight > 0.0 && std::isfinite(view.weight)))
    {
      lfdrrExceptionMacro(name << "the weight must be a positive number, not " << view.weight);
    }
    view.geometry->Validate();
    const auto & detector = view.geometry->GetDetectorSize();
    const auto   inGrid = [&detector](const ImageBase<2> * image) {
      const auto & size = image->GetBufferedRegion().GetSize();
      return size[0] == detector[0] && size[1] == detector[1];
    };
    const std::string file = view.name.empty() ? std::string() : view.name + ": ";
    if (!inGrid(view.radiograph))
    {
      const auto & size = view.radiograph->GetBufferedRegion().GetSize();
      lfdrrExceptionMacro(name << file << "the radiograph is " << size[0] << "x" << size[1]
                               << " pixels but the geometry's detector is " << detector[0] << "x" << detector[1]);
    }
    if (view.mask)
    {
      if (!inGrid(view.mask))
      {
        const auto & size = view.mask->GetBufferedRegion().GetSize();
        lfdrrExceptionMacro(name << (view.maskName.empty() ? std::string("the mask") : view.maskName)
                                 << ": the mask is " << size[0] << "x" << size[1] << " pixels but the radiograph is "
                                 << detector[0] << "x" << detector[1]);
      }
      const auto * m = view.mask->GetBufferPointer();
      if (std::none_of(m, m + detector[0] * detector[1], [](unsigned char v) { return v != 0; }))
      {
        lfdrrExceptionMacro(name << (view.maskName.empty() ? std::string("the mask") : view.maskName)
                                 << ": the mask is empty: it leaves no pixel of the radiograph");
      }
    }
    {
      std::vector<const ProjectionGeometry *> geometries;
      for (std::size_t j = 0; j <= k; ++j)
      {
        geometries.push_back(m_Views[j].geometry.GetPointer());
      }
      ProjectionGeometry::VerifyViews(geometries);
    }
    if (view.wholeSlab && m_Settings.wholeCTFirst.empty())
    {
      lfdrrExceptionMacro(name << "a slab of the whole CT (--whole-slab) serves only a first registration of the "
                                  "whole CT: give its measure (--whole-ct-first)");
    }
    const std::string slabName = view.slabName.empty() ? "the light slab" : view.slabName;
    if (view.slab)
    {
      view.slab->VerifyGeometry(*view.geometry, slabName);
      view.slab->GetGeometry()->VerifyCTRegion(
        m_Settings.ctRegion, slabName, "the registration's --hu-min, --hu-max and --ct-box");
      view.slab->GetGeometry()->VerifyRange(m_Settings.range);
    }
    if (!view.roi.empty())
    {
      RadiographPreparation::VerifyROI(view.roi, *view.geometry, name + "--roi");
    }
    if (m_CT)
    {
      m_Settings.ctRegion.Verify(m_CT);
      view.geometry->VerifySourceOutside(m_CT);
      view.geometry->VerifyIsocenterInside(m_CT, m_CTName);
      if (view.slab)
      {
        view.slab->VerifyCT(m_CT.GetPointer(),
                            slabName,
                            m_CTName,
                            m_Settings.ctRegion,
                            "the registration's --hu-min, --hu-max and --ct-box");
        view.slab->GetGeometry()->VerifyCTScale(m_ConvertHUToAttenuation, m_WaterAttenuation, slabName, m_CTName);
      }
    }
  }
  const std::string other = this->OtherPatient();
  if (!other.empty() && !m_Settings.allowOtherPatient)
  {
    lfdrrExceptionMacro(other << "; if they are of one patient, allow it (--allow-other-patient)");
  }
}

std::string
RadiographRegistration::OtherPatient() const
{
  // Each view against the CT, and against view 1 (a slab-only registration may know no CT identity).
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    const std::string name = m_Views[k].name.empty() ? "view " + std::to_string(k + 1) : m_Views[k].name;
    std::string       why = PatientIdentity::SamePatientOrWhy(m_Views[k].identity, name, m_CTIdentity, m_CTName);
    if (why.empty() && k > 0)
    {
      why = PatientIdentity::SamePatientOrWhy(
        m_Views[k].identity, name, m_Views[0].identity, m_Views[0].name.empty() ? "view 1" : m_Views[0].name);
    }
    if (!why.empty())
    {
      return why;
    }
  }
  return {};
}

RadiographRegistration::PreparedView
RadiographRegistration::PrepareView(unsigned int k) const
{
  const View & view = this->GetView(k);
  auto         preparation = RadiographPreparation::New();
  preparation->SetRadiographType(m_Settings.radiograph);
  preparation->SetI0(m_Settings.i0);
  preparation->SetCollimator(m_Settings.collimator);
  preparation->SetRadiograph(view.radiograph);
  preparation->SetGeometry(view.geometry);
  preparation->SetMask(view.mask);
  preparation->SetROI(view.roi);
  preparation->SetCTRegion(m_Settings.ctRegion);
  preparation->SetName(view.name);
  preparation->Update();
  return preparation->GetOutput();
}

std::vector<RadiographRegistration::PreparedView>
RadiographRegistration::PrepareViews()
{
  std::vector<PreparedView> prepared;
  for (unsigned int k = 0; k < m_Views.size(); ++k)
  {
    prepared.push_back(this->PrepareView(k));
    ViewResult & result = m_Result.views[k];
    result.i0 = prepared.back().i0;
    result.usedPixels = prepared.back().usedPixels;
    result.collimatorBorders = prepared.back().collimatorBorders;
  }
  return prepared;
}

void
RadiographRegistration::AssessPolarity(std::vector<PreparedView> & prepared)
{
  // ReuseAcrossUpdates: the polarity an earlier Update() decided for these views, without a DRR.
  const bool reuse = m_ReuseAcrossUpdates && m_Reused && m_Reused->Matches(*this);
  if (!reuse)
  {
    m_Reused.reset();
  }
  for (unsigned int k = 0; k < prepared.size(); ++k)
  {
    if (reuse)
    {
      const auto & r = m_Reused->views[k];
      m_Result.views[k].startCorrelation = r.correlation;
      if (r.inverted)
      {
        InvertView(prepared[k]);
        m_Result.views[k].inverted = true;
      }
      continue;
    }
    PreparedView &    view = prepared[k];
    const auto        drr = this->RenderDRR(k, m_Settings.initialPose);
    const float *     a = view.lineIntegrals->GetBufferPointer();
    const float *     b = drr->GetBufferPointer();
    const std::size_t n = view.use.size();
    double            sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, count = 0;
    for (std::size_t p = 0; p < n; ++p)
    {
      if (view.use[p])
      {
        sa += a[p];
        sb += b[p];
        saa += double(a[p]) * a[p];
        sbb += double(b[p]) * b[p];
        sab += double(a[p]) * b[p];
        ++count;
      }
    }
    const double va = saa - sa * sa / count, vb = sbb - sb * sb / count;
    const double cc = va > 0.0 && vb > 0.0 ? (sab - sa * sb / count) / std::sqrt(va * vb) : 0.0;
    m_Result.views[k].startCorrelation = cc;
    const std::string name = m_Views[k].name.empty() ? "view " + std::to_string(k + 1) : m_Views[k].name;
    if (cc > UnclearCorrelation)
    {
      continue;
    }
    if (cc > InvertedCorrelation)
    {
      lfdrrExceptionMacro(name << ": its correlation with the DRR at the initial pose is " << cc
                               << ": whether it is stored bone-dark (inverted) is not clear; check the radiograph "
                                  "and its --xray-type, or start nearer (--init)");
    }
    InvertView(view);
    m_Result.views[k].inverted = true;
  }
  if (m_ReuseAcrossUpdates && !reuse)
  {
    auto kept = std::make_shared<Reused>();
    for (std::size_t k = 0; k < m_Views.size(); ++k)
    {
      const View & v = m_Views[k];
      kept->views.push_back(
        { v.geometry, v.slab, v.mask, v.roi, m_Result.views[k].startCorrelation, m_Result.views[k].inverted });
    }
    kept->ct = m_CT;
    kept->settings = m_Settings;
    kept->factory = static_cast<bool>(m_InterpolatorFactory);
    kept->convertHUToAttenuation = m_ConvertHUToAttenuation;
    kept->waterAttenuation = m_WaterAttenuation;
    m_Reused = kept;
  }
}

std::vector<unsigned int>
RadiographRegistration::GetLevels() const
{
  std::vector<const ProjectionGeometry *> geometries;
  for (const auto & view : m_Views)
  {
    if (view.geometry) // GetLevels() may be asked before every view is complete
    {
      geometries.push_back(view.geometry.GetPointer());
    }
  }
  return RegistrationPyramid::Levels(m_Settings.shrinkFactors, m_Settings.range, geometries);
}

std::vector<unsigned int>
RadiographRegistration::ParseShrinkFactors(const std::string & text)
{
  return RegistrationPyramid::ParseShrinkFactors(text);
}

RadiographRegistration::CTImageType::ConstPointer
RadiographRegistration::MakeMovingImage() const
{
  // The moving image: the CT, or (light field only) a one-voxel stand-in at the isocenter.
  CTImageType::ConstPointer moving = m_CT;
  if (!moving)
  {
    auto standIn = CTImageType::New();
    standIn->SetRegions(CTImageType::SizeType{ { 1, 1, 1 } });
    standIn->SetOrigin(m_Views[0].geometry->GetIsocenter());
    standIn->Allocate();
    standIn->FillBuffer(0.0f);
    moving = standIn;
  }

  return moving;
}

RadiographRegistration::InterpolatorFactory
RadiographRegistration::MakeDefaultInterpolatorFactory(bool convertHUToAttenuation, double waterAttenuation,
                                                       const CTRegion & region)
{
  return [convertHUToAttenuation, waterAttenuation, region](const View & view) -> InterpolatorType::Pointer {
    if (view.slab)
    {
      auto lf = LightFieldInterpolateImageFunction<CTImageType, double>::New();
      lf->SetSlab(view.slab);
      lf->SetFocalPoint(view.geometry->GetSourcePoint());
      return lf;
    }
    auto rc = ExactRayCastInterpolateImageFunction<CTImageType, double>::New();
    rc->SetConvertHUToAttenuation(convertHUToAttenuation);
    rc->SetWaterAttenuation(waterAttenuation);
    rc->SetCTRegion(region);
    rc->SetFocalPoint(view.geometry->GetSourcePoint());
    return rc;
  };
}

RadiographRegistration::RadiographType::Pointer
RadiographRegistration::RenderDRR(unsigned int view, const PoseType & pose) const
{
  const View &              v = this->GetView(view);
  const InterpolatorFactory factory =
    m_InterpolatorFactory
      ? m_InterpolatorFactory
      : MakeDefaultInterpolatorFactory(m_ConvertHUToAttenuation, m_WaterAttenuation, m_Settings.ctRegion);
  const auto interpolator = factory(v);
  if (!interpolator)
  {
    lfdrrExceptionMacro("view " << view + 1 << ": the interpolator factory made no interpolator");
  }
  const auto * projectors = dynamic_cast<const DRRProjectorFactory *>(interpolator.GetPointer());
  if (!projectors || (!v.slab && !m_CT))
  {
    lfdrrExceptionMacro("view " << view + 1 << ": no DRR renderer (a light slab or the CT) for this view");
  }
  auto projector = projectors->CreateDRRProjector(this->MakeMovingImage());
  projector->SetGeometry(v.geometry);
  projector->SetNumberOfThreads(m_Settings.numberOfThreads);
  projector->VerifyPose(pose);
  projector->SetPose(pose);
  projector->Update();
  RadiographType::Pointer drr = projector->GetOutput();
  drr->DisconnectPipeline();
  return drr;
}

void
RadiographRegistration::SetInterpolatorFactory(const InterpolatorFactory & factory)
{
  m_InterpolatorFactory = factory;
  this->Modified();
}

RadiographRegistration::MultiViewMetricType::Pointer
RadiographRegistration::MakeMultiViewMetric(const std::vector<PreparedView> &        prepared,
                                            std::vector<InterpolatorType::Pointer> & interpolators) const
{
  auto multi = MultiViewMetricType::New();
  multi->SetNumberOfThreads(m_Settings.numberOfThreads);
  // Ray-cast views share the CT's pipeline, which is not thread-safe: they render one after the other.
  multi->SetParallelViews(m_ParallelViews && m_Views.size() > 1 && this->GetMethod() != MethodEnum::RayCast);
  // Read at each Update(), so that the default follows this registration's HU conversion.
  const InterpolatorFactory factory =
    m_InterpolatorFactory
      ? m_InterpolatorFactory
      : MakeDefaultInterpolatorFactory(m_ConvertHUToAttenuation, m_WaterAttenuation, m_Settings.ctRegion);
  interpolators.clear();
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    auto similarity = MetricType::New();
    similarity->SetGeometry(prepared[k].geometry);
    similarity->SetSimilarityName(m_Settings.similarity);
    if (prepared[k].mask)
    {
      similarity->SetFixedImageMask(prepared[k].mask);
    }
    interpolators.push_back(factory(m_Views[k]));
    if (!interpolators.back())
    {
      lfdrrExceptionMacro("view " << k + 1 << ": the interpolator factory made no interpolator");
    }
    multi->AddView(similarity, prepared[k].fixed, interpolators.back(), m_Views[k].weight);
  }
  return multi;
}

RadiographRegistration::PenalisedMetricType::Pointer
RadiographRegistration::MakePenalisedMetric(MultiViewMetricType * similarity) const
{
  auto metric = PenalisedMetricType::New();
  metric->SetMetric(similarity);
  // The box is on the pose (tx, ty, tz mm, rx, ry, rz degrees), not on the inverse motion's parameters:
  // with rotations these differ, and a true pose on the box's boundary would lie in the penalty's wall.
  TransformType::ParametersType nominal(6), halfWidths(6);
  nominal.Fill(0.0);
  for (int k = 0; k < 6; ++k)
  {
    halfWidths[k] = m_Settings.range[k] * (1.0 + m_BoxMargin);
    if (m_TrustRegion)
    {
      // The trust region about the start, widened alike, cut by the range's box (the start lies in both).
      const double t = (*m_TrustRegion)[k] * (1.0 + m_BoxMargin);
      const double low = std::max(-halfWidths[k], m_Settings.initialPose[k] - t);
      const double high = std::min(halfWidths[k], m_Settings.initialPose[k] + t);
      nominal[k] = 0.5 * (low + high);
      halfWidths[k] = 0.5 * (high - low);
    }
  }
  metric->SetBox(nominal, halfWidths);
  // Every view shares the isocenter (VerifyInputs), the centre of the pose.
  const ProjectionGeometry::ConstPointer geometry = m_Views[0].geometry;
  metric->SetBoxCoordinates(
    [geometry](const TransformType::ParametersType & x) {
      auto t = TransformType::New();
      t->SetComputeZYX(true);
      t->SetCenter(geometry->GetIsocenter());
      t->SetParameters(x);
      const PoseType                pose = ProjectionGeometry::PoseFromRegistrationTransform(t);
      TransformType::ParametersType y(6);
      std::copy(pose.begin(), pose.end(), y.begin());
      return y;
    },
    [geometry](const TransformType::ParametersType & y) {
      PoseType pose;
      std::copy(y.begin(), y.end(), pose.begin());
      return geometry->MakeRegistrationParameters(pose);
    });
  metric->SetSupremumOfMetric(similarity->GetSupremum());

  return metric;
}

void
RadiographRegistration::ConfigureOptimizer()
{
  const double                radian = Math::pi / 180.0;
  PowellOptimizer::ScalesType scales(6);
  for (int k = 0; k < 3; ++k)
  {
    scales[k] = 1.0 / radian; // a unit step is 1 degree
    scales[3 + k] = 1.0;      // and 1 mm
  }
  m_Optimizer->SetScales(scales);
  m_Optimizer->SetStepLength(m_StepLength);
  m_Optimizer->SetStepTolerance(m_Settings.stepTolerance);
  m_Optimizer->SetValueTolerance(m_ValueTolerance);
  m_Optimizer->SetMaximumIteration(m_Settings.maximumIterations);
  m_Optimizer->MaximizeOff();
}

void
RadiographRegistration::RequestAbort()
{
  m_AbortRequested = true;
  m_Optimizer->StopOptimization();
}

std::string
RadiographRegistration::GetRegistrationMethod() const
{
  if (!m_Settings.registrationMethod.empty())
  {
    return m_Settings.registrationMethod;
  }
  return m_CTMarkers.empty() ? "intensity" : "markers+intensity";
}

MarkerRegistration::Result
RadiographRegistration::RegisterByMarkers(double & size) const
{
  if (m_Views.empty())
  {
    lfdrrExceptionMacro("registration by markers needs a radiograph and its geometry");
  }
  m_Settings.Verify();
  if (m_CTMarkers.empty())
  {
    lfdrrExceptionMacro("registration by markers needs the CT's markers: none given");
  }
  // The size searched for: the settings', else a gold seed's or the CT markers' largest where larger (a CT's blur
  // and clipping make a seed's measured extent smaller than its 3 mm, so only a larger fiducial changes it).
  size = m_Settings.markerSizeMm > 0.0 ? m_Settings.markerSizeMm : RadiographMarkerDetector::DefaultMarkerSizeMm;
  double smallest = 0.0;
  for (const auto & m : m_CTMarkers)
  {
    if (m.sizeMm > 0.0)
    {
      smallest = smallest > 0.0 ? std::min(smallest, m.sizeMm) : m.sizeMm;
      size = m_Settings.markerSizeMm > 0.0 ? size : std::max(size, m.sizeMm);
    }
  }
  auto                                       solver = MarkerRegistration::New();
  std::vector<MarkerRegistration::PointType> positions;
  for (const auto & m : m_CTMarkers)
  {
    positions.push_back(m.position);
  }
  solver->SetCTMarkers(positions);
  solver->SetMarkerSize(smallest > 0.0 ? smallest : CTMarkerDetector::DefaultMarkerSizeMm);
  solver->SetInitialPose(m_Settings.initialPose);
  std::vector<const ProjectionGeometry *> geometries;
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    const View &      view = m_Views[k];
    const std::string name = m_Views.size() > 1 ? "view " + std::to_string(k + 1) + ": " : std::string();
    if (!view.geometry || !view.radiograph)
    {
      lfdrrExceptionMacro(name << "registration needs a radiograph and its geometry");
    }
    view.geometry->Validate();
    geometries.push_back(view.geometry.GetPointer());
    ProjectionGeometry::VerifyViews(geometries);
    std::vector<RadiographMarker> found;
    try
    {
      found = RadiographMarkerDetector::Detect(
        view.radiograph, *view.geometry, size, m_Settings.radiograph == RadiographEnum::LineIntegral, view.mask);
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro(name << (view.name.empty() ? std::string() : view.name + ": ") << e.GetDescription());
    }
    std::vector<MarkerRegistration::PixelType> points;
    for (const auto & f : found)
    {
      points.push_back({ f.i, f.j });
    }
    solver->AddView(view.geometry, points);
  }
  try
  {
    solver->Update();
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro("markers: " << e.GetDescription());
  }
  return solver->GetResult();
}

void
RadiographRegistration::Update()
{
  m_AbortRequested = false;
  const std::string how = this->GetRegistrationMethod();
  if (how == "intensity")
  {
    this->UpdateByIntensity();
    return;
  }
  double     size = 0.0;
  const auto markers = this->RegisterByMarkers(size);
  // What a user reads of the markers: moved ones and translations only (reasons, not a change of status), and a
  // weak fit.
  std::vector<std::string> reasons;
  for (const auto & note : markers.notes)
  {
    reasons.push_back("markers: " + note);
  }
  std::vector<std::string> weak;
  if (markers.rmsResidual > MarkerRegistration::WeakResidual)
  {
    std::ostringstream s;
    s << "markers: the root mean square residual is " << markers.rmsResidual << " mm (above "
      << MarkerRegistration::WeakResidual << " mm): markers found where none is, or the pose is not rigid";
    weak.push_back(s.str());
  }
  if (m_Views.size() == 1)
  {
    weak.push_back("markers: one view: the depth along its beam is held by magnification alone");
  }
  const auto finish = [&]() {
    m_Result.registrationMethod = how;
    m_Result.markers = markers;
    m_Result.markerSizeMm = size;
    m_Result.statusReasons.insert(m_Result.statusReasons.end(), weak.begin(), weak.end());
    if (!weak.empty() && m_Result.status == RegistrationResult::Status::Ok)
    {
      m_Result.status = RegistrationResult::Status::Weak;
    }
    m_Result.statusReasons.insert(m_Result.statusReasons.end(), reasons.begin(), reasons.end());
  };
  bool inRange = true;
  try
  {
    LightSlabGeometry::VerifyPoseInRange(markers.pose, m_Settings.range, "the range");
  }
  catch (const ExceptionObject &)
  {
    inRange = false;
  }
  if (how == "markers" || !inRange)
  {
    m_Result = this->FreshResult(how == "markers" ? "none" : this->GetMetricName());
    m_Result.pose = markers.pose;
    m_Result.seconds = markers.seconds;
    m_Result.iterations = markers.iterations;
    m_Result.couch = PatientPosition::CorrectionOf(m_Result.pose,
                                                   m_Views[0].geometry->GetPatientPosition(),
                                                   m_Views[0].geometry->GetCouchAngle(),
                                                   m_Settings.couchToleranceMm,
                                                   m_Settings.couchToleranceDegrees);
    if (how != "markers")
    {
      m_Result.status = RegistrationResult::Status::AtRangeLimit;
      m_Result.statusReasons.push_back(
        "the markers' pose lies outside the range: not refined by intensity (widen the range and the slabs')");
    }
    finish();
    if (how != "markers")
    {
      m_Result.registrationMethod = "markers";
    }
    return;
  }
  // Markers, then intensity: the markers' pose is the intensity registration's start.
  const Settings given = m_Settings;
  m_Settings.initialPose = markers.pose;
  try
  {
    this->UpdateByIntensity();
  }
  catch (...)
  {
    m_Settings = given;
    throw;
  }
  m_Settings = given;
  m_Result.seconds += markers.seconds;
  finish();
}

RegistrationResult
RadiographRegistration::FreshResult(const std::string & metric) const
{
  RegistrationResult r;
  r.method = this->GetMethod();
  r.metric = metric;
  r.initialPose = m_Settings.initialPose;
  r.range = m_Settings.range;
  r.radiograph = m_Settings.radiograph;
  r.views.resize(m_Views.size());
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    r.views[k].name = m_Views[k].name;
    r.views[k].weight = m_Views[k].weight;
    r.views[k].identity = m_Views[k].identity;
  }
  r.ct = m_CTIdentity;
  r.otherPatientAllowed = !this->OtherPatient().empty();
  return r;
}

void
RadiographRegistration::UpdateByIntensity()
{
  if (m_Settings.wholeCTFirst.empty())
  {
    this->RegisterByIntensity();
    return;
  }
  m_Settings.Verify();
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    if (m_Views[k].slab && !m_Views[k].wholeSlab)
    {
      lfdrrExceptionMacro((m_Views.size() > 1 ? "view " + std::to_string(k + 1) + ": " : std::string())
                          << "a first registration of the whole CT (--whole-ct-first) with light slabs needs each "
                             "view's slab of the whole CT (--whole-slab)");
    }
  }
  // The whole CT first, with its own measure and the pyramid from the range, then the region from its answer; the
  // settings and views as given afterwards, whatever happens.
  const Settings                 given = m_Settings;
  const std::vector<View>        views = m_Views;
  const std::optional<RangeType> trust = m_TrustRegion;
  const auto                     restore = [&]() {
    m_Settings = given;
    m_Views = views;
    m_TrustRegion = trust;
  };
  RegistrationResult first;
  try
  {
    Settings whole = given;
    whole.ctRegion = CTRegion();
    whole.wholeCTFirst.clear();
    ParseMetricName(given.wholeCTFirst, whole.similarity, whole.refinementSimilarity);
    whole.shrinkFactors.clear();
    whole.restartDegrees = 0.0;
    m_Settings = whole;
    for (auto & v : m_Views)
    {
      if (v.slab)
      {
        v.slab = v.wholeSlab;
        v.wholeSlab = nullptr;
        v.slabName = v.wholeSlabName.empty() ? "the whole CT's light slab" : v.wholeSlabName;
      }
    }
    this->RegisterByIntensity();
    first = m_Result;
    restore();
    // A whole-CT answer may end on the penalty's wall (5 % beyond the range): the start is kept inside.
    for (int a = 0; a < 6; ++a)
    {
      const double bound = RegistrationResult::RangeLimitFraction * given.range[a];
      m_Settings.initialPose[a] = std::max(-bound, std::min(bound, first.pose[a]));
    }
    // The region is searched within the range of the whole CT's answer (unless a trust region is set): the bone lies
    // near where the whole CT put it, and a search that runs further ends at that bound, said in the status.
    if (!m_TrustRegion)
    {
      m_TrustRegion = given.range;
    }
    this->RegisterByIntensity();
  }
  catch (...)
  {
    restore();
    throw;
  }
  const PoseType regionStart = m_Settings.initialPose;
  restore();
  RegistrationResult::WholeCTStage stage;
  stage.metric = first.metric;
  stage.pose = first.pose;
  stage.status = first.status;
  stage.statusReasons = first.statusReasons;
  stage.regionStart = regionStart;
  stage.levels = first.levels;
  stage.evaluations = first.evaluations;
  stage.iterations = first.iterations;
  stage.seconds = first.seconds;
  m_Result.initialPose = given.initialPose;
  m_Result.evaluations += first.evaluations;
  m_Result.iterations += first.iterations;
  m_Result.seconds += first.seconds;
  m_Result.wholeCTFirst = stage;
}

void
RadiographRegistration::RegisterByIntensity()
{
  this->VerifyInputs();
  const auto levels = this->GetLevels();
  // The result afresh: first what this run is, at the end what it found.
  m_Result = this->FreshResult(this->GetMetricName());
  if (m_Result.method != MethodEnum::RayCast && m_CT)
  {
    m_Result.correctionRounds = 0; // slabs and the CT: the rounds are counted, none included
  }
  m_Result.levels = levels;
  std::vector<PreparedView> prepared = this->PrepareViews();
  this->AssessPolarity(prepared);

  auto transform = TransformType::New();
  transform->SetComputeZYX(true);
  transform->SetCenter(m_Views[0].geometry->GetIsocenter());
  this->ConfigureOptimizer();
  const auto moving = this->MakeMovingImage();
  // One level of the pyramid: its views' metric inside the penalty, in ImageRegistrationMethod, which takes one
  // fixed image and interpolator: view 0's (the metric holds every view's).
  struct Stage
  {
    std::vector<InterpolatorType::Pointer> interpolators;
    MultiViewMetricType::Pointer           similarity;
    PenalisedMetricType::Pointer           penalised;
    RegistrationMethodType::Pointer        registration;
  };
  // A registration method on a stage's metric and interpolators (the restarts make one per start, so that each
  // keeps its own last parameters).
  auto makeRegistration =
    [&](const Stage & stage, const std::vector<PreparedView> & views, const TransformType::ParametersType & initial) {
      auto registration = RegistrationMethodType::New();
      registration->SetMetric(stage.penalised);
      registration->SetOptimizer(m_Optimizer);
      registration->SetTransform(transform);
      registration->SetInterpolator(stage.interpolators[0]);
      registration->SetFixedImage(views[0].fixed);
      registration->SetMovingImage(moving);
      registration->SetFixedImageRegion(views[0].fixed->GetLargestPossibleRegion());
      registration->SetInitialTransformParameters(initial);
      return registration;
    };
  auto makeStage = [&](const std::vector<PreparedView> & views, const TransformType::ParametersType & initial) {
    Stage stage;
    stage.similarity = this->MakeMultiViewMetric(views, stage.interpolators);
    stage.penalised = this->MakePenalisedMetric(stage.similarity);
    stage.registration = makeRegistration(stage, views, initial);
    return stage;
  };
  const auto start = std::chrono::steady_clock::now();
  auto       stopIfAsked = [this]() {
    if (m_AbortRequested)
    {
      ProcessAborted e(__FILE__, __LINE__);
      e.SetDescription("the registration was stopped");
      throw e;
    }
  };
  double lastCost = 0.0; // the penalised cost where the last run ended
  auto   runStage = [&](Stage & stage, double stepLength, double stepTolerance, unsigned int passes) {
    m_Optimizer->SetStepLength(stepLength);
    m_Optimizer->SetStepTolerance(stepTolerance);
    // PowellOptimizer makes one pass over its directions for each of its iterations 0 to the maximum.
    m_Optimizer->SetMaximumIteration(passes > 0 ? std::min(m_Settings.maximumIterations, passes - 1)
                                                : m_Settings.maximumIterations);
    stopIfAsked();
    stage.registration->Update(); // Initialize() starts the metric's count again
    stopIfAsked();
    stage.registration->SetInitialTransformParameters(stage.registration->GetLastTransformParameters());
    m_Result.iterations += m_Optimizer->GetCurrentIteration();
    m_Result.evaluations += stage.similarity->GetNumberOfEvaluations();
    lastCost = m_Optimizer->GetCurrentCost();
  };
  Stage stage;
  try
  {
    TransformType::ParametersType parameters = m_Views[0].geometry->MakeRegistrationParameters(m_Settings.initialPose);
    // The coarse levels: binned radiographs and DRRs, steps and tolerances times the factor.
    for (std::size_t l = 0; l + 1 < levels.size(); ++l)
    {
      std::vector<PreparedView> binned;
      for (const auto & view : prepared)
      {
        binned.push_back(RadiographPreparation::Bin(view, levels[l]));
      }
      Stage coarse = makeStage(binned, parameters);
      runStage(coarse, m_StepLength * levels[l], m_Settings.stepTolerance * levels[l], m_MaximumPasses);
      parameters = coarse.registration->GetLastTransformParameters();
    }
    stage = makeStage(prepared, parameters);
    runStage(stage, m_StepLength, m_Settings.stepTolerance, m_MaximumPasses);
    if (m_Settings.refinementSimilarity && *m_Settings.refinementSimilarity != m_Settings.similarity)
    {
      // The refinement's measure from here on: each view's, and the penalty's supremum with it.
      for (unsigned int k = 0; k < stage.similarity->GetNumberOfViews(); ++k)
      {
        stage.similarity->GetViewMetric(k)->SetSimilarityName(*m_Settings.refinementSimilarity);
      }
      stage.penalised->SetSupremumOfMetric(stage.similarity->GetSupremum());
    }
    if (m_RefinementStepTolerance > 0.0)
    {
      runStage(stage, m_RefinementStepLength, m_RefinementStepTolerance, m_MaximumPasses);
    }
    if (m_Settings.restartDegrees > 0.0)
    {
      // Local restarts: the answer turned by +/- restartDegrees about each axis through the box's centre (the
      // isocenter without one), x'' = W (x' - c) + c: the pose's rotation plus W, its translation less w x d.
      // A run's end compared by the cost there, rendered (Powell's last cost may be another point's where a pass
      // limit stops it), its DRRs counted. MI's bins are set where each run starts (DRRImageToImageMetric::
      // Initialize), so the answer and the best restart are compared at the end, in the last run's bins, which the
      // result's similarities use too.
      auto costAt = [&](const TransformType::ParametersType & parameters) {
        const SizeValueType before = stage.similarity->GetNumberOfEvaluations();
        const double        value = stage.penalised->GetValue(parameters);
        m_Result.evaluations += stage.similarity->GetNumberOfEvaluations() - before;
        return value;
      };
      const auto & isocenter = m_Views[0].geometry->GetIsocenter();
      const auto & box = m_Settings.ctRegion.Box;
      double       d[3] = { 0.0, 0.0, 0.0 };
      if (m_Settings.ctRegion.HasBox)
      {
        for (int i = 0; i < 3; ++i)
        {
          d[i] = 0.5 * (box[i] + box[i + 3]) - isocenter[i];
        }
      }
      const double tolerance = m_RestartStepTolerance > 0.0 ? m_RestartStepTolerance : m_Settings.stepTolerance;
      // Settings::restartRounds: the restarts again from a kept restart's answer, until a round keeps none.
      for (unsigned int round = 0; round < m_Settings.restartRounds; ++round)
      {
        const TransformType::ParametersType answer = stage.registration->GetLastTransformParameters();
        transform->SetParameters(answer);
        const PoseType pose = ProjectionGeometry::PoseFromRegistrationTransform(transform);
        Stage          best;
        double         bestCost = std::numeric_limits<double>::infinity();
        // Settings::restartSteps: the six turns by restartDegrees, then by twice it, and so on.
        for (unsigned int k = 0; k < 6 * m_Settings.restartSteps; ++k)
        {
          const unsigned int axis = (k % 6) / 2;
          if (!(m_RestartAxes & (1u << axis)))
          {
            continue;
          }
          const double degrees = (k % 2 ? -1.0 : 1.0) * (1 + k / 6) * m_Settings.restartDegrees;
          PoseType     start = TurnedPose(pose, axis, degrees, { { d[0], d[1], d[2] } });
          // Inside the range's box (and the trust region), off its wall.
          for (int a = 0; a < 6; ++a)
          {
            double low = -0.99 * m_Settings.range[a], high = 0.99 * m_Settings.range[a];
            if (m_TrustRegion)
            {
              low = std::max(low, m_Settings.initialPose[a] - 0.99 * (*m_TrustRegion)[a]);
              high = std::min(high, m_Settings.initialPose[a] + 0.99 * (*m_TrustRegion)[a]);
            }
            start[a] = std::max(low, std::min(high, start[a]));
          }
          Stage candidate = stage;
          candidate.registration =
            makeRegistration(candidate, prepared, m_Views[0].geometry->MakeRegistrationParameters(start));
          runStage(candidate, m_RestartStepLength, tolerance, m_RestartPasses);
          const double cost = costAt(candidate.registration->GetLastTransformParameters());
          if (cost < bestCost)
          {
            bestCost = cost;
            best = candidate;
          }
        }
        if (best.registration && m_RestartRefinement && m_RefinementStepTolerance > 0.0)
        {
          runStage(best, m_RefinementStepLength, m_RefinementStepTolerance, m_MaximumPasses);
        }
        const double answerCost = costAt(answer);
        if (best.registration)
        {
          bestCost = costAt(best.registration->GetLastTransformParameters());
        }
        // The answer kept: the restart's where its cost (the views' weighted mean, inside the box) is lower.
        if (!(best.registration && bestCost < answerCost))
        {
          lastCost = answerCost;
          break;
        }
        stage = best;
        lastCost = bestCost;
      }
    }
    if (this->GetMethod() == MethodEnum::CorrectedLightField)
    {
      auto                                          correction = RayCastCorrection::New();
      std::vector<ProjectionGeometry::ConstPointer> geometries;
      for (const auto & view : m_Views)
      {
        geometries.push_back(view.geometry);
      }
      correction->SetCT(m_CT);
      correction->SetGeometries(geometries);
      correction->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
      correction->SetWaterAttenuation(m_WaterAttenuation);
      correction->SetCTRegion(m_Settings.ctRegion);
      correction->SetNumberOfThreads(m_Settings.numberOfThreads);
      correction->SetMaximumNumberOfRounds(m_Settings.numberOfCorrections);
      correction->SetStepTolerance(m_Settings.stepTolerance);
      const double tolerance = m_RefinementStepTolerance > 0.0 ? m_RefinementStepTolerance : m_Settings.stepTolerance;
      correction->Run(stage.registration, stage.similarity, transform, [&]() {
        runStage(stage, m_RefinementStepLength, tolerance, m_MaximumPasses);
      });
      m_Result.evaluations += correction->GetNumberOfEvaluations();
      m_Result.correctionRounds = correction->GetNumberOfRounds();
    }
  }
  catch (const ProcessAborted &)
  {
    throw; // a stop the caller asked for
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(std::string("registration failed: ") + e.GetDescription());
  }
  m_Result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto found = stage.registration->GetLastTransformParameters();
  transform->SetParameters(found);
  m_Result.pose = ProjectionGeometry::PoseFromRegistrationTransform(transform);
  m_Result.AssessRange();
  if (m_TrustRegion)
  {
    static const char * const axes[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
    for (int a = 0; a < 6; ++a)
    {
      const double moved = m_Result.pose[a] - m_Settings.initialPose[a];
      if (std::abs(moved) >= RegistrationResult::RangeLimitFraction * (*m_TrustRegion)[a])
      {
        m_Result.status = RegistrationResult::Status::AtRangeLimit;
        std::ostringstream reason;
        reason << axes[a] << " = " << m_Result.pose[a] << (a < 3 ? " mm" : " degrees")
               << " lies at the trust region's bound, +/-" << (*m_TrustRegion)[a] << " about the start "
               << m_Settings.initialPose[a] << ": the patient may be further off";
        m_Result.statusReasons.push_back(reason.str());
      }
    }
  }
  // The couch move that undoes the pose, for view 0's patient position (VerifyViews: every view's).
  m_Result.couch = PatientPosition::CorrectionOf(m_Result.pose,
                                                 m_Views[0].geometry->GetPatientPosition(),
                                                 m_Views[0].geometry->GetCouchAngle(),
                                                 m_Settings.couchToleranceMm,
                                                 m_Settings.couchToleranceDegrees);
  m_Result.cost = lastCost; // the optimiser's where the kept run ended
  // The DRRs and similarities at the result (one more render per view, not counted), whole (the search rendered
  // the compared pixels' bounding box only), copied out of the metric's buffers, which the curvature's renders
  // reuse.
  for (unsigned int k = 0; k < m_Views.size(); ++k)
  {
    stage.similarity->GetViewMetric(k)->RenderUsedPixelsOnlyOff();
  }
  const double atAnswer = stage.similarity->GetValue(found);
  for (unsigned int k = 0; k < m_Views.size(); ++k)
  {
    stage.similarity->GetViewMetric(k)->RenderUsedPixelsOnlyOn();
    const RadiographType * last = stage.similarity->GetViewMetric(k)->GetLastDRR();
    auto                   copy = RadiographType::New();
    copy->CopyInformation(last);
    copy->SetRegions(last->GetBufferedRegion());
    copy->Allocate();
    std::copy_n(last->GetBufferPointer(), last->GetBufferedRegion().GetNumberOfPixels(), copy->GetBufferPointer());
    m_Result.views[k].similarity = -stage.similarity->GetLastViewValue(k);
    m_Result.views[k].finalDRR = copy;
  }
  // How firmly the images hold each axis: the cost's curvature there, at the finest level, with the final measure.
  const double h = RegistrationResult::CurvatureStep;
  for (int a = 0; a < 6; ++a)
  {
    double sum = 0.0;
    for (const double sign : { -1.0, 1.0 })
    {
      PoseType moved = m_Result.pose;
      moved[a] += sign * h;
      sum += stage.similarity->GetValue(m_Views[0].geometry->MakeRegistrationParameters(moved));
    }
    m_Result.curvature[a] = (sum - 2.0 * atAnswer) / (h * h);
  }
  std::vector<double> weakSimilarity;
  for (unsigned int k = 0; k < m_Views.size(); ++k)
  {
    weakSimilarity.push_back(stage.similarity->GetViewMetric(k)->GetSimilarityMeasure()->GetWeakSimilarity());
  }
  m_Result.AssessConstraint(weakSimilarity);
}

void
RadiographRegistration::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  auto six = [&os](const char * name, const std::array<double, 6> & v) {
    os << name << v[0] << " " << v[1] << " " << v[2] << " " << v[3] << " " << v[4] << " " << v[5] << std::endl;
  };
  itkPrintSelfObjectMacro(CT);
  os << indent << "CTName: " << m_CTName << std::endl;
  os << indent << "NumberOfViews: " << m_Views.size() << std::endl;
  for (std::size_t k = 0; k < m_Views.size(); ++k)
  {
    const View & v = m_Views[k];
    os << indent << "View " << k + 1 << ": " << (v.name.empty() ? "(unnamed)" : v.name) << ", weight " << v.weight
       << ", slab " << (v.slab ? (v.slabName.empty() ? "given" : v.slabName) : "none") << ", whole CT's slab "
       << (v.wholeSlab ? (v.wholeSlabName.empty() ? "given" : v.wholeSlabName) : "none") << ", mask "
       << (v.mask ? "given" : "none") << std::endl;
    if (v.geometry)
    {
      v.geometry->Print(os, indent.GetNextIndent());
    }
    if (k < m_Result.views.size())
    {
      const auto & r = m_Result.views[k];
      os << indent.GetNextIndent() << "Similarity: " << r.similarity << ", I0: " << r.i0
         << ", used pixels: " << r.usedPixels << ", collimated borders: " << r.collimatorBorders[0] << " "
         << r.collimatorBorders[1] << " " << r.collimatorBorders[2] << " " << r.collimatorBorders[3] << std::endl;
    }
  }
  const Settings & s = m_Settings;
  os << indent << "Similarity: " << s.similarity << std::endl;
  os << indent << "RefinementSimilarity: " << (s.refinementSimilarity ? *s.refinementSimilarity : std::string("none"))
     << std::endl;
  os << indent << "Method: " << this->GetMethod() << std::endl;
  os << indent << "RadiographType: " << s.radiograph << std::endl;
  os << indent << "I0: " << s.i0 << std::endl;
  os << indent << "Collimator: " << (s.collimator ? "On" : "Off") << std::endl;
  os << indent << "ParallelViews: " << (m_ParallelViews ? "On" : "Off") << std::endl;
  os << indent;
  six("Range: ", s.range);
  os << indent;
  six("InitialPose: ", s.initialPose);
  os << indent << "ShrinkFactors:";
  for (unsigned int f : s.shrinkFactors)
  {
    os << " " << f;
  }
  os << (s.shrinkFactors.empty() ? " (from the range)" : "") << std::endl;
  os << indent << "StepTolerance: " << s.stepTolerance << std::endl;
  os << indent << "ValueTolerance: " << m_ValueTolerance << std::endl;
  os << indent << "StepLength: " << m_StepLength << std::endl;
  os << indent << "MaximumIterations: " << s.maximumIterations << std::endl;
  os << indent << "RefinementStepTolerance: " << m_RefinementStepTolerance << std::endl;
  os << indent << "RefinementStepLength: " << m_RefinementStepLength << std::endl;
  os << indent << "NumberOfCorrections: " << s.numberOfCorrections << std::endl;
  os << indent << "BoxMargin: " << m_BoxMargin << std::endl;
  os << indent << "MaximumPasses: " << m_MaximumPasses << (m_MaximumPasses ? "" : " (the settings' iterations)")
     << std::endl;
  os << indent << "RestartDegrees: " << s.restartDegrees << (s.restartDegrees > 0.0 ? "" : " (none)")
     << ", RestartRounds: " << s.restartRounds << ", RestartSteps: " << s.restartSteps << std::endl;
  os << indent << "WholeCTFirst: " << (s.wholeCTFirst.empty() ? std::string("none") : s.wholeCTFirst) << std::endl;
  os << indent << "RestartPasses: " << m_RestartPasses << ", RestartStepLength: " << m_RestartStepLength
     << ", RestartStepTolerance: " << m_RestartStepTolerance
     << ", RestartRefinement: " << (m_RestartRefinement ? "On" : "Off") << ", RestartAxes: " << m_RestartAxes
     << std::endl;
  if (m_TrustRegion)
  {
    os << indent;
    six("TrustRegion: ", *m_TrustRegion);
  }
  else
  {
    os << indent << "TrustRegion: none" << std::endl;
  }
  os << indent << "ReuseAcrossUpdates: " << (m_ReuseAcrossUpdates ? "On" : "Off") << std::endl;
  os << indent << "NumberOfThreads: " << s.numberOfThreads << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "InterpolatorFactory: " << (m_InterpolatorFactory ? "set" : "the default") << std::endl;
  itkPrintSelfObjectMacro(Optimizer);
  os << indent;
  six("Pose: ", m_Result.pose);
  os << indent << "Cost: " << m_Result.cost << std::endl;
  os << indent << "NumberOfEvaluations: " << m_Result.evaluations << std::endl;
  os << indent << "NumberOfIterations: " << m_Result.iterations << std::endl;
  os << indent << "NumberOfCorrectionRounds: " << this->GetNumberOfCorrectionRounds() << std::endl;
  os << indent << "Seconds: " << m_Result.seconds << std::endl;
  os << indent << "Levels:";
  for (unsigned int f : m_Result.levels)
  {
    os << " " << f;
  }
  os << std::endl;
}
} // namespace itk
