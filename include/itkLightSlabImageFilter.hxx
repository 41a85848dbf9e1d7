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
#ifndef itkLightSlabImageFilter_hxx
#define itkLightSlabImageFilter_hxx

#include "itkLightSlabImageFilter.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <atomic>
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include <thread>

namespace itk
{
template <typename TInputImage>
LightSlabImageFilter<TInputImage>::LightSlabImageFilter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TInputImage>
void
LightSlabImageFilter<TInputImage>::SetInput(const InputImageType * ct)
{
  this->SetNthInput(0, const_cast<InputImageType *>(ct));
}

template <typename TInputImage>
auto
LightSlabImageFilter<TInputImage>::GetInput() const -> const InputImageType *
{
  return itkDynamicCastInDebugMode<const InputImageType *>(this->ProcessObject::GetInput(0));
}

template <typename TInputImage>
LightSlab *
LightSlabImageFilter<TInputImage>::GetOutput()
{
  return itkDynamicCastInDebugMode<LightSlab *>(this->ProcessObject::GetOutput(0));
}

template <typename TInputImage>
const LightSlab *
LightSlabImageFilter<TInputImage>::GetOutput() const
{
  return itkDynamicCastInDebugMode<const LightSlab *>(this->ProcessObject::GetOutput(0));
}

template <typename TInputImage>
LightSlab::Pointer
LightSlabImageFilter<TInputImage>::GetSlab() const
{
  const LightSlab * output = this->GetOutput();
  if (!output->GetGeometry() || !output->GetData())
  {
    lfdrrExceptionMacro("the light slab has not been computed (Update() first)");
  }
  auto slab = LightSlab::New();
  slab->SetGeometryAndData(output->GetGeometry(), const_cast<DataType *>(output->GetData()));
  return slab;
}

template <typename TInputImage>
ProcessObject::DataObjectPointer
LightSlabImageFilter<TInputImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return LightSlab::New().GetPointer();
}

template <typename TInputImage>
ModifiedTimeType
LightSlabImageFilter<TInputImage>::GetMTime() const
{
  const ModifiedTimeType t = Superclass::GetMTime();
  return m_SlabGeometry ? std::max(t, m_SlabGeometry->GetMTime()) : t;
}

template <typename TInputImage>
void
LightSlabImageFilter<TInputImage>::GenerateOutputInformation()
{
  if (!m_SlabGeometry)
  {
    lfdrrExceptionMacro("no light slab geometry is set");
  }
  m_SlabGeometry->Validate();
}

template <typename TInputImage>
void
LightSlabImageFilter<TInputImage>::GenerateInputRequestedRegion()
{
  if (auto * input = const_cast<InputImageType *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
LightSlabImageFilter<TInputImage>::GenerateData()
{
  m_CTRegion.Verify(this->GetInput()); // a box outside the CT, before anything is allocated
  // Refuse before allocating: the samples plus the caster's float copy of the CT.
  const unsigned long long need =
    m_SlabGeometry->GetNumberOfBytes() + this->GetInput()->GetBufferedRegion().GetNumberOfPixels() * sizeof(float);
  const unsigned long long limit = m_MemoryLimit > 0 ? m_MemoryLimit : LightSlab::AvailableMemory();
  if (limit > 0 && need > limit)
  {
    lfdrrExceptionMacro("the light slab needs " << need / (1024 * 1024) << " MiB but only " << limit / (1024 * 1024)
                                                << " MiB are available; use fewer focal or image-plane samples");
  }
  const auto & size = m_SlabGeometry->GetSize();
  auto         data = DataType::New();
  data->SetRegions(typename DataType::SizeType{ { size[2], size[3], size[0], size[1] } });
  data->Allocate();
  // A gibibyte of samples faults in per 2 MiB, not per 4 KiB, as the rays first write it.
  AdviseHugePages(data->GetBufferPointer(), data->GetBufferedRegion().GetNumberOfPixels() * sizeof(float));

  auto caster = InterpolatorType::New();
  caster->SetConvertHUToAttenuation(m_SlabGeometry->GetConvertHUToAttenuation());
  caster->SetWaterAttenuation(m_SlabGeometry->GetWaterAttenuation());
  caster->SetCTRegion(m_CTRegion);
  caster->SetInputImage(this->GetInput());

  const auto &           n = m_SlabGeometry->GetSize();
  const long long        rows = static_cast<long long>(n[0]) * n[1] * n[3]; // (u, v, t) rows of s samples
  float *                buffer = data->GetBufferPointer();
  const auto &           geometry = *m_SlabGeometry;
  std::atomic<long long> done{ 0 };
  std::atomic<bool>      abort{ false };
  const int              threads = LightFieldDRRNumberOfThreads(m_NumberOfThreads);
  long long              lastReported = 0; // the calling thread's only
  const auto             caller = std::this_thread::get_id();
  this->UpdateProgress(0.0f);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (long long row = 0; row < rows; ++row)
  {
    if (abort.load(std::memory_order_relaxed))
    {
      continue;
    }
    // row = t + nt (u + nu v)
    const long long t = row % n[3];
    const long long u = (row / n[3]) % n[0];
    const long long v = row / (static_cast<long long>(n[3]) * n[0]);
    const auto      focal = geometry.FocalPoint(static_cast<double>(u), static_cast<double>(v));
    float *         out = buffer + row * n[2];
    // The row's rays go through the CT together, in chunks of neighbours (SIMD lanes).
    constexpr unsigned int                    chunk = 32;
    typename InterpolatorType::InputPointType targets[chunk];
    double                                    sums[chunk];
    for (unsigned int s0 = 0; s0 < n[2]; s0 += chunk)
    {
      const unsigned int count = std::min(chunk, static_cast<unsigned int>(n[2]) - s0);
      for (unsigned int k = 0; k < count; ++k)
      {
        targets[k] = geometry.VirtualPoint(s0 + k, static_cast<double>(t));
      }
      caster->IntegrateRays(focal, targets, count, sums);
      for (unsigned int k = 0; k < count; ++k)
      {
        out[s0 + k] = static_cast<float>(sums[k]);
      }
    }
    const long long finished = ++done;
    if (std::this_thread::get_id() == caller && finished - lastReported > rows / 200)
    {
      lastReported = finished;
      this->UpdateProgress(static_cast<float>(finished) / rows);
      if (this->GetAbortGenerateData())
      {
        abort = true;
      }
    }
  }
  if (abort || this->GetAbortGenerateData())
  {
    ProcessAborted e(__FILE__, __LINE__);
    e.SetDescription("light slab computation aborted");
    throw e;
  }
  auto recorded = GeometryType::New();
  recorded->FromJSONString(m_SlabGeometry->ToJSONString(), "the slab geometry");
  recorded->SetCTRegion(m_CTRegion);
  recorded->SetCTFingerprint(CTFingerprint(this->GetInput()) +
                             (m_CTRegion.IsSet() ? " " + m_CTRegion.ToString() : std::string()));
  this->GetOutput()->SetGeometryAndData(recorded, data);
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
std::string
LightSlabImageFilter<TInputImage>::CTFingerprint(const InputImageType * ct)
{
  return LightSlabGeometry::ComputeCTFingerprint(ct);
}

template <typename TInputImage>
void
LightSlabImageFilter<TInputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(SlabGeometry);
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "MemoryLimit: " << m_MemoryLimit << std::endl;
  os << indent << "CTRegion: " << m_CTRegion.Describe() << std::endl;
}
} // namespace itk

#endif
