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
#ifndef itkRayCastDRRImageFilter_hxx
#define itkRayCastDRRImageFilter_hxx

#include "itkRayCastDRRImageFilter.h"
#include "itkExactRayCastInterpolateImageFunction.h"

#include <atomic>
#include "itkLightFieldDRRCommon.h"
#include <thread>

namespace itk
{
template <typename TInputImage, typename TOutputImage>
void
RayCastDRRImageFilter<TInputImage, TOutputImage>::SetInput(const InputImageType * ct)
{
  this->SetNthInput(0, const_cast<InputImageType *>(ct));
}

template <typename TInputImage, typename TOutputImage>
auto
RayCastDRRImageFilter<TInputImage, TOutputImage>::GetInput() const -> const InputImageType *
{
  return itkDynamicCastInDebugMode<const InputImageType *>(this->ProcessObject::GetInput(0));
}

template <typename TInputImage, typename TOutputImage>
void
RayCastDRRImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<InputImageType *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
RayCastDRRImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  const InputImageType * input = this->GetInput();
  OutputImageType *      output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();

  // The weights are rebuilt only when the CT or the conversion changed: a new pose reuses them.
  const bool stale =
    !m_Interpolator || m_Interpolator->GetInputImage() != input || input->GetMTime() > m_InterpolatorTime ||
    m_Interpolator->GetConvertHUToAttenuation() != m_ConvertHUToAttenuation ||
    m_Interpolator->GetWaterAttenuation() != m_WaterAttenuation || m_Interpolator->GetThreshold() != m_Threshold ||
    m_Interpolator->GetSumStoredValues() != m_SumStoredValues || m_Interpolator->GetCTRegion() != m_CTRegion;
  if (stale)
  {
    m_Interpolator = InterpolatorType::New();
    m_Interpolator->SetConvertHUToAttenuation(m_ConvertHUToAttenuation);
    m_Interpolator->SetWaterAttenuation(m_WaterAttenuation);
    m_Interpolator->SetThreshold(m_Threshold);
    m_Interpolator->SetSumStoredValues(m_SumStoredValues);
    m_Interpolator->SetCTRegion(m_CTRegion);
    m_Interpolator->SetInputImage(input);
    m_InterpolatorTime = input->GetMTime();
  }

  this->GetGeometry()->VerifyIsocenterInside(input); // the geometry of another volume, or a typing error
  const auto inverse = this->GetInverseMotion();
  auto toCT = [&inverse](const ProjectionGeometry::PointType & p) { return inverse ? inverse->TransformPoint(p) : p; };
  const auto source = toCT(this->GetGeometry()->GetSourcePoint());
  if (m_Interpolator->IsInsideVolume(source))
  {
    lfdrrExceptionMacro("the source lies inside the CT volume (at this pose); move it outside the CT");
  }

  const auto &               size = this->GetGeometry()->GetDetectorSize();
  const int                  nu = static_cast<int>(size[0]);
  const int                  nv = static_cast<int>(size[1]);
  constexpr int              tile = 16;
  const int                  tilesU = (nu + tile - 1) / tile;
  const int                  tilesV = (nv + tile - 1) / tile;
  const int                  tiles = tilesU * tilesV;
  OutputPixelType *          buffer = output->GetBufferPointer();
  const InterpolatorType &   caster = *m_Interpolator;
  const ProjectionGeometry & geometry = *this->GetGeometry();

  // The render window: tiles that meet it are cast whole (their rays' lanes as without a window), the pixels
  // outside it hold 0.
  const auto window = this->GetPixelsToRender();
  const int  w0 = static_cast<int>(window.GetIndex()[0]), w1 = w0 + static_cast<int>(window.GetSize()[0]);
  const int  h0 = static_cast<int>(window.GetIndex()[1]), h1 = h0 + static_cast<int>(window.GetSize()[1]);

  auto renderTile = [&](int t) {
    const int u0 = (t % tilesU) * tile;
    const int v0 = (t / tilesU) * tile;
    const int u1 = std::min(u0 + tile, nu);
    const int v1 = std::min(v0 + tile, nv);
    if (u1 <= w0 || u0 >= w1 || v1 <= h0 || v0 >= h1)
    {
      for (int j = v0; j < v1; ++j)
      {
        std::fill(
          buffer + static_cast<size_t>(j) * nu + u0, buffer + static_cast<size_t>(j) * nu + u1, OutputPixelType{});
      }
      return;
    }
    // A tile's row of rays goes through the CT together (SIMD lanes of neighbouring rays).
    typename InterpolatorType::InputPointType targets[tile];
    double                                    sums[tile];
    for (int j = v0; j < v1; ++j)
    {
      OutputPixelType * row = buffer + static_cast<size_t>(j) * nu;
      if (j < h0 || j >= h1)
      {
        std::fill(row + u0, row + u1, OutputPixelType{});
        continue;
      }
      for (int i = u0; i < u1; ++i)
      {
        targets[i - u0] = toCT(geometry.GetPixelCenter(i, j));
      }
      caster.IntegrateRays(source, targets, static_cast<unsigned int>(u1 - u0), sums);
      for (int i = u0; i < u1; ++i)
      {
        row[i] = i >= w0 && i < w1 ? static_cast<OutputPixelType>(sums[i - u0]) : OutputPixelType{};
      }
    }
  };

  std::atomic<int>  done{ 0 };
  std::atomic<bool> abort{ false };
  this->UpdateProgress(0.0f);
  if (this->GetSerial())
  {
    for (int t = 0; t < tiles && !this->GetAbortGenerateData(); ++t)
    {
      renderTile(t);
      this->UpdateProgress(static_cast<float>(t + 1) / tiles);
    }
  }
  else
  {
    const int  threads = this->GetThreadsToUse();
    const auto caller = std::this_thread::get_id();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int t = 0; t < tiles; ++t)
    {
      if (abort.load(std::memory_order_relaxed))
      {
        continue;
      }
      renderTile(t);
      const int finished = ++done;
      // Observers run on the calling thread only (OpenMP's master thread).
      if (std::this_thread::get_id() == caller)
      {
        this->UpdateProgress(static_cast<float>(finished) / tiles);
        if (this->GetAbortGenerateData())
        {
          abort = true;
        }
      }
    }
  }
  if (abort || this->GetAbortGenerateData())
  {
    ProcessAborted e(__FILE__, __LINE__);
    e.SetDescription("DRR rendering aborted");
    throw e;
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
RayCastDRRImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Interpolator);
  os << indent << "ConvertHUToAttenuation: " << (m_ConvertHUToAttenuation ? "On" : "Off") << std::endl;
  os << indent << "WaterAttenuation: " << m_WaterAttenuation << std::endl;
  os << indent << "Threshold: " << m_Threshold << std::endl;
  os << indent << "CTRegion: " << m_CTRegion.Describe() << std::endl;
  os << indent << "SumStoredValues: " << (m_SumStoredValues ? "On" : "Off") << std::endl;
}
} // namespace itk

#endif
