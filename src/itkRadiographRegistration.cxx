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
#include "itkImageRegistrationMethod.h"
#include "itkLightFieldDRRCommon.h"
#include "itkPenalisedImageToImageMetric.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <cmath>

namespace itk
{
std::string
RadiographRegistrationEnums::ToName(Method method)
{
  switch (method)
  {
    case Method::RayCast:
      return "ray cast";
    case Method::LightField:
      return "light field";
    case Method::CorrectedLightField:
      return "light field + RC correction";
  }
  return "unknown";
}

std::string
RadiographRegistrationEnums::ToShortName(Method method)
{
  return method == Method::RayCast ? "rc" : method == Method::LightField ? "lf" : "lfc";
}

RadiographRegistrationEnums::Method
RadiographRegistrationEnums::FromShortName(const std::string & name)
{
  for (Method m : { Method::LightField, Method::CorrectedLightField, Method::RayCast })
  {
    if (name == ToShortName(m))
    {
      return m;
    }
  }
  lfdrrExceptionMacro("the method must be 'lf', 'lfc' or 'rc', not '" << name << "'");
}

std::ostream &
operator<<(std::ostream & out, const RadiographRegistrationEnums::Method value)
{
  switch (value)
  {
    case RadiographRegistrationEnums::Method::RayCast:
      return out << "itk::RadiographRegistrationEnums::Method::RayCast";
    case RadiographRegistrationEnums::Method::LightField:
      return out << "itk::RadiographRegistrationEnums::Method::LightField";
    case RadiographRegistrationEnums::Method::CorrectedLightField:
      return out << "itk::RadiographRegistrationEnums::Method::CorrectedLightField";
  }
  return out << "INVALID VALUE FOR itk::RadiographRegistrationEnums::Method";
}

RadiographRegistration::RadiographRegistration()
  : m_Optimizer(PowellOptimizer::New())
{}

double
RadiographRegistration::TotalError(const PoseType & exact, const PoseType & found, const RangeType & range)
{
  double sum = 0.0;
  for (int k = 0; k < 6; ++k)
  {
    const double percent = 100.0 * (exact[k] - found[k]) / (2.0 * range[k]);
    sum += percent * percent;
  }
  return std::sqrt(sum / 6.0);
}

double
RadiographRegistration::MeanTargetRegistrationError(const ProjectionGeometry & geometry, const PoseType & exact,
                                                    const PoseType &                                   found,
                                                    const std::vector<ProjectionGeometry::PointType> & points)
{
  if (points.empty())
  {
    return 0.0;
  }
  const auto a = geometry.MakePoseTransform(exact);
  const auto b = geometry.MakePoseTransform(found);
  double     sum = 0.0;
  for (const auto & p : points)
  {
    sum += (a->TransformPoint(p) - b->TransformPoint(p)).GetNorm();
  }
  return sum / points.size();
}

RadiographRegistration::PoseType
RadiographRegistration::PoseFromTransform(const TransformType * transform)
{
  auto motion = TransformType::New();
  if (!transform->GetInverse(motion))
  {
    lfdrrExceptionMacro("the transform is not invertible");
  }
  const auto   p = motion->GetParameters();
  const double degree = 180.0 / Math::pi;
  return { p[3], p[4], p[5], p[0] * degree, p[1] * degree, p[2] * degree };
}

RadiographRegistration::TransformType::ParametersType
RadiographRegistration::ParametersFromPose(const ProjectionGeometry & geometry, const PoseType & pose)
{
  auto inverse = TransformType::New();
  geometry.MakePoseTransform(pose)->GetInverse(inverse);
  return inverse->GetParameters();
}

void
RadiographRegistration::SetSettings(const Settings & settings)
{
  m_Similarity = settings.similarity;
  m_InitialPose = settings.initialPose;
  m_Range = settings.range;
  m_NumberOfThreads = settings.numberOfThreads;
  m_StepTolerance = settings.stepTolerance;
  m_MaximumIterations = settings.maximumIterations;
  m_NumberOfCorrections = settings.numberOfCorrections;
  this->Modified();
}

RadiographRegistration::Settings
RadiographRegistration::GetSettings() const
{
  return { m_Similarity,        m_InitialPose,        m_Range, m_NumberOfThreads, m_StepTolerance,
           m_MaximumIterations, m_NumberOfCorrections };
}

RadiographRegistration::MethodEnum
RadiographRegistration::GetMethod() const
{
  if (!m_Slab)
  {
    return MethodEnum::RayCast;
  }
  return m_CT && m_NumberOfCorrections > 0 ? MethodEnum::CorrectedLightField : MethodEnum::LightField;
}

std::string
RadiographRegistration::GetResultAsJSON(const PoseType * truePose) const
{
  nlohmann::json result;
  result["pose"] = m_Pose;
  result["metric"] = DRRImageToImageMetricEnums::ToShortName(m_Similarity);
  result["method"] = RadiographRegistrationEnums::ToName(this->GetMethod());
  if (m_Slab && m_CT)
  {
    result["correction_rounds"] = m_NumberOfCorrectionRounds;
  }
  result["cost"] = m_Cost;
  result["evaluations"] = m_NumberOfEvaluations;
  result["iterations"] = m_NumberOfIterations;
  result["seconds"] = m_Seconds;
  result["initial_pose"] = m_InitialPose;
  result["range"] = m_Range;
  if (truePose)
  {
    result["true_pose"] = *truePose;
    result["xi_percent"] = TotalError(*truePose, m_Pose, m_Range);
  }
  return result.dump(2) + "\n";
}

void
RadiographRegistration::VerifyInputs() const
{
  if (!m_Geometry || !m_Radiograph || (!m_CT && !m_Slab))
  {
    lfdrrExceptionMacro("registration needs a geometry, a radiograph and a CT or a light slab");
  }
  m_Geometry->Validate();
  const auto & detector = m_Geometry->GetDetectorSize();
  const auto & size = m_Radiograph->GetBufferedRegion().GetSize();
  if (size[0] != detector[0] || size[1] != detector[1])
  {
    lfdrrExceptionMacro("the radiograph is " + std::to_string(size[0]) + "x" + std::to_string(size[1]) +
                        " pixels but the geometry's detector is " + std::to_string(detector[0]) + "x" +
                        std::to_string(detector[1]));
  }
  for (int k = 0; k < 6; ++k)
  {
    if (!(m_Range[k] > 0.0 && m_Range[k] <= 90.0))
    {
      lfdrrExceptionMacro("each range value must be above 0 and at most 90 (mm, degrees)");
    }
  }
  LightSlabGeometry::VerifyPoseInRange(m_InitialPose, m_Range, "the range");
  if (m_Slab)
  {
    m_Slab->VerifyGeometry(*m_Geometry, m_SlabName);
    m_Slab->GetGeometry()->VerifyRange(m_Range);
  }
  if (m_CT)
  {
    m_Geometry->VerifySourceOutside(m_CT);
    if (m_Slab)
    {
      m_Slab->VerifyCT(m_CT.GetPointer(), m_SlabName, m_CTName);
    }
  }
}

RadiographRegistration::CTImageType::Pointer
RadiographRegistration::MakeFixedImage() const
{
  const auto & detector = m_Geometry->GetDetectorSize();
  // The radiograph as a one-slice 3-D image on the detector plane.
  auto fixed = CTImageType::New();
  fixed->SetRegions(CTImageType::SizeType{ { detector[0], detector[1], 1 } });
  CTImageType::SpacingType spacing;
  spacing[0] = m_Geometry->GetDetectorSpacing()[0];
  spacing[1] = m_Geometry->GetDetectorSpacing()[1];
  spacing[2] = 1.0;
  fixed->SetSpacing(spacing);
  fixed->SetOrigin(m_Geometry->GetDetectorOrigin());
  CTImageType::DirectionType direction;
  for (int r = 0; r < 3; ++r)
  {
    direction[r][0] = m_Geometry->GetDetectorU()[r];
    direction[r][1] = m_Geometry->GetDetectorV()[r];
    direction[r][2] = m_Geometry->GetDetectorNormal()[r];
  }
  fixed->SetDirection(direction);
  fixed->Allocate();
  std::copy(m_Radiograph->GetBufferPointer(),
            m_Radiograph->GetBufferPointer() + detector[0] * detector[1],
            fixed->GetBufferPointer());

  return fixed;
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
    standIn->SetOrigin(m_Geometry->GetIsocenter());
    standIn->Allocate();
    standIn->FillBuffer(0.0f);
    moving = standIn;
  }

