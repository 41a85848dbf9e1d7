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
#ifndef itkLightSlabImageFilter_h
#define itkLightSlabImageFilter_h

#include "itkImageToImageFilter.h"
#include "itkLightSlab.h"
#include "itkExactRayCastInterpolateImageFunction.h"

namespace itk {
/** \class LightSlabImageFilter
 * \brief Computes a light slab from a CT: one exact ray per (u, v, s, t) sample of a LightSlabGeometry.
 *
 * The output is the slab's 4-D sample image (size ns x nt x nu x nv, s fastest): sample (a, b, c, d) holds
 * the radiological path of the half-line from focal sample (a, b) through virtual-plane sample (c, d), cast
 * by ExactRayCastInterpolateImageFunction (the CT lies beyond the focal plane, so this is the path
 * to where the ray leaves the CT). GetSlab() pairs it with the geometry.
 *
 * The memory is estimated from the geometry and checked against the memory available before anything is
 * allocated: a slab that does not fit is refused with the figures. Rays are cast in parallel with OpenMP
 * (NumberOfThreads, 0 = all cores), one (u, v, t) row of s samples per task; progress events are sent and
 * AbortGenerateData is honoured. The result does not depend on the thread count.
 *
 * Reference: M. Levoy, P. Hanrahan, "Light field rendering", SIGGRAPH 1996; C. Carstens, N. Muller, "Fast
 * calculation of digitally reconstructed radiographs using light fields".
 *
 * \ingroup LightFieldDRR
 */
template <typename TInputImage>
class ITK_TEMPLATE_EXPORT LightSlabImageFilter : public ImageToImageFilter<TInputImage, Image<float, 4>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LightSlabImageFilter);

  using Self = LightSlabImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, Image<float, 4>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LightSlabImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = Image<float, 4>;
  using GeometryType = LightSlabGeometry;
  using InterpolatorType = ExactRayCastInterpolateImageFunction<InputImageType, double>;

  /** Where the samples go. Required. Its HU settings are used for the ray casts. */
  itkSetConstObjectMacro(SlabGeometry, GeometryType);
  itkGetConstObjectMacro(SlabGeometry, GeometryType);

  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);

  /** The memory the filter may use, in bytes (0: what the system reports as available). */
  itkSetMacro(MemoryLimit, unsigned long long);
  itkGetConstMacro(MemoryLimit, unsigned long long);

  /** The slab (geometry and the output samples) after Update(); its geometry is a copy of SlabGeometry that
   * records the input's CTFingerprint. */
  LightSlab::Pointer
  GetSlab();

  /** "<nx>x<ny>x<nz> fnv1a64:<16 hex digits>": the size, and a 64-bit FNV-1a hash of the voxel values and of
   * the spacing, origin and direction (rounded to 1e-6, so that readers of different formats agree). Equal
   * CTs give equal fingerprints; another CT, even of the same size, a different one. */
  static std::string
  CTFingerprint(const InputImageType * ct);

protected:
  LightSlabImageFilter();
  ~LightSlabImageFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateOutputInformation() override;
  void
  GenerateInputRequestedRegion() override;
  void
  VerifyInputInformation() ITKv5_CONST override
  {}
  void
  GenerateData() override;

private:
  typename GeometryType::ConstPointer m_SlabGeometry;
  int                                 m_NumberOfThreads{ 0 };
  unsigned long long                  m_MemoryLimit{ 0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkLightSlabImageFilter.hxx"
#endif

#endif
