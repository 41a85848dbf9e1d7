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
  OutputImageType *                     output = this->GetOutput();
  const auto &                          size = m_Geometry->GetDetectorSize();
  const auto &                          spacing = m_Geometry->GetDetectorSpacing();
  typename OutputImageType::SizeType    outSize;
  typename OutputImageType::SpacingType outSpacing;
  typename OutputImageType::PointType   outOrigin;
  for (unsigned int d = 0; d < 2; ++d)
  {
    outSize[d] = size[d];
    outSpacing[d] = spacing[d];
    outOrigin[d] = -0.5 * (static_cast<double>(size[d]) - 1.0) * spacing[d];
  }
  output->SetLargestPossibleRegion(typename OutputImageType::RegionType(outSize));
  output->SetSpacing(outSpacing);
  output->SetOrigin(outOrigin);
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
  long long             missed = 0;
  auto                  renderRow = [&](int j) {
    long long rowMissed = 0;
    for (int i = 0; i < nu; ++i)
    {
      bool         inside = false;
      const double value = slab->EvaluateRay(source, toCT(g.GetPixelCenter(i, j)), inside);
      buffer[static_cast<size_t>(j) * nu + i] = inside ? static_cast<OutputPixelType>(value) : outside;
      rowMissed += !inside;
    }
    return rowMissed;
  };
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
