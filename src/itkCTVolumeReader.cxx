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
#include "itkCTVolumeReader.h"
#include "itkDICOMFileCheck.h"
#include "itkGDCMImageIO.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkImageSeriesReader.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRTImageFile.h"

#include <itksys/SystemTools.hxx>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace itk
{
namespace
{
// Slice k of `image` replaced by the values of the MONOCHROME1 file `path` as the module reads them (the Modality
// LUT of the stored values, not inverted: RTImageFile::ReadPixels()), where ITK's GDCMImageIO inverted them.
void
ReplaceSlice(CTVolumeReader::ImageType * image, std::size_t k, const std::string & path,
             const DICOMFileCheck::Info & info)
{
  const auto   slice = RTImageFile::ReadPixels(path, info);
  const auto & size = image->GetBufferedRegion().GetSize();
  const auto   n = slice->GetBufferedRegion().GetNumberOfPixels();
  if (k >= size[2] || n != size[0] * size[1])
  {
    lfdrrExceptionMacro(path << ": the slice is " << info.columns << "x" << info.rows << " pixels but the CT's slices "
                             << size[0] << "x" << size[1]);
  }
  std::memcpy(image->GetBufferPointer() + k * n, slice->GetBufferPointer(), n * sizeof(float));
}
} // namespace

CTVolumeReader::ImageType::Pointer
CTVolumeReader::Read(const std::string & path)
{
  if (!itksys::SystemTools::PathExists(path))
  {
    lfdrrExceptionMacro(path << ": no such file or folder");
  }
  ImageType::Pointer image;
  try
  {
    if (itksys::SystemTools::FileIsDirectory(path))
    {
      // Every file is checked before GDCM's scanner parses it (a cut slice made GDCM assert and end the process).
      const auto series = DICOMFileCheck::FirstSeries(path);
      if (series.empty())
      {
        lfdrrExceptionMacro(path << ": no DICOM series in this folder");
      }
      std::vector<std::string> files;
      for (const auto & file : series)
      {
        if (!file.second.hasPixelData)
        {
          lfdrrExceptionMacro(file.first << ": Pixel Data (7fe0,0010) is missing: the DICOM file holds no image");
        }
        files.push_back(file.first);
      }
      DICOMFileCheck::QuietGDCM quiet;
      auto                      reader = ImageSeriesReader<ImageType>::New();
      reader->SetImageIO(GDCMImageIO::New());
      reader->SetFileNames(files);
      reader->Update();
      image = reader->GetOutput();
      for (std::size_t k = 0; k < files.size(); ++k)
      {
        const auto & info = series[k].second;
        if (info.photometric == "MONOCHROME1")
        {
          ReplaceSlice(image, k, files[k], info);
        }
      }
    }
    else
    {
      ImageFileChecks::CheckReadableFile(path, "file or folder");
      DICOMFileCheck::Info      dicom;
      const bool                isDICOM = RTImageFile::IsDICOM(path);
      DICOMFileCheck::QuietGDCM quiet;
      if (isDICOM)
      {
        dicom = DICOMFileCheck::Check(path); // before GDCM parses it
      }
      const auto io = ImageFileChecks::CreateReadImageIO(path);
      if (io->GetNumberOfDimensions() != 3)
      {
        lfdrrExceptionMacro(path << ": a 3-D CT is needed, this image is " << io->GetNumberOfDimensions() << "-D");
      }
      if (io->GetNumberOfComponents() != 1)
      {
        lfdrrExceptionMacro(path << ": unsupported pixel type (" << io->GetNumberOfComponents()
                                 << " components per voxel); a scalar CT is needed");
      }
      for (unsigned int d = 0; d < 3; ++d)
      {
        if (!(io->GetSpacing(d) > 0.0) || !std::isfinite(io->GetSpacing(d)))
        {
          lfdrrExceptionMacro(path << ": the voxel spacing must be positive and finite");
        }
      }
      ImageFileChecks::CheckMetaImageComplete(path, io);
      auto reader = ImageFileReader<ImageType>::New();
      reader->SetImageIO(io);
      reader->SetFileName(path);
      reader->Update();
      image = reader->GetOutput();
      if (isDICOM && dicom.photometric == "MONOCHROME1")
      {
        ReplaceSlice(image, 0, path, dicom);
      }
    }
  }
  catch (const ExceptionObject & e)
  {
    RethrowNamingFile(e, path, "cannot read the CT");
  }
  Check(image, path);
  return image;
}

void
CTVolumeReader::Check(const ImageType * image, const std::string & name)
{
  const auto & size = image->GetLargestPossibleRegion().GetSize();
  if (size[0] == 0 || size[1] == 0 || size[2] == 0)
  {
    lfdrrExceptionMacro(name << ": the CT holds no voxels");
  }
  CheckGrid(image->GetSpacing(), image->GetOrigin(), name);
  CheckDirection(image->GetDirection(), name);
  const float * p = image->GetBufferPointer();
  const auto    n = image->GetBufferedRegion().GetNumberOfPixels();
  const auto    bad = std::count_if(p, p + n, [](float v) { return !std::isfinite(v); });
  if (bad > 0)
  {
    lfdrrExceptionMacro(name << ": " << bad << " voxels are NaN or infinite");
  }
}

void
CTVolumeReader::CheckGrid(const ImageType::SpacingType & spacing, const ImageType::PointType & origin,
                          const std::string & name)
{
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (!(spacing[d] > 0.0) || !std::isfinite(spacing[d]))
    {
      lfdrrExceptionMacro(name << ": the voxel spacing must be positive and finite");
    }
    if (!std::isfinite(origin[d]))
    {
      lfdrrExceptionMacro(name << ": the origin must be finite");
    }
  }
}

void
CTVolumeReader::CheckDirection(const ImageType::DirectionType & dir, const std::string & name)
{
  for (unsigned int a = 0; a < 3; ++a)
  {
    for (unsigned int b = 0; b < 3; ++b)
    {
      double dot = 0.0;
      for (unsigned int r = 0; r < 3; ++r)
      {
        dot += dir[r][a] * dir[r][b];
      }
      if (!(std::abs(dot - (a == b ? 1.0 : 0.0)) < 1e-4))
      {
        lfdrrExceptionMacro(name << ": the direction matrix is not orthonormal");
      }
    }
  }
}

CTVolumeReader::PointType
CTVolumeReader::Center(const ImageBase<3> * image)
{
  ContinuousIndex<double, 3> middle;
  const auto &               region = image->GetLargestPossibleRegion();
  for (unsigned int d = 0; d < 3; ++d)
  {
    middle[d] = region.GetIndex()[d] + 0.5 * (static_cast<double>(region.GetSize()[d]) - 1.0);
  }
  PointType centre;
  image->TransformContinuousIndexToPhysicalPoint(middle, centre);
  return centre;
}
} // namespace itk