  return moving;
}

RadiographRegistration::InterpolatorType::Pointer
RadiographRegistration::MakeInterpolator() const
{
  InterpolatorType::Pointer interpolator;
  if (m_Slab)
  {
    auto lf = LightFieldInterpolateImageFunction<CTImageType, double>::New();
    lf->SetSlab(m_Slab);
    lf->SetFocalPoint(m_Geometry->GetSourcePoint());
    interpolator = lf;
  }
  else
  {
    auto rc = ExactRayCastInterpolateImageFunction<CTImageType, double>::New();
    rc->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
    rc->SetWaterAttenuation(m_WaterAttenuation);
    rc->SetFocalPoint(m_Geometry->GetSourcePoint());
    interpolator = rc;
  }

  return interpolator;
}

RadiographRegistration::PenalisedMetricType::Pointer
RadiographRegistration::MakePenalisedMetric(MetricType * similarity) const
{
  auto metric = PenalisedMetricType::New();
  metric->SetMetric(similarity);
  // The box is on the pose (tx, ty, tz mm, rx, ry, rz degrees), not on the inverse motion's parameters:
  // with rotations these differ, and a true pose on the box's boundary would lie in the penalty's wall.
  TransformType::ParametersType nominal(6), halfWidths(6);
  nominal.Fill(0.0);
  for (int k = 0; k < 6; ++k)
  {
    halfWidths[k] = m_Range[k] * (1.0 + m_BoxMargin);
  }
  metric->SetBox(nominal, halfWidths);
  const ProjectionGeometry::ConstPointer geometry = m_Geometry;
  metric->SetBoxCoordinates(
    [geometry](const TransformType::ParametersType & x) {
      auto t = TransformType::New();
      t->SetComputeZYX(true);
      t->SetCenter(geometry->GetIsocenter());
      t->SetParameters(x);
      const PoseType                pose = PoseFromTransform(t);
      TransformType::ParametersType y(6);
      std::copy(pose.begin(), pose.end(), y.begin());
      return y;
    },
    [geometry](const TransformType::ParametersType & y) {
      PoseType pose;
      std::copy(y.begin(), y.end(), pose.begin());
      return ParametersFromPose(*geometry, pose);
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
  m_Optimizer->SetStepTolerance(m_StepTolerance);
  m_Optimizer->SetValueTolerance(m_ValueTolerance);
  m_Optimizer->SetMaximumIteration(m_MaximumIterations);
  m_Optimizer->MaximizeOff();
}

void
RadiographRegistration::CorrectByRayCasts(RegistrationMethodType * registration, MetricType * similarity,
                                          TransformType * transform, const std::function<void(double, double)> & run)
{
  const auto & detector = m_Geometry->GetDetectorSize();
  auto         rayCast = RayCastDRRImageFilter<CTImageType, RadiographType>::New();
  rayCast->SetInput(m_CT);
  rayCast->SetGeometry(m_Geometry);
  rayCast->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
  rayCast->SetWaterAttenuation(m_WaterAttenuation);
  rayCast->SetNumberOfThreads(m_NumberOfThreads);
  const double tolerance = m_RefinementStepTolerance > 0.0 ? m_RefinementStepTolerance : m_StepTolerance;
  for (unsigned int c = 0; c < m_NumberOfCorrections; ++c)
  {
    const auto parameters = registration->GetLastTransformParameters();
    transform->SetParameters(parameters);
    rayCast->SetTransform(transform->GetInverseTransform());
    rayCast->Update();
    similarity->SetCorrection(nullptr);
    similarity->GetValue(parameters);
    auto correction = RadiographType::New();
    correction->CopyInformation(rayCast->GetOutput());
    correction->SetRegions(rayCast->GetOutput()->GetBufferedRegion());
    correction->Allocate();
    const float * exact = rayCast->GetOutput()->GetBufferPointer();
    const float * field = similarity->GetLastDRR()->GetBufferPointer();
    float *       d = correction->GetBufferPointer();
    for (std::size_t k = 0; k < detector[0] * detector[1]; ++k)
    {
      d[k] = exact[k] - field[k];
    }
    similarity->SetCorrection(correction);
    m_NumberOfEvaluations += 2;
    run(m_RefinementStepLength, tolerance);
    // Stop when the round moved the pose by less than the paper's tolerance on every axis.
    transform->SetParameters(registration->GetLastTransformParameters());
    const PoseType after = PoseFromTransform(transform);
    transform->SetParameters(parameters);
    const PoseType before = PoseFromTransform(transform);
    ++m_NumberOfCorrectionRounds;
    bool moved = false;
    for (int k = 0; k < 6; ++k)
    {
      moved = moved || std::abs(after[k] - before[k]) >= m_StepTolerance;
    }
    if (!moved)
    {
      break;
    }
  }
}

void
RadiographRegistration::Update()
{
  this->VerifyInputs();
  const auto fixed = this->MakeFixedImage();

  auto transform = TransformType::New();
  transform->SetComputeZYX(true);
  transform->SetCenter(m_Geometry->GetIsocenter());
  auto similarity = MetricType::New();
  similarity->SetGeometry(m_Geometry);
  similarity->SetSimilarity(m_Similarity);
  similarity->SetNumberOfThreads(m_NumberOfThreads);
  this->ConfigureOptimizer();

  auto registration = RegistrationMethodType::New();
  registration->SetMetric(this->MakePenalisedMetric(similarity));
  registration->SetOptimizer(m_Optimizer);
  registration->SetTransform(transform);
  registration->SetInterpolator(this->MakeInterpolator());
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(this->MakeMovingImage());
  registration->SetFixedImageRegion(fixed->GetLargestPossibleRegion());
  registration->SetInitialTransformParameters(ParametersFromPose(*m_Geometry, m_InitialPose));
  const auto start = std::chrono::steady_clock::now();
  m_NumberOfIterations = 0;
  m_NumberOfEvaluations = 0;
  m_NumberOfCorrectionRounds = 0;
  auto run = [&](double stepLength, double stepTolerance) {
    m_Optimizer->SetStepLength(stepLength);
    m_Optimizer->SetStepTolerance(stepTolerance);
    registration->Update(); // Initialize() starts the metric's count again
    registration->SetInitialTransformParameters(registration->GetLastTransformParameters());
    m_NumberOfIterations += m_Optimizer->GetCurrentIteration();
    m_NumberOfEvaluations += similarity->GetNumberOfEvaluations();
  };
  try
  {
    run(m_StepLength, m_StepTolerance);
    if (m_RefinementStepTolerance > 0.0)
    {
      run(m_RefinementStepLength, m_RefinementStepTolerance);
    }
    if (m_Slab && m_CT && m_NumberOfCorrections > 0)
    {
      this->CorrectByRayCasts(registration, similarity, transform, run);
    }
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(std::string("registration failed: ") + e.GetDescription());
  }
  m_Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  transform->SetParameters(registration->GetLastTransformParameters());
  m_Pose = PoseFromTransform(transform);
  m_Cost = m_Optimizer->GetCurrentCost();
  // The DRR at the result (one more render, not counted).
  similarity->GetValue(registration->GetLastTransformParameters());
  m_FinalDRR = RadiographType::New();
  m_FinalDRR->Graft(const_cast<RadiographType *>(similarity->GetLastDRR()));
}

void
RadiographRegistration::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  auto six = [&os](const char * name, const std::array<double, 6> & v) {
    os << name << v[0] << " " << v[1] << " " << v[2] << " " << v[3] << " " << v[4] << " " << v[5] << std::endl;
  };
  itkPrintSelfObjectMacro(CT);
  itkPrintSelfObjectMacro(Slab);
  itkPrintSelfObjectMacro(Radiograph);
  itkPrintSelfObjectMacro(Geometry);
  os << indent << "CTName: " << m_CTName << std::endl;
  os << indent << "SlabName: " << m_SlabName << std::endl;
  os << indent << "Similarity: " << m_Similarity << std::endl;
  os << indent << "Method: " << this->GetMethod() << std::endl;
  os << indent;
  six("Range: ", m_Range);
  os << indent;
  six("InitialPose: ", m_InitialPose);
  os << indent << "StepTolerance: " << m_StepTolerance << std::endl;
  os << indent << "ValueTolerance: " << m_ValueTolerance << std::endl;
  os << indent << "StepLength: " << m_StepLength << std::endl;
  os << indent << "MaximumIterations: " << m_MaximumIterations << std::endl;
  os << indent << "RefinementStepTolerance: " << m_RefinementStepTolerance << std::endl;
  os << indent << "RefinementStepLength: " << m_RefinementStepLength << std::endl;
  os << indent << "NumberOfCorrections: " << m_NumberOfCorrections << std::endl;
  os << indent << "NumberOfCorrectionRounds: " << m_NumberOfCorrectionRounds << std::endl;
  os << indent << "BoxMargin: " << m_BoxMargin << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  itkPrintSelfObjectMacro(Optimizer);
  os << indent;
  six("Pose: ", m_Pose);
  os << indent << "Cost: " << m_Cost << std::endl;
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << std::endl;
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << std::endl;
  os << indent << "Seconds: " << m_Seconds << std::endl;
  itkPrintSelfObjectMacro(FinalDRR);
}
} // namespace itk
