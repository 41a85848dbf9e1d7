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
#include "itkLightSlabFileIO.h"
#include "itkAtomicFileWriter.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkMetaDataObject.h"
#include "itkNrrdImageIO.h"

#include <cmath>
#include <fstream>
#include <sys/stat.h>

namespace itk
{
namespace
{
constexpr const char * GeometryKey = "LightSlabGeometry";
} // namespace

void
LightSlabFileIO::Write(const LightSlab & slab, const std::string & fileName)
{
  using DataType = LightSlab::DataType;
  const LightSlab::GeometryType * geometry = slab.GetGeometry();
  const DataType *                slabData = slab.GetData();
  if (!geometry || !slabData)
  {
    lfdrrExceptionMacro("the light slab is empty");
  }
  auto data = DataType::New();
  data->Graft(slabData);
  MetaDataDictionary dictionary;
  EncapsulateMetaData<std::string>(dictionary, GeometryKey, geometry->ToJSONString());
  data->SetMetaDataDictionary(dictionary);
  AtomicFileWriter::Write(fileName, [&](const std::string & temporary) {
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
      lfdrrExceptionMacro(fileName << ": cannot write the light slab: " << OneLineDescription(e.GetDescription()));
    }
  });
}

LightSlab::Pointer
LightSlabFileIO::Read(const std::string & fileName)
{
  using DataType = LightSlab::DataType;
  using GeometryType = LightSlab::GeometryType;
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    lfdrrExceptionMacro(fileName + ": no such light slab file");
  }
  auto io = NrrdImageIO::New();
  if (!io->CanReadFile(fileName.c_str()))
  {
    lfdrrExceptionMacro(fileName + ": not a light slab (a NRRD file written by lfdrr slab)");
  }
  DataType::Pointer     data;
  std::string           json;
  GeometryType::Pointer geometry;
  try
  {
    io->SetFileName(fileName);
    io->ReadImageInformation();
    if (io->GetNumberOfDimensions() != 4 || io->GetNumberOfComponents() != 1 ||
        io->GetComponentType() != IOComponentEnum::FLOAT)
    {
      lfdrrExceptionMacro(fileName + ": not a light slab (a light slab is a 4-D float image)");
    }
    if (!ExposeMetaData<std::string>(io->GetMetaDataDictionary(), GeometryKey, json))
    {
      lfdrrExceptionMacro(fileName + ": the light slab geometry is missing from the header");
    }
    // The geometry and the sizes are checked before any sample is allocated: a header may claim any size.
    geometry = GeometryType::New();
    geometry->FromJSONString(json, fileName);
    const auto & n = geometry->GetSize();
    if (io->GetDimensions(0) != n[2] || io->GetDimensions(1) != n[3] || io->GetDimensions(2) != n[0] ||
        io->GetDimensions(3) != n[1])
    {
      lfdrrExceptionMacro(fileName << ": the light slab data are " << io->GetDimensions(0) << "x"
                                   << io->GetDimensions(1) << "x" << io->GetDimensions(2) << "x" << io->GetDimensions(3)
                                   << " samples but its geometry says " << n[2] << "x" << n[3] << "x" << n[0] << "x"
                                   << n[1]);
    }
    const unsigned long long available = AvailableSystemMemory();
    if (available > 0 && io->GetImageSizeInBytes() > available)
    {
      lfdrrExceptionMacro(fileName << ": the light slab needs " << io->GetImageSizeInBytes() / (1024 * 1024)
                                   << " MiB but only " << available / (1024 * 1024) << " MiB are available");
    }
    // The raw data follow the header (ended by a blank line); a shorter file was cut.
    std::ifstream in(fileName, std::ios::binary);
    std::string   head(1 << 16, '\0');
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    const auto               end = head.find("\n\n");
    const unsigned long long samples = io->GetImageSizeInPixels();
    const bool               raw = head.find("encoding: raw") != std::string::npos;
    const bool               text = head.find("encoding: ascii") != std::string::npos ||
                      head.find("encoding: text") != std::string::npos ||
                      head.find("encoding: txt") != std::string::npos;
    if (end != std::string::npos &&
        ((raw && static_cast<unsigned long long>(st.st_size) < end + 2 + io->GetImageSizeInBytes()) ||
         (text && static_cast<unsigned long long>(st.st_size) < end + 2 + 2 * samples - 1)))
    {
      lfdrrExceptionMacro(fileName + ": the light slab file is truncated");
    }
    auto reader = ImageFileReader<DataType>::New();
    reader->SetImageIO(io);
    reader->SetFileName(fileName);
    reader->Update();
    data = reader->GetOutput();
  }
  catch (const ExceptionObject & e)
  {
    RethrowNamingFile(e, fileName, "cannot read the light slab");
  }
  const float * p = data->GetBufferPointer();
  const auto    n = data->GetBufferedRegion().GetNumberOfPixels();
  for (SizeValueType k = 0; k < n; ++k)
  {
    if (!std::isfinite(p[k]))
    {
      lfdrrExceptionMacro(fileName + ": the light slab holds samples that are not finite");
    }
  }
  auto slab = LightSlab::New();
  try
  {
    slab->SetGeometryAndData(geometry, data);
  }
  catch (const ExceptionObject & e)
  {
    lfdrrExceptionMacro(fileName + ": " + e.GetDescription());
  }
  return slab;
}
} // namespace itk
