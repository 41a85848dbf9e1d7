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
#include <type_traits>
#include <vector>
#include "itkLightFieldDRRCommon.h"
#include <atomic>
#include <thread>

namespace itk
{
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
void
LightFieldImageFilter<TOutputImage>::GenerateData()
{
  const LightSlab * slab = this->GetInput();
  if (!slab || !slab->GetGeometry() || !slab->GetData())
  {
    lfdrrExceptionMacro("the light slab is empty");
  }
  typename Superclass::PoseType pose;
  if (this->GetPose(pose))
  {
    slab->GetGeometry()->VerifyPose(pose);
  }
  OutputImageType * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  m_NumberOfRaysOutside = this->RenderRows(
    this->GetInverseMotion(), output->GetBufferPointer(), this->GetSerial() ? 1 : this->GetThreadsToUse());
  slab->VerifyFile();
  this->UpdateProgress(1.0f);
}

template <typename TOutputImage>
SizeValueType
LightFieldImageFilter<TOutputImage>::RenderPose(const PoseType & pose, OutputPixelType * buffer) const
{
  this->VerifyPose(pose);
  const LightSlab *   slab = this->GetInput();
  const SizeValueType outside = this->RenderRows(this->GetInverseMotion(pose), buffer, 1);
  slab->VerifyFile();
  return outside;
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::VerifyPose(const PoseType & pose) const
{
  const LightSlab * slab = this->GetInput();
  if (!slab || !slab->GetGeometry() || !slab->GetData())
  {
    lfdrrExceptionMacro("the light slab is empty");
  }
  slab->GetGeometry()->VerifyPose(pose);
}

template <typename TOutputImage>
std::array<double, 2>
LightFieldImageFilter<TOutputImage>::GetRenderOrderKey(const PoseType & pose) const
{
  const auto   focal = this->FocalIndex(pose);
  const double row = std::floor(focal[1]);
  const double along = static_cast<long long>(row) % 2 == 0 ? focal[0] : -focal[0];
  return { { row, along } };
}

template <typename TOutputImage>
std::array<double, 2>
LightFieldImageFilter<TOutputImage>::FocalIndex(const PoseType & pose) const
{
  const LightSlab * slab = this->GetInput();
  if (!slab || !slab->GetGeometry())
  {
    lfdrrExceptionMacro("the light slab is empty");
  }
  const LightSlabGeometry & sg = *slab->GetGeometry();
  const auto rel = this->GetInverseMotion(pose)->TransformPoint(this->GetGeometry()->GetSourcePoint()) - sg.GetSource();
  return { { (rel * sg.GetAxis1() - sg.GetStart()[0]) / sg.GetSpacing()[0],
             (rel * sg.GetAxis2() - sg.GetStart()[1]) / sg.GetSpacing()[1] } };
}

template <typename TOutputImage>
SizeValueType
LightFieldImageFilter<TOutputImage>::RenderRows(const TransformType * inverse, OutputPixelType * buffer,
                                                int threads) const
{
  const LightSlab *          slab = this->GetInput();
  const ProjectionGeometry & g = *this->GetGeometry();
  auto toCT = [&inverse](const ProjectionGeometry::PointType & p) { return inverse ? inverse->TransformPoint(p) : p; };
  const auto            source = toCT(g.GetSourcePoint());
  const int             nu = static_cast<int>(g.GetDetectorSize()[0]);
  const int             nv = static_cast<int>(g.GetDetectorSize()[1]);
  const OutputPixelType outside = m_OutsideValue;
  // The render window: rows v0 <= j < v1, columns u0 <= i < u1; the pixels outside it hold 0.
  const auto window = this->GetPixelsToRender();
  const int  u0 = static_cast<int>(window.GetIndex()[0]), u1 = u0 + static_cast<int>(window.GetSize()[0]);
  const int  v0 = static_cast<int>(window.GetIndex()[1]), v1 = v0 + static_cast<int>(window.GetSize()[1]);
  const bool affine = !inverse || inverse->IsLinear();

  // For a linear pose the ray direction d = P'(i, j) - S' is affine in (i, j), and so are its components
  // along the slab's normal and axes: a detector row is a LightSlab::RayLine, rendered by the vectorised kernel.
  const LightSlabGeometry & sg = *slab->GetGeometry();
  const auto &              n = sg.GetNormal();
  const auto &              e1 = sg.GetAxis1();
  const auto &              e2 = sg.GetAxis2();
  const auto                rel = source - sg.GetSource();
  const double              depth0 = rel * n;
  const double              q[2] = { rel * e1, rel * e2 };
  const auto &              start = sg.GetStart();
  const auto &              spacing = sg.GetSpacing();
  const double              planes[2] = { 0.0, sg.GetVirtualPlaneDistance() };
  LightSlab::RayLine        line{};
  for (int k = 0; k < 4; ++k)
  {
    line.offset[k] = (q[k % 2] - start[k]) / spacing[k];
    line.scale[k] = (planes[k / 2] - depth0) / spacing[k];
  }
  const auto d00 = toCT(g.GetPixelCenter(0, 0)) - source;
  const auto di = toCT(g.GetPixelCenter(1, 0)) - source - d00;
  const auto dj = toCT(g.GetPixelCenter(0, 1)) - source - d00;
  auto       renderRow = [&](int j, std::vector<float> & scratch) {
    OutputPixelType * row = buffer + static_cast<size_t>(j) * nu;
    if (j < v0 || j >= v1)
    {
      std::fill(row, row + nu, OutputPixelType{});
      return 0LL;
    }
    std::fill(row, row + u0, OutputPixelType{});
    std::fill(row + u1, row + nu, OutputPixelType{});
    if (affine)
    {
      const auto         d = d00 + dj * static_cast<double>(j);
      LightSlab::RayLine r = line;
      r.x0 = d * e1;
      r.dx = di * e1;
      r.y0 = d * e2;
      r.dy = di * e2;
      r.z0 = d * n;
      r.dz = di * n;
      if constexpr (std::is_same<OutputPixelType, float>::value)
      {
        return static_cast<long long>(slab->EvaluateLine(r, nu, u0, u1, row, static_cast<float>(outside)));
      }
      else
      {
        scratch.resize(nu);
        const auto rowMissed = slab->EvaluateLine(r, nu, u0, u1, scratch.data(), static_cast<float>(outside));
        std::copy(scratch.begin() + u0, scratch.begin() + u1, row + u0);
        return static_cast<long long>(rowMissed);
      }
    }
    long long rowMissed = 0;
    for (int i = u0; i < u1; ++i)
    {
      bool         inside = false;
      const double value = slab->EvaluateRay(source, toCT(g.GetPixelCenter(i, j)), inside);
      row[i] = inside ? static_cast<OutputPixelType>(value) : outside;
      rowMissed += !inside;
    }
    return rowMissed;
  };
  long long missed = 0;
  if (threads == 1)
  {
    std::vector<float> scratch;
    for (int j = 0; j < nv; ++j)
    {
      missed += renderRow(j, scratch);
    }
  }
  else if (m_UseITKThreadPool)
  {
    std::atomic<long long> rowsMissed{ 0 };
    auto *                 threader = this->GetMultiThreader();
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
    threader->ParallelizeArray(
      0,
      nv,
      [&](SizeValueType j) {
        std::vector<float> scratch;
        rowsMissed += renderRow(static_cast<int>(j), scratch);
      },
      nullptr);
    missed = rowsMissed;
  }
  else
  {
#pragma omp parallel num_threads(threads) reduction(+ : missed)
    {
      std::vector<float> scratch;
#pragma omp for schedule(static)
      for (int j = 0; j < nv; ++j)
      {
        missed += renderRow(j, scratch);
      }
    }
  }
  return static_cast<SizeValueType>(missed);
}

template <typename TOutputImage>
void
LightFieldImageFilter<TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "UseITKThreadPool: " << (m_UseITKThreadPool ? "On" : "Off") << std::endl;
  os << indent << "OutsideValue: " << m_OutsideValue << std::endl;
  os << indent << "NumberOfRaysOutside: " << m_NumberOfRaysOutside << std::endl;
}
} // namespace itk

#endif
