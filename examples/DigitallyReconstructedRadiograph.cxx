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
// A DRR the ITK way, in a page: ResampleImageFilter + ExactRayCastInterpolateImageFunction, set up as
// ITK's DigitallyReconstructedRadiograph1 example sets up the built-in RayCastInterpolateImageFunction.
//
//   DigitallyReconstructedRadiograph output.png [input CT] [rx ry rz (degrees)]
//
// Without an input CT (or with "") it uses the built-in phantom. The DRR is a one-slice 3-D image in the CT's space:
// the detector plane lies (SID - SAD) beyond the isocenter, the focal point SAD before it, looking along +y (AP).
#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkEuler3DTransform.h"
#include "itkExtractImageFilter.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkRescaleIntensityImageFilter.h"
#include "itkResampleImageFilter.h"
#include "itkExactRayCastInterpolateImageFunction.h"

#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "Usage: " << argv[0] << " output.png [input CT] [rx ry rz]" << std::endl;
    return EXIT_FAILURE;
  }
  using CTType = itk::Image<float, 3>;
  using ViewType = itk::Image<unsigned char, 2>;
  try
  {
    CTType::Pointer ct;
    if (argc > 2 && argv[2][0] != '\0')
    {
      ct = itk::ReadImage<CTType>(argv[2]);
    }
    else
    {
      auto phantom = itk::AnthropomorphicPhantomImageSource<CTType>::New();
      phantom->SetSize(96);
      phantom->Update();
      ct = phantom->GetOutput();
    }
    const double       sad = 1000.0, sid = 1500.0, pixel = 1.0;
    const unsigned int size = 384;

    // The isocenter at the centre of the CT; the CT turns about it.
    itk::ContinuousIndex<double, 3> middle;
    for (unsigned int d = 0; d < 3; ++d)
    {
      middle[d] = 0.5 * (ct->GetLargestPossibleRegion().GetSize()[d] - 1.0);
    }
    CTType::PointType isocenter;
    ct->TransformContinuousIndexToPhysicalPoint(middle, isocenter);

    auto transform = itk::Euler3DTransform<double>::New();
    transform->SetComputeZYX(true);
    transform->SetCenter(isocenter);
    if (argc > 5)
    {
      const double degree = itk::Math::pi / 180.0;
      transform->SetRotation(std::atof(argv[3]) * degree, std::atof(argv[4]) * degree, std::atof(argv[5]) * degree);
    }

    auto interpolator = itk::ExactRayCastInterpolateImageFunction<CTType, double>::New();
    interpolator->ConvertHUToAttenuationOn(); // mu = 0.02 (1 + HU/1000) per mm
    interpolator->SetTransform(transform);
    CTType::PointType focal = isocenter;
    focal[1] -= sad;
    interpolator->SetFocalPoint(focal);

    auto resample = itk::ResampleImageFilter<CTType, CTType>::New();
    resample->SetInput(ct);
    resample->SetTransform(transform);
    resample->SetInterpolator(interpolator);
    resample->SetDefaultPixelValue(0);
    // The detector: rows of x, columns of z, one plane at y = isocenter + (SID - SAD).
    CTType::SizeType outSize = { { size, 1, size } };
    resample->SetSize(outSize);
    CTType::SpacingType spacing;
    spacing.Fill(pixel);
    resample->SetOutputSpacing(spacing);
    CTType::DirectionType direction; // columns along +x, rows along -z: head at the top of the picture
    direction.Fill(0.0);
    direction[0][0] = 1.0;
    direction[1][1] = 1.0;
    direction[2][2] = -1.0;
    resample->SetOutputDirection(direction);
    CTType::PointType origin = isocenter;
    origin[0] -= 0.5 * (size - 1) * pixel;
    origin[1] += sid - sad;
    origin[2] += 0.5 * (size - 1) * pixel;
    resample->SetOutputOrigin(origin);

    // One slice of the 3-D result as a 2-D picture.
    auto extract = itk::ExtractImageFilter<CTType, itk::Image<float, 2>>::New();
    extract->SetInput(resample->GetOutput());
    CTType::RegionType slice({ { 0, 0, 0 } }, { { size, 0, size } });
    extract->SetExtractionRegion(slice);
    extract->SetDirectionCollapseToSubmatrix();
    auto rescale = itk::RescaleIntensityImageFilter<itk::Image<float, 2>, ViewType>::New();
    rescale->SetInput(extract->GetOutput());
    itk::WriteImage(rescale->GetOutput(), argv[1]);
    std::cout << "DRR written to " << argv[1] << std::endl;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
