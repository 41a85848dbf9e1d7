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
#ifndef itkLightSlab_h
#define itkLightSlab_h

#include "LightFieldDRRExport.h"
#include "itkDataObject.h"
#include "itkImage.h"
#include "itkLightSlabGeometry.h"

#include <algorithm>

namespace itk {
/** \class LightSlab
 * \brief A light slab: the radiological paths of the rays through a grid of (u, v, s, t) samples, and its
 * LightSlabGeometry.
 *
 * Evaluate() is the quadrilinear interpolation of the 16 samples around a continuous index (the paper's
 * DRR rendering step), shared by LightFieldImageFilter and LightFieldInterpolateImageFunction. A ray whose
 * index falls outside the sampled slab is reported (inside = false) and never read out of bounds.
 *
 * File format (Write(), Read()): a NRRD file (ITK's NrrdImageIO) holding the float samples as a 4-D image of
 * size ns x nt x nu x nv (s fastest) and, in the header field `LightSlabGeometry`, the geometry as one line of
 * JSON (LightSlabGeometry::ToJSONString()). Writing is atomic (a temporary file, then a rename). Reading
 * refuses a file without the field, a geometry that does not validate, sizes that disagree with the image, a
 * file shorter than its data, and non-finite samples.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT LightSlab : public DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LightSlab);

  using Self = LightSlab;
  using Superclass = DataObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LightSlab, DataObject);

  using DataType = Image<float, 4>;
  using GeometryType = LightSlabGeometry;
  using PointType = GeometryType::PointType;
  using ContinuousIndexType = GeometryType::ContinuousIndexType;

  /** Sets the geometry and the samples; throws unless the image's size is ns x nt x nu x nv. */
  void
  SetGeometryAndData(const GeometryType * geometry, DataType * data);
  itkGetConstObjectMacro(Geometry, GeometryType);
  itkGetConstObjectMacro(Data, DataType);

  /** Quadrilinear interpolation at a continuous sample index (u, v, s, t); 0 and inside = false outside.
   * Inline: it is the inner step of every light-field DRR pixel. */
  double
  Evaluate(const ContinuousIndexType & c, bool & inside) const
  {
    constexpr double tolerance = 1e-9;
    int              base[4];
    double           f[4];
    for (int k = 0; k < 4; ++k)
    {
      const double upper = m_Size[k] - 1.0;
      if (!(c[k] >= -tolerance && c[k] <= upper + tolerance))
      {
        inside = false;
        return 0.0;
      }
      const double x = std::min(std::max(c[k], 0.0), upper);
      base[k] = std::min(static_cast<int>(x), m_Size[k] - 2);
      f[k] = x - base[k];
    }
    inside = true;
    // Bilinear in (s, t) on the four (u, v) corners, then bilinear in (u, v).
    const float *   p = m_Buffer + base[2] + m_Stride[3] * base[3] + m_Stride[0] * base[0] + m_Stride[1] * base[1];
    const long long ns = m_Stride[3];
    auto            st = [&](const float * q) {
      return (1.0 - f[3]) * ((1.0 - f[2]) * q[0] + f[2] * q[1]) + f[3] * ((1.0 - f[2]) * q[ns] + f[2] * q[ns + 1]);
    };
    const double v00 = st(p);
    const double v10 = st(p + m_Stride[0]);
    const double v01 = st(p + m_Stride[1]);
    const double v11 = st(p + m_Stride[0] + m_Stride[1]);
    return (1.0 - f[1]) * ((1.0 - f[0]) * v00 + f[0] * v10) + f[1] * ((1.0 - f[0]) * v01 + f[0] * v11);
  }

  /** The interpolated path integral of the line through p0 and p1 (world points). */
  double
  EvaluateRay(const PointType & p0, const PointType & p1, bool & inside) const;

  /** Writes the slab; atomically (a temporary beside it, then a rename) unless told otherwise. */
  void
  Write(const std::string & fileName, bool atomically = true) const;
  static Pointer
  Read(const std::string & fileName);

  /** Bytes of memory the system can give now (MemAvailable), or 0 if unknown. */
  static unsigned long long
  AvailableMemory();

  void
  Initialize() override;

protected:
  LightSlab() = default;
  ~LightSlab() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  GeometryType::ConstPointer m_Geometry;
  DataType::Pointer          m_Data;
  // Cached from the geometry and the data for Evaluate(): sizes (u, v, s, t) and strides of u, v, s, t.
  int           m_Size[4]{ 0, 0, 0, 0 };
  long long     m_Stride[4]{ 0, 0, 0, 0 };
  const float * m_Buffer{ nullptr };
};
} // namespace itk

#endif
