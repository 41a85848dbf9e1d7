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

#include "itkProcessObject.h"
#include "itkLightSlab.h"
#include "itkExactRayCastInterpolateImageFunction.h"

namespace itk
{
/** \class LightSlabImageFilter
 * \brief Computes a light slab from a CT: one exact ray per (u, v, s, t) sample of a LightSlabGeometry.
 *
 * The output is a LightSlab data object: its 4-D sample image (size ns x nt x nu x nv, s fastest), where
 * sample (a, b, c, d) holds the radiological path of the half-line from focal sample (a, b) through
 * virtual-plane sample (c, d), cast by ExactRayCastInterpolateImageFunction (the CT lies beyond the focal plane,
 * so this is the path to where the ray leaves the CT), and its geometry.
 *
 * The memory is estimated from the geometry and checked against the memory available before anything is
 * allocated: a slab that does not fit is refused with the figures. Rays are cast in parallel with OpenMP
 * (NumberOfThreads, 0 = all processors), one (u, v, t) row of s samples per task; progress events are sent and
 * AbortGenerateData is honoured. The result does not depend on the thread count.
 *
 * Reference: M. Levoy, P. Hanrahan, "Light field rendering", SIGGRAPH 1996; C. Carstens, N. Muller, "Fast
 * calculation of digitally reconstructed radiographs using light fields".
 *
 * \ingroup LightFieldDRR
 */
template <typename TInputImage>
class ITK_TEMPLATE_EXPORT LightSlabImageFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LightSlabImageFilter);

  using Self = LightSlabImageFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LightSlabImageFilter, ProcessObject);

  using InputImageType = TInputImage;
  using DataType = LightSlab::DataType;
  using GeometryType = LightSlabGeometry;
  using InterpolatorType = ExactRayCastInterpolateImageFunction<InputImageType, double>;

  /** The CT (pipeline input 0). */
  void
  SetInput(const InputImageType * ct);
  const InputImageType *
  GetInput() const;

  /** The slab (pipeline output 0): the samples and a copy of SlabGeometry that records the input's
   * CTFingerprint. Connect it to LightFieldImageFilter::SetInput() for a pipeline CT -> slab -> DRR. */
  LightSlab *
  GetOutput();
  const LightSlab *
  GetOutput() const;
  /** The slab of the last Update(), detached from the pipeline (sharing the output's samples): what several
   * registrations on several threads may share, as ITK's pipeline updates are not thread-safe. */
  LightSlab::Pointer
  GetSlab() const;

  /** Where the samples go. Required. Its HU settings are used for the ray casts. */
  itkSetConstObjectMacro(SlabGeometry, GeometryType);
  itkGetConstObjectMacro(SlabGeometry, GeometryType);

  /** The part of the CT the rays integrate (CTRegion: HU window, box; ExactRayCastInterpolateImageFunction::
   * SetCTRegion), recorded in the slab's geometry and CT fingerprint. Default: the whole CT. Throws for a bad
   * window or box (CTRegion::Verify); a box outside the CT is refused at Update(), before anything is allocated. */
  void
  SetCTRegion(const CTRegion & region)
  {
    region.Verify();
    if (region != m_CTRegion)
    {
      m_CTRegion = region;
      this->Modified();
    }
  }
  const CTRegion &
  GetCTRegion() const
  {
    return m_CTRegion;
  }

  /** Threads; 0 means all processors. */
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);

  /** The memory the filter may use, in bytes (0: what the system reports as available). */
  itkSetMacro(MemoryLimit, unsigned long long);
  itkGetConstMacro(MemoryLimit, unsigned long long);

  /** "<nx>x<ny>x<nz> fnv1a64:<16 hex digits>" (LightSlabGeometry::ComputeCTFingerprint): equal CTs give equal
   * fingerprints; another CT, even of the same size, a different one. */
  static std::string
  CTFingerprint(const InputImageType * ct);

  /** Includes the slab geometry's modification time. */
  ModifiedTimeType
  GetMTime() const override;

protected:
  LightSlabImageFilter();
  ~LightSlabImageFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  using Superclass::MakeOutput;
  DataObjectPointer
  MakeOutput(DataObjectPointerArraySizeType index) override;
  void
  GenerateOutputInformation() override;
  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;

private:
  typename GeometryType::ConstPointer m_SlabGeometry;
  int                                 m_NumberOfThreads{ 0 };
  unsigned long long                  m_MemoryLimit{ 0 };
  CTRegion                            m_CTRegion;
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkLightSlabImageFilter.hxx"
#endif

#endif
