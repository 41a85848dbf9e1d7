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
#ifndef itkLightSlabLineKernels_h
#define itkLightSlabLineKernels_h

// Private to the library (src/, not installed): the kernels behind LightSlab::EvaluateLine().

#include "itkLightSlab.h"

namespace itk
{
/** \class LightSlabLineKernels
 * \brief The line kernels of LightSlab::EvaluateLine(): portable (cloned per x86-64 level by GCC), AVX2 and
 * AVX-512, and the split of a line into the rays that need the per-ray inside test and those that do not.
 *
 * All ISA-specific code (target attributes, target_clones, <immintrin.h>) lives in
 * itkLightSlabLineKernels.cxx, so that the rest of the library is compiled for the baseline ISA alone. The
 * AVX2 and AVX-512 kernels exist in GCC builds for x86-64 only; clang builds (the fuzz and ThreadSanitizer
 * builds) have the portable kernel alone, and ThreadSanitizer builds have it without clones. Every kernel
 * gives the same bits.
 *
 * Not part of the public API: LightSlab chooses the kernel (LineKernel::Automatic is resolved there) and
 * calls Evaluate().
 *
 * \ingroup LightFieldDRR
 */
class LightSlabLineKernels
{
public:
  using RayLine = LightSlab::RayLine;
  using LineKernel = LightSlab::LineKernel;

  /** What the kernels read of a slab: the samples, the sizes (u, v, s, t) and the strides of u, v, s, t. */
  struct Samples
  {
    const float *     buffer;
    const int *       size;
    const long long * stride;
  };

  /** Whether this build and processor can run a kernel (Automatic and Portable: always). */
  static bool
  IsAvailable(LineKernel kernel);

  /** The count rays of the line, written to out (outside for rays outside the slab), by the given kernel,
   * which must be available (anything but AVX2 and AVX512 runs the portable kernel); returns how many rays
   * were outside. Only the rays first <= i < last are rendered (out[first], ..., out[last - 1]; nothing else of
   * out is written), with the bits they have in the whole line's render. */
  static SizeValueType
  Evaluate(const Samples & slab, const RayLine & line, int count, float * out, float outside, LineKernel kernel,
           int first, int last);
};
} // namespace itk

#endif
