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
#ifndef itkAnthropomorphicPhantomImageSource_h
#define itkAnthropomorphicPhantomImageSource_h

#include "itkImageSource.h"

namespace itk
{
/** \class AnthropomorphicPhantomImageSource
 * \brief A voxelised chest phantom in Hounsfield units, for demos and tests that need no patient data.
 *
 * The phantom fills a cube of side FieldOfView (mm, default 400) centred on the world origin, sampled with
 * Size voxels per side, identity direction, LPS axes (x: patient's left, y: posterior, z: head). It holds
 * air (-1000 HU), an elliptic body of soft tissue (40 HU) inside a fat layer (-100 HU), two lungs (-800 HU), a
 * heart (60 HU) with a contrast-filled aorta (200 HU), a spine of vertebral bodies (700 HU) separated by discs
 * (80 HU) around a spinal canal (20 HU), nine pairs of ribs (600 HU) and a sternum (500 HU). Each voxel takes
 * the value at its centre, so the volume is exactly reproducible.
 *
 * \ingroup LightFieldDRR
 */
template <typename TOutputImage>
class ITK_TEMPLATE_EXPORT AnthropomorphicPhantomImageSource : public ImageSource<TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(AnthropomorphicPhantomImageSource);

  using Self = AnthropomorphicPhantomImageSource;
  using Superclass = ImageSource<TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(AnthropomorphicPhantomImageSource, ImageSource);

  using OutputImageType = TOutputImage;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using PixelType = typename OutputImageType::PixelType;
  static_assert(TOutputImage::ImageDimension == 3, "the phantom is 3-D");

  /** Voxels per side (default 128). */
  itkSetClampMacro(Size, unsigned int, 8, 2048);
  itkGetConstMacro(Size, unsigned int);

  /** Side of the cube in mm (default 400). */
  itkSetClampMacro(FieldOfView, double, 1.0, 10000.0);
  itkGetConstMacro(FieldOfView, double);

  /** The HU value at a world point (mm). */
  static double
  ValueAt(double x, double y, double z);

protected:
  AnthropomorphicPhantomImageSource() = default;
  ~AnthropomorphicPhantomImageSource() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateOutputInformation() override;
  void
  DynamicThreadedGenerateData(const OutputImageRegionType & region) override;

private:
  unsigned int m_Size{ 128 };
  double       m_FieldOfView{ 400.0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkAnthropomorphicPhantomImageSource.hxx"
#endif

#endif
