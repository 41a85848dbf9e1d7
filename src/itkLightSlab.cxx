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
#include "itkLightFieldDRRFail.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkMetaDataObject.h"
#include "itkNrrdImageIO.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

namespace itk {
namespace {
using lfdrr_detail::Fail;

constexpr const char * GeometryKey = "LightSlabGeometry";
} // namespace

void
LightSlab::SetGeometryAndData(const GeometryType * geometry, DataType * data)
{
  if (!geometry || !data)
  {
    Fail("a light slab needs a geometry and data");
  }
  geometry->Validate();
  const auto & n = geometry->GetSize();
  const auto & size = data->GetBufferedRegion().GetSize();
  if (size[0] != n[2] || size[1] != n[3] || size[2] != n[0] || size[3] != n[1])
  {
    Fail("the light slab data are " + std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" +
         std::to_string(size[2]) + "x" + std::to_string(size[3]) + " samples but its geometry says " +
         std::to_string(n[2]) + "x" + std::to_string(n[3]) + "x" + std::to_string(n[0]) + "x" + std::to_string(n[1]));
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
  this->Modified();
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
LightSlab::Write(const std::string & fileName, bool atomically) const
{
  if (!m_Geometry || !m_Data)
  {
    Fail("the light slab is empty");
  }
  auto data = DataType::New();
  data->Graft(m_Data);
  MetaDataDictionary dictionary;
  EncapsulateMetaData<std::string>(dictionary, GeometryKey, m_Geometry->ToJSONString());
  data->SetMetaDataDictionary(dictionary);
  const auto        slash = fileName.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : fileName.substr(0, slash + 1);
  const std::string temporary = atomically
                                  ? folder + "." + fileName.substr(slash == std::string::npos ? 0 : slash + 1) +
                                      ".tmp" + std::to_string(::getpid()) + ".nrrd"
                                  : fileName;
  try
  {
    auto writer = ImageFileWriter<DataType>::New();
    writer->SetImageIO(NrrdImageIO::New());
    writer->SetFileName(temporary);
    writer->SetInput(data);
    writer->Update();
  }
  catch (const ExceptionObject & e)
  {
    std::remove(temporary.c_str());
    Fail(fileName + ": cannot write the light slab: " + e.GetDescription());
  }
  if (atomically && std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    Fail(fileName + ": cannot write the light slab (" + reason + ")");
  }
}

LightSlab::Pointer
LightSlab::Read(const std::string & fileName)
{
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    Fail(fileName + ": no such light slab file");
  }
  auto io = NrrdImageIO::New();
  if (!io->CanReadFile(fileName.c_str()))
  {
    Fail(fileName + ": not a light slab (a NRRD file written by lfdrr slab)");
  }
  DataType::Pointer data;
  std::string       json;
  try
  {
    io->SetFileName(fileName);
    io->ReadImageInformation();
    if (io->GetNumberOfDimensions() != 4 || io->GetNumberOfComponents() != 1 ||
        io->GetComponentType() != IOComponentEnum::FLOAT)
    {
      Fail(fileName + ": not a light slab (a light slab is a 4-D float image)");
    }
    if (!ExposeMetaData<std::string>(io->GetMetaDataDictionary(), GeometryKey, json))
    {
      Fail(fileName + ": the light slab geometry is missing from the header");
    }
    // The raw data follow the header (ended by a blank line); a shorter file was cut.
    std::ifstream in(fileName, std::ios::binary);
    std::string   head(1 << 16, '\0');
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    const auto end = head.find("\n\n");
    if (end != std::string::npos && head.find("encoding: raw") != std::string::npos &&
        static_cast<unsigned long long>(st.st_size) < end + 2 + io->GetImageSizeInBytes())
    {
      Fail(fileName + ": the light slab file is truncated");
    }
    auto reader = ImageFileReader<DataType>::New();
    reader->SetImageIO(io);
    reader->SetFileName(fileName);
    reader->Update();
    data = reader->GetOutput();
  }
  catch (const ExceptionObject & e)
  {
    const std::string d = e.GetDescription();
    Fail(d.rfind(fileName, 0) == 0 ? d : fileName + ": cannot read the light slab: " + d);
  }
  auto geometry = GeometryType::New();
  geometry->FromJSONString(json, fileName);
  const float * p = data->GetBufferPointer();
  const auto    n = data->GetBufferedRegion().GetNumberOfPixels();
  for (SizeValueType k = 0; k < n; ++k)
  {
    if (!std::isfinite(p[k]))
    {
      Fail(fileName + ": the light slab holds samples that are not finite");
    }
  }
  auto slab = Self::New();
  try
  {
    slab->SetGeometryAndData(geometry, data);
  }
  catch (const ExceptionObject & e)
  {
    Fail(fileName + ": " + e.GetDescription());
  }
  return slab;
}

unsigned long long
LightSlab::AvailableMemory()
{
  std::ifstream      meminfo("/proc/meminfo");
  std::string        key;
  unsigned long long value = 0;
  std::string        unit;
  while (meminfo >> key >> value >> unit)
  {
    if (key == "MemAvailable:")
    {
      return value * 1024ULL;
    }
  }
  return 0;
}

void
LightSlab::Initialize()
{
  Superclass::Initialize();
  m_Geometry = nullptr;
  m_Data = nullptr;
  m_Buffer = nullptr;
}

void
LightSlab::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  itkPrintSelfObjectMacro(Data);
}
} // namespace itk
