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
#include "itkRayCastCorrection.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRayCastDRRImageFilter.h"

#include <cmath>

namespace itk
{
void
RayCastCorrection::SetGeometries(const std::vector<ProjectionGeometry::ConstPointer> & geometries)
{
  m_Geometries = geometries;
  this->Modified();
}

void
RayCastCorrection::Run(RegistrationMethodType * registration, MultiViewMetricType * similarity,
                       TransformType * transform, const std::function<void()> & refine)
{
  m_NumberOfRounds = 0;
  m_NumberOfEvaluations = 0;
  if (!m_CT || m_Geometries.size() != similarity->GetNumberOfViews())
  {
    lfdrrExceptionMacro("the ray-cast correction needs the CT and one geometry per view ("
                        << similarity->GetNumberOfViews() << " views, " << m_Geometries.size() << " geometries)");
  }
  using RayCastType = RayCastDRRImageFilter<CTImageType, RadiographType>;
  std::vector<RayCastType::Pointer> rayCasts;
  for (const auto & geometry : m_Geometries)
  {
    auto rayCast = RayCastType::New();
    rayCast->SetInput(m_CT);
    rayCast->SetGeometry(geometry);
    rayCast->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
    rayCast->SetWaterAttenuation(m_WaterAttenuation);
    rayCast->SetCTRegion(m_CTRegion);
    rayCast->SetNumberOfThreads(m_NumberOfThreads);
    rayCasts.push_back(rayCast);
  }
  for (unsigned int c = 0; c < m_MaximumNumberOfRounds; ++c)
  {
    const auto parameters = registration->GetLastTransformParameters();
    transform->SetParameters(parameters);
    // Each view's correction: its ray-cast DRR less its light-field DRR at the found pose.
    for (unsigned int k = 0; k < m_Geometries.size(); ++k)
    {
      auto * view = similarity->GetViewMetric(k);
      auto & rayCast = rayCasts[k];
      rayCast->SetRayTransform(transform); // the registration's transform moves the rays
      rayCast->Update();
      view->SetCorrection(nullptr);
      // The whole light-field DRR, so that the correction holds on every pixel (the answer's DRR is whole).
      const bool windowed = view->GetRenderUsedPixelsOnly();
      view->RenderUsedPixelsOnlyOff();
      view->GetValue(parameters);
      auto correction = RadiographType::New();
      correction->CopyInformation(rayCast->GetOutput());
      correction->SetRegions(rayCast->GetOutput()->GetBufferedRegion());
      correction->Allocate();
      const float * exact = rayCast->GetOutput()->GetBufferPointer();
      const float * field = view->GetLastDRR()->GetBufferPointer();
      float *       d = correction->GetBufferPointer();
      const auto    n = correction->GetBufferedRegion().GetNumberOfPixels();
      for (std::size_t p = 0; p < n; ++p)
      {
        d[p] = exact[p] - field[p];
      }
      view->SetRenderUsedPixelsOnly(windowed);
      view->SetCorrection(correction);
      m_NumberOfEvaluations += 2;
    }
    refine();
    // Stop when the round moved the pose by less than the paper's tolerance on every axis.
    transform->SetParameters(registration->GetLastTransformParameters());
    const ProjectionGeometry::PoseType after = ProjectionGeometry::PoseFromRegistrationTransform(transform);
    transform->SetParameters(parameters);
    const ProjectionGeometry::PoseType before = ProjectionGeometry::PoseFromRegistrationTransform(transform);
    ++m_NumberOfRounds;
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
RayCastCorrection::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(CT);
  os << indent << "Geometries: " << m_Geometries.size() << std::endl;
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "MaximumNumberOfRounds: " << m_MaximumNumberOfRounds << std::endl;
  os << indent << "StepTolerance: " << m_StepTolerance << std::endl;
  os << indent << "NumberOfRounds: " << m_NumberOfRounds << std::endl;
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << std::endl;
}
} // namespace itk
