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
#ifndef itkLightFieldImageFilter_hxx
#define itkLightFieldImageFilter_hxx

#include "itkLightFieldImageFilter.h"

#include <cmath>
#include <omp.h>

namespace itk {
template <typename TOutputImage>
LightFieldImageFilter<TOutputImage>::LightFieldImageFilter()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::SetInput(const LightSlab * slab)
{
  this->SetNthInput(0, const_cast<LightSlab *>(slab));
}

template <typename TOutputImage>
const LightSlab *
LightFieldImageFilter<TOutputImage>::GetInput() const
{
  return itkDynamicCastInDebugMode<const LightSlab *>(this->ProcessObject::GetInput(0));
}

template <typename TOutputImage>
ModifiedTimeType
LightFieldImageFilter<TOutputImage>::GetMTime() const
{
  ModifiedTimeType t = Superclass::GetMTime();
  if (m_Geometry)
  {
    t = std::max(t, m_Geometry->GetMTime());
  }
  if (m_Transform)
  {
    t = std::max(t, m_Transform->GetMTime());
  }
  return t;
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::GenerateOutputInformation()
{
  if (!m_Geometry)
  {
    itkExceptionMacro("no projection geometry is set");
  }
  m_Geometry->Validate();
  m_Geometry->SetDetectorGridOf(this->GetOutput());
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::GenerateData()
{
  const LightSlab * slab = this->GetInput();
  if (!slab || !slab->GetGeometry() || !slab->GetData())
  {
    itkExceptionMacro("the light slab is empty");
  }
  OutputImageType * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();

  typename TransformType::ConstPointer inverse;
  if (m_Transform)
  {
    inverse = m_Transform->GetInverseTransform().GetPointer();
    if (!inverse)
    {
      itkExceptionMacro("the pose transform is not invertible");
    }
  }
  const ProjectionGeometry & g = *m_Geometry;
  auto toCT = [&inverse](const ProjectionGeometry::PointType & p) { return inverse ? inverse->TransformPoint(p) : p; };
  const auto            source = toCT(g.GetSourcePoint());
  const int             nu = static_cast<int>(g.GetDetectorSize()[0]);
  const int             nv = static_cast<int>(g.GetDetectorSize()[1]);
  OutputPixelType *     buffer = output->GetBufferPointer();
  const OutputPixelType outside = m_OutsideValue;
  const bool            affine = !inverse || inverse->IsLinear();

  // For a linear pose the ray direction d = P'(i, j) - S' is affine in (i, j), and so are its components
  // along the slab's normal and axes: each pixel costs three additions, one division and the lookup.
  const LightSlabGeometry & sg = *slab->GetGeometry();
  const auto &              n = sg.GetNormal();
  const auto &              e1 = sg.GetAxis1();
  const auto &              e2 = sg.GetAxis2();
  const auto                rel = source - sg.GetSource();
  const double              depth0 = rel * n;
  const double              q1 = rel * e1, q2 = rel * e2;
  const auto &              start = sg.GetStart();
  const auto &              spacing = sg.GetSpacing();
  const double              planes[2] = { 0.0, sg.GetVirtualPlaneDistance() };
  const double inverseSpacing[4] = { 1.0 / spacing[0], 1.0 / spacing[1], 1.0 / spacing[2], 1.0 / spacing[3] };
  const auto   d00 = toCT(g.GetPixelCenter(0, 0)) - source;
  const auto   di = toCT(g.GetPixelCenter(1, 0)) - source - d00;
  const auto   dj = toCT(g.GetPixelCenter(0, 1)) - source - d00;
  auto         renderRow = [&](int j) {
    long long rowMissed = 0;
    for (int i = 0; i < nu; ++i)
    {
      bool   inside = false;
      double value;
      if (affine)
      {
        const auto                             d = d00 + di * static_cast<double>(i) + dj * static_cast<double>(j);
        const double                           r = 1.0 / (d * n);
        const double                           a1 = d * e1, a2 = d * e2;
        LightSlabGeometry::ContinuousIndexType c;
        for (int k = 0; k < 2; ++k)
        {
          const double lambda = (planes[k] - depth0) * r;
          c[2 * k] = (q1 + a1 * lambda - start[2 * k]) * inverseSpacing[2 * k];
          c[2 * k + 1] = (q2 + a2 * lambda - start[2 * k + 1]) * inverseSpacing[2 * k + 1];
        }
        value = std::isfinite(r) ? slab->Evaluate(c, inside) : 0.0;
      }
      else
      {
        value = slab->EvaluateRay(source, toCT(g.GetPixelCenter(i, j)), inside);
      }
      buffer[static_cast<size_t>(j) * nu + i] = inside ? static_cast<OutputPixelType>(value) : outside;
      rowMissed += !inside;
    }
    return rowMissed;
  };
  long long missed = 0;
  if (m_Serial)
  {
    for (int j = 0; j < nv; ++j)
    {
      missed += renderRow(j);
    }
  }
  else
  {
    const int threads = m_NumberOfThreads > 0 ? m_NumberOfThreads : omp_get_num_procs();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) reduction(+ : missed)
    for (int j = 0; j < nv; ++j)
    {
      missed += renderRow(j);
    }
  }
  m_NumberOfRaysOutside = static_cast<SizeValueType>(missed);
  this->UpdateProgress(1.0f);
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  itkPrintSelfObjectMacro(Transform);
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "Serial: " << (m_Serial ? "On" : "Off") << std::endl;
  os << indent << "OutsideValue: " << m_OutsideValue << std::endl;
  os << indent << "NumberOfRaysOutside: " << m_NumberOfRaysOutside << std::endl;
}
} // namespace itk

#endif
