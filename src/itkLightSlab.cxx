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
#include "itkLightSlab.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include "itkLightSlabLineKernels.h"
#include "itkMappedFile.h"

namespace itk
{
void
LightSlab::SetGeometryAndData(const GeometryType * geometry, DataType * data)
{
  if (!geometry || !data)
  {
    lfdrrExceptionMacro("a light slab needs a geometry and data");
  }
  geometry->Validate();
  this->SetVerifiedCT(nullptr, 0); // another geometry may record another CT
  const auto & n = geometry->GetSize();
  const auto & size = data->GetBufferedRegion().GetSize();
  if (size[0] != n[2] || size[1] != n[3] || size[2] != n[0] || size[3] != n[1])
  {
    lfdrrExceptionMacro("the light slab data are " + std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" +
                        std::to_string(size[2]) + "x" + std::to_string(size[3]) + " samples but its geometry says " +
                        std::to_string(n[2]) + "x" + std::to_string(n[3]) + "x" + std::to_string(n[0]) + "x" +
                        std::to_string(n[1]));
  }
  m_Geometry = geometry;
  m_Data = data;
  for (int k = 0; k < 4; ++k)
  {
    m_Size[k] = static_cast<int>(n[k]);
  }
  m_Stride[2] = 1;
  m_Stride[3] = n[2];
  m_Stride[0] = static_cast<long long>(n[2]) * n[3];
  m_Stride[1] = m_Stride[0] * n[0];
  m_Buffer = data->GetBufferPointer();
  const auto * mapped = dynamic_cast<const MappedFile::FloatContainer *>(data->GetPixelContainer());
  m_Mapping = mapped ? mapped->GetMapping() : nullptr;
  this->Modified();
}

bool
LightSlab::IsLineKernelAvailable(LineKernel kernel)
{
  return LightSlabLineKernels::IsAvailable(kernel);
}

SizeValueType
LightSlab::EvaluateLine(const RayLine & line, int count, int first, int last, float * out, float outside,
                        LineKernel kernel) const
{
  static const LineKernel fastest = IsLineKernelAvailable(LineKernel::AVX512) ? LineKernel::AVX512
                                    : IsLineKernelAvailable(LineKernel::AVX2) ? LineKernel::AVX2
                                                                              : LineKernel::Portable;
  if (kernel == LineKernel::Automatic)
  {
    kernel = fastest;
  }
  else if (!IsLineKernelAvailable(kernel))
  {
    lfdrrExceptionMacro("this processor cannot run the requested light-field kernel");
  }
  return LightSlabLineKernels::Evaluate({ m_Buffer, m_Size, m_Stride }, line, count, out, outside, kernel, first, last);
}

bool
LightSlab::IsMapped() const
{
  return m_Mapping != nullptr;
}

void
LightSlab::VerifyMapping() const
{
  if (m_Mapping && m_Mapping->IsDamaged())
  {
    lfdrrExceptionMacro(m_Mapping->GetFileName()
                        << ": the light slab file was cut while in use (the DRR is refused; read the slab again)");
  }
}

void
LightSlab::VerifyFile() const
{
  this->VerifyMapping();
  if (m_Mapping && m_Mapping->HasChanged())
  {
    lfdrrExceptionMacro(m_Mapping->GetFileName()
                        << ": the light slab file changed while it was read; the DRRs are not written (read the slab "
                           "again once it is written)");
  }
}

double
LightSlab::EvaluateRay(const PointType & p0, const PointType & p1, bool & inside) const
{
  ContinuousIndexType index;
  if (!m_Geometry->RayToSlab(p0, p1, index))
  {
    inside = false;
    return 0.0;
  }
  return this->Evaluate(index, inside);
}


void
LightSlab::VerifyGeometry(const ProjectionGeometry & geometry, const std::string & slabName) const
{
  if (!m_Geometry)
  {
    lfdrrExceptionMacro(slabName << ": the light slab is empty");
  }
  m_Geometry->VerifyProjectionGeometry(geometry, slabName);
}

void
LightSlab::VerifyCTFingerprint(const std::string & fingerprint, const std::string & slabName,
                               const std::string & ctName) const
{
  if (!m_Geometry)
  {
    lfdrrExceptionMacro(slabName << ": the light slab is empty");
  }
  m_Geometry->VerifyCTFingerprint(fingerprint, slabName, ctName);
}

bool
LightSlab::IsVerifiedCT(const void * ct, ModifiedTimeType time) const
{
  std::lock_guard<std::mutex> lock(m_VerifiedMutex);
  return ct == m_VerifiedCT && time == m_VerifiedCTTime;
}

void
LightSlab::SetVerifiedCT(const void * ct, ModifiedTimeType time) const
{
  std::lock_guard<std::mutex> lock(m_VerifiedMutex);
  m_VerifiedCT = ct;
  m_VerifiedCTTime = time;
}

unsigned long long
LightSlab::AvailableMemory()
{
  return AvailableSystemMemory();
}

void
LightSlab::Initialize()
{
  Superclass::Initialize();
  m_Geometry = nullptr;
  m_Data = nullptr;
  m_Mapping = nullptr;
  m_Buffer = nullptr;
}

void
LightSlab::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  itkPrintSelfObjectMacro(Data);
  os << indent << "Mapped: " << (m_Mapping ? "yes" : "no") << std::endl;
}
} // namespace itk
