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
#ifndef itkAttenuationVolume_h
#define itkAttenuationVolume_h

#include "LightFieldDRRExport.h"
#include "itkLightFieldDRRMemory.h"
#include "itkLightObject.h"
#include "itkObjectFactory.h"

#include <memory>

namespace itk
{
/** \class AttenuationVolume
 * \brief The voxel weights a ray cast sums, and the exact Siddon-Jacobs path integral through them.
 *
 * The volume is a grid of unit cells in continuous-index coordinates g (cell (i, j, k) is [i, i+1) x [j, j+1) x
 * [k, k+1)). Only the box of cells with a non-zero weight is stored: every ray is clipped to it, which skips the
 * air around the patient at no cost per voxel.
 *
 * A ray is walked cell by cell with Jacobs' incremental form of Siddon's algorithm: the parameters of the next
 * crossing of each family of planes grow by constant steps, the smallest one ends the current cell, and the cell
 * index moves by one along that axis. IntegratePacket() walks several rays at once, one per SIMD lane (two
 * interleaved groups of eight with AVX-512, chosen at run time): each lane does, operation for operation, what
 * Integrate() does for its ray, with no fused multiply-add, so a ray's result is the same bits whether it went alone,
 * in a packet, or on a machine without AVX-512. The lanes of a packet are neighbouring rays, which read neighbouring
 * voxels.
 *
 * References: R. L. Siddon, "Fast calculation of the exact radiological path for a three-dimensional CT array",
 * Med. Phys. 12(2), 1985; F. Jacobs, E. Sundermann, B. De Sutter, M. Christiaens, I. Lemahieu, "A fast algorithm
 * to calculate the exact radiological path through a pixel or voxel space", J. Comput. Inf. Technol. 6(1), 1998.
 *
 * Integrate() and IntegratePacket() are const and may run on any number of threads at once.
 * \sa ExactRayCastInterpolateImageFunction
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT AttenuationVolume : public LightObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(AttenuationVolume);
  using Self = AttenuationVolume;
  using Superclass = LightObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkTypeMacro(AttenuationVolume, LightObject);
  itkNewMacro(Self);

  /** Rays per packet. */
  static constexpr unsigned int PacketSize = 16;

  /** Allocates the box of size[0] x size[1] x size[2] cells whose first cell is `low` in the grid, inside a
   * border of one zero cell, all weights 0; they are then written row by row through GetRow(). A size of 0 on any
   * axis makes an empty volume. Throws std::bad_alloc. */
  void
  Allocate(const int low[3], const int size[3]);

  /** The weights of the box's row (y, z), size[0] floats, x increasing; write them before the first Integrate(). */
  float *
  GetRow(int y, int z);

  /** \f$\int w\,da\f$ along the half-line g0 + a dg, a >= 0, in grid coordinates: the sum over cells of the
   * parameter length inside each cell times its weight (multiply by |world direction| for millimetres). */
  double
  Integrate(const double g0[3], const double dg[3]) const;

  /** Integrate() for n rays (g0 and dg hold 3 n values, ray after ray), written to out[0 .. n-1]: PacketSize rays
   * at a time in SIMD lanes where the processor allows, the same bits as Integrate() ray by ray. */
  void
  IntegratePacket(const double * g0, const double * dg, unsigned int n, double * out) const;

  /** Whether IntegratePacket() uses SIMD lanes (on by default where the processor has AVX-512); off walks the rays
   * one by one, for tests. Turning it on where the processor lacks AVX-512 has no effect. */
  void
  SetVectorised(bool on);
  bool
  GetVectorised() const
  {
    return m_Vectorised;
  }

  /** Whether this processor runs the SIMD walk (AVX-512 F and VL). */
  static bool
  ProcessorHasPacketWalk();

  /** The box of stored cells: its first cell in the grid and its size. */
  const int *
  GetLow() const
  {
    return m_Low;
  }
  const int *
  GetSize() const
  {
    return m_Size;
  }

protected:
  AttenuationVolume();
  ~AttenuationVolume() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  int                                               m_Low[3]{ 0, 0, 0 };
  int                                               m_Size[3]{ 0, 0, 0 };
  long long                                         m_Count{ 0 }; // cells stored, padding included
  long long                                         m_Stride[3]{ 0, 0, 0 };
  bool                                              m_Vectorised{ false };
  std::unique_ptr<float[], LargeFloatBufferDeleter> m_Weights;
};
} // namespace itk

#endif
