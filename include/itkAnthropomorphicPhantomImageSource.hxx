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
#ifndef itkAnthropomorphicPhantomImageSource_hxx
#define itkAnthropomorphicPhantomImageSource_hxx

#include "itkAnthropomorphicPhantomImageSource.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <cmath>

namespace itk
{
namespace phantom_detail
{
inline double
Sq(double v)
{
  return v * v;
}
inline bool
InEllipsoid(double x, double y, double z, double cx, double cy, double cz, double a, double b, double c)
{
  return Sq((x - cx) / a) + Sq((y - cy) / b) + Sq((z - cz) / c) <= 1.0;
}
} // namespace phantom_detail

template <typename TOutputImage>
double
AnthropomorphicPhantomImageSource<TOutputImage>::ValueAt(double x, double y, double z)
{
  using namespace phantom_detail;
  constexpr double halfLength = 180.0;
  if (std::abs(z) > halfLength)
  {
    return -1000.0;
  }
  const double body = Sq(x / 170.0) + Sq(y / 115.0);
  if (body > 1.0)
  {
    return -1000.0;
  }
  if (Sq(x / 160.0) + Sq(y / 105.0) > 1.0)
  {
    return -100.0; // subcutaneous fat
  }
  // Spine: vertebral bodies 24 mm high with 6 mm discs, a canal and a posterior arch.
  const double spineR = std::hypot(x, y - 55.0);
  if (spineR <= 18.0)
  {
    const double phase = std::fmod(z + 1000.0, 30.0);
    return phase < 24.0 ? 700.0 : 80.0;
  }
  const double canalR = std::hypot(x, y - 85.0);
  if (canalR <= 7.0)
  {
    return 20.0;
  }
  if (canalR <= 13.0 && y > 78.0)
  {
    return 600.0;
  }
  // Sternum.
  if (std::abs(x) <= 15.0 && y >= -103.0 && y <= -91.0 && z <= 110.0 && z >= -90.0)
  {
    return 500.0;
  }
  // Ribs: elliptic bands 8 mm thick, 9 levels, spared in front where cartilage would be.
  const double ringOuter = Sq(x / 150.0) + Sq(y / 98.0);
  const double ringInner = Sq(x / 142.0) + Sq(y / 90.0);
  if (ringOuter <= 1.0 && ringInner >= 1.0 && !(std::abs(x) < 40.0 && y < 0.0))
  {
    for (int k = 0; k < 9; ++k)
    {
      const double zk = -120.0 + 27.0 * k + 0.3 * y; // ribs slope down towards the front
      if (std::abs(z - zk) <= 4.0)
      {
        return 600.0;
      }
    }
  }
  // Aorta (descending, contrast-filled) and heart.
  if (std::hypot(x + 22.0, y - 30.0) <= 11.0 && z <= 120.0)
  {
    return 200.0;
  }
  if (InEllipsoid(x, y, z, 15.0, -25.0, 0.0, 55.0, 48.0, 62.0))
  {
    return 60.0;
  }
  if (InEllipsoid(x, y, z, -72.0, 5.0, 40.0, 52.0, 72.0, 115.0) ||
      InEllipsoid(x, y, z, 78.0, 5.0, 40.0, 55.0, 72.0, 110.0))
  {
    return -800.0;
  }
  return 40.0;
}

template <typename TOutputImage>
void
AnthropomorphicPhantomImageSource<TOutputImage>::GenerateOutputInformation()
{
  OutputImageType *                     output = this->GetOutput();
  typename OutputImageType::SizeType    size;
  typename OutputImageType::SpacingType spacing;
  typename OutputImageType::PointType   origin;
  size.Fill(m_Size);
  spacing.Fill(m_FieldOfView / m_Size);
  origin.Fill(-0.5 * m_FieldOfView + 0.5 * spacing[0]);
  output->SetLargestPossibleRegion(OutputImageRegionType(size));
  output->SetSpacing(spacing);
  output->SetOrigin(origin);
  typename OutputImageType::DirectionType direction;
  direction.SetIdentity();
  output->SetDirection(direction);
}

template <typename TOutputImage>
void
AnthropomorphicPhantomImageSource<TOutputImage>::DynamicThreadedGenerateData(const OutputImageRegionType & region)
{
  OutputImageType *                             output = this->GetOutput();
  ImageRegionIteratorWithIndex<OutputImageType> it(output, region);
  typename OutputImageType::PointType           p;
  for (; !it.IsAtEnd(); ++it)
  {
    output->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(static_cast<PixelType>(ValueAt(p[0], p[1], p[2])));
  }
}

template <typename TOutputImage>
void
AnthropomorphicPhantomImageSource<TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Size: " << m_Size << std::endl;
  os << indent << "FieldOfView: " << m_FieldOfView << std::endl;
}
} // namespace itk

#endif
