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
#include "itkRadiographReader.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRTImageFile.h"

#include <itksys/SystemTools.hxx>

#include <algorithm>
#include <cmath>
#include <sys/stat.h>

namespace itk
{
RadiographReader::ImageType::Pointer
RadiographReader::Read(const std::string & path)
{
  return ReadImage2D(path, "radiograph");
}

RadiographReader::MaskImageType::Pointer
RadiographReader::ReadMask(const std::string & path)
{
  const auto values = ReadImage2D(path, "mask");
  auto       mask = MaskImageType::New();
  mask->CopyInformation(values);
  mask->SetRegions(values->GetBufferedRegion());
  mask->Allocate();
  const float * v = values->GetBufferPointer();
  const auto    n = values->GetBufferedRegion().GetNumberOfPixels();
  std::transform(v, v + n, mask->GetBufferPointer(), [](float x) { return static_cast<unsigned char>(x != 0.0f); });
  if (std::none_of(v, v + n, [](float x) { return x != 0.0f; }))
  {
    lfdrrExceptionMacro(path << ": the mask is empty (no non-zero pixel): it would leave no pixel of the radiograph");
  }
  return mask;
}

RadiographReader::ImageType::Pointer
RadiographReader::ReadImage2D(const std::string & path, const std::string & what)
{
  if (itksys::SystemTools::FileIsDirectory(path))
  {
    lfdrrExceptionMacro(path << ": no such " << what << " file");
  }
  ImageFileChecks::CheckReadableFile(path, what + " file");
  try
  {
    if (RTImageFile::IsDICOM(path))
    {
      return RTImageFile::ReadPixels(path); // checked before GDCM could assert, read without it
    }
    const auto io = ImageFileChecks::CreateReadImageIO(path);
    const bool flat3D = io->GetNumberOfDimensions() == 3 && io->GetDimensions(2) == 1;
    if (io->GetNumberOfDimensions() != 2 && !flat3D)
    {
      lfdrrExceptionMacro(path << ": a " << what << " must be 2-D, this image is " << io->GetNumberOfDimensions()
                               << "-D");
    }
    if (io->GetNumberOfComponents() != 1)
    {
      lfdrrExceptionMacro(path << ": unsupported pixel type (" << io->GetNumberOfComponents()
                               << " components per pixel); a grey-level " << what << " is needed");
    }
    ImageFileChecks::CheckMetaImageComplete(path, io);
    auto          image = ReadImage<ImageType>(path);
    const float * p = image->GetBufferPointer();
    const auto    n = image->GetBufferedRegion().GetNumberOfPixels();
    if (std::any_of(p, p + n, [](float v) { return !std::isfinite(v); }))
    {
      lfdrrExceptionMacro(path << ": the " << what << " holds NaN or infinite pixels");
    }
    return image;
  }
  catch (const ExceptionObject & e)
  {
    RethrowNamingFile(e, path, "cannot read the " + what);
  }
}

namespace
{
// A FIFO, device or socket is refused before RTImageFile::IsDICOM opens it (a FIFO with no writer would block the
// open); a missing file or a folder is left to the readers' own messages.
void
RefuseSpecialFile(const std::string & path, const std::string & what)
{
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
  {
    ImageFileChecks::CheckRegularFile(path, what);
  }
}
} // namespace

RadiographReader::View
RadiographReader::ReadView(const std::string & path, const ProjectionGeometry * given,
                           const ProjectionGeometry::PointType * isocenter)
{
  View view;
  RefuseSpecialFile(path, "radiograph file");
  if (RTImageFile::IsDICOM(path))
  {
    view = RTImageFile::ReadRadiograph(path, given, isocenter);
  }
  else
  {
    if (!given)
    {
      lfdrrExceptionMacro(path << ": not a DICOM RT Image, so it needs its projection geometry (a geometry file)");
    }
    view.image = Read(path);
    view.geometry = given;
  }
  CheckForGeometry(view.image, *view.geometry, path);
  return view;
}

void
RadiographReader::CheckForGeometry(const ImageType * radiograph, const ProjectionGeometry & geometry,
                                   const std::string & name)
{
  const auto & detector = geometry.GetDetectorSize();
  const auto & size = radiograph->GetLargestPossibleRegion().GetSize();
  if (size[0] != detector[0] || size[1] != detector[1])
  {
    lfdrrExceptionMacro(name << ": the radiograph is " << size[0] << "x" << size[1]
                             << " pixels but the geometry's detector is " << detector[0] << "x" << detector[1]);
  }
}
ProjectionGeometry::Pointer
RadiographReader::ReadGeometry(const std::string & path)
{
  RefuseSpecialFile(path, "geometry file");
  return RTImageFile::IsDICOM(path) ? RTImageFile::ReadGeometry(path) : ProjectionGeometry::Read(path);
}
} // namespace itk
