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
// Compiled with -ffp-contract=off (src/CMakeLists.txt): a fused multiply-add in one walk and not in the other
// would make a ray's bits depend on the processor.
#include "itkAttenuationVolume.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#  include <immintrin.h>
#  define LFDRR_PACKET_WALK 1
#endif

namespace itk
{
namespace
{
// A ray where it enters the box: the parameter a there and where it leaves, and per axis the parameter of the
// next plane crossing, its increment and the offset step.
struct RayEntry
{
  double    a;
  double    aOut;
  double    next[3];
  double    step[3];
  long long offset;
  long long offsetStep[3];
};

// Clips the half-line g0 + a dg (box coordinates), a >= 0, to the box [0, size) and sets up the walk in the
// padded buffer (strides `stride`, the box's first cell at offset stride[0] + stride[1] + stride[2]); false if
// the ray misses the box.
bool
Enter(const int size[3], const long long stride[3], const double g0[3], const double dg[3], RayEntry & e)
{
  constexpr double infinity = std::numeric_limits<double>::infinity();
  // Reciprocals once: three divisions per ray instead of twelve.
  double inverse[3];
  double aIn = 0.0;
  double aOut = infinity;
  for (unsigned int r = 0; r < 3; ++r)
  {
    const double hi = static_cast<double>(size[r]);
    if (dg[r] == 0.0)
    {
      inverse[r] = 0.0;
      if (!(g0[r] >= 0.0 && g0[r] < hi))
      {
        return false;
      }
      continue;
    }
    inverse[r] = 1.0 / dg[r];
    double a0 = -g0[r] * inverse[r];
    double a1 = (hi - g0[r]) * inverse[r];
    if (a0 > a1)
    {
      std::swap(a0, a1);
    }
    aIn = std::max(aIn, a0);
    aOut = std::min(aOut, a1);
  }
  if (!(aIn < aOut) || aOut == infinity)
  {
    return false;
  }
  e.a = aIn;
  e.aOut = aOut;
  e.offset = 0;
  for (unsigned int r = 0; r < 3; ++r)
  {
    // The cell at the entry point; clamping settles entry points that rounding put on a neighbour's face.
    const double g = g0[r] + aIn * dg[r];
    const int    index = std::min(std::max(static_cast<int>(std::floor(g)), 0), size[r] - 1);
    if (dg[r] > 0.0)
    {
      e.step[r] = inverse[r];
      e.next[r] = (index + 1 - g0[r]) * inverse[r];
      e.offsetStep[r] = stride[r];
    }
    else if (dg[r] < 0.0)
    {
      e.step[r] = -inverse[r];
      e.next[r] = (index - g0[r]) * inverse[r];
      e.offsetStep[r] = -stride[r];
    }
    else
    {
      e.step[r] = infinity;
      e.next[r] = infinity;
      e.offsetStep[r] = 0;
    }
    e.next[r] = std::max(e.next[r], aIn);
    e.offset += stride[r] * (index + 1);
  }
  return true;
}

// The walk of one ray. Each step: the nearest crossing ends the cell, the cell counts its length times its
// weight, and the walk moves across every plane at that parameter (a zero-length cell between two planes at the
// same parameter would add exactly 0). Rounding may carry a ray one cell past the box before its parameter
// reaches aOut: the padding's zeros take it. The SIMD walk below repeats these steps lane by lane: change both
// or neither. Steps where the dominant axis' crossing is alone the nearest are taken in a tight inner loop;
// they are the same operations as the general step.
double
WalkOne(const float * w, const RayEntry & e)
{
  const double       sx = e.step[0], sy = e.step[1], sz = e.step[2];
  const unsigned int d = sx <= sy ? (sx <= sz ? 0 : 2) : (sy <= sz ? 1 : 2);
  const unsigned int m1 = d == 0 ? 1 : 0;
  const unsigned int m2 = d == 2 ? 1 : 2;
  double             nd = e.next[d], n1 = e.next[m1], n2 = e.next[m2];
  const double       sd = e.step[d], s1 = e.step[m1], s2 = e.step[m2];
  const long long    od = e.offsetStep[d], o1 = e.offsetStep[m1], o2 = e.offsetStep[m2];
  const double       aOut = e.aOut;
  long long          offset = e.offset;
  double             a = e.a;
  double             sum = 0.0;
  for (;;)
  {
    const double limit = std::min(std::min(n1, n2), aOut);
    while (nd < limit)
    {
      const double term = (nd - a) * static_cast<double>(w[offset]);
      sum = sum + term;
      a = nd;
      nd += sd;
      offset += od;
    }
    const double nearest = std::min(std::min(nd, n1), n2);
    const double end = nearest < aOut ? nearest : aOut;
    const double term = (end - a) * static_cast<double>(w[offset]);
    sum = sum + term;
    if (!(nearest < aOut))
    {
      return sum;
    }
    a = end;
    const bool cd = nd == nearest, c1 = n1 == nearest, c2 = n2 == nearest;
    if (cd)
    {
      nd += sd;
      offset += od;
    }
    if (c1)
    {
      n1 += s1;
      offset += o1;
    }
    if (c2)
    {
      n2 += s2;
      offset += o2;
    }
  }
}

#ifdef LFDRR_PACKET_WALK
// WalkOne() for up to 16 rays: two groups of 8, one ray per lane of AVX-512 registers, interleaved so that one
// group's dependent steps overlap the other's (offsets in 32 bits: buffers under 2^31 cells). A lane without a
// ray reads the padding's first cell and never moves.
constexpr unsigned int Groups = 2;

__attribute__((target("avx512f,avx512vl"))) void
WalkPacket(const float * w, const RayEntry * rays, const bool * inside, unsigned int n, double * out)
{
  __m512d a[Groups], aOut[Groups], next[Groups][3], step[Groups][3], sum[Groups];
  __m256i offset[Groups], offsetStep[Groups][3];
  for (unsigned int g = 0; g < Groups; ++g)
  {
    alignas(64) double a0[8], a1[8], n0[3][8], s0[3][8];
    alignas(32) int    o0[8], os0[3][8];
    for (unsigned int i = 0; i < 8; ++i)
    {
      const unsigned int k = 8 * g + i;
      const bool         in = k < n && inside[k];
      const RayEntry &   e = rays[in ? k : 0];
      a0[i] = in ? e.a : 0.0;
      a1[i] = in ? e.aOut : 0.0;
      o0[i] = in ? static_cast<int>(e.offset) : 0;
      for (unsigned int r = 0; r < 3; ++r)
      {
        n0[r][i] = in ? e.next[r] : 1.0;
        s0[r][i] = in ? e.step[r] : 0.0;
        os0[r][i] = in ? static_cast<int>(e.offsetStep[r]) : 0;
      }
    }
    a[g] = _mm512_load_pd(a0);
    aOut[g] = _mm512_load_pd(a1);
    offset[g] = _mm256_load_si256(reinterpret_cast<const __m256i *>(o0));
    for (unsigned int r = 0; r < 3; ++r)
    {
      next[g][r] = _mm512_load_pd(n0[r]);
      step[g][r] = _mm512_load_pd(s0[r]);
      offsetStep[g][r] = _mm256_load_si256(reinterpret_cast<const __m256i *>(os0[r]));
    }
    sum[g] = _mm512_setzero_pd();
  }
  for (;;)
  {
    __mmask8 any = 0;
    for (unsigned int g = 0; g < Groups; ++g)
    {
      // _mm512_min_pd(x, y) is x < y ? x : y, as in WalkOne().
      const __m512d nearest = _mm512_min_pd(_mm512_min_pd(next[g][0], next[g][1]), next[g][2]);
      const __m512d end = _mm512_min_pd(nearest, aOut[g]);
      // Eight scalar loads: faster than a gather on the processors measured (docs/BENCHMARKS.md).
      alignas(32) int o[8];
      _mm256_store_si256(reinterpret_cast<__m256i *>(o), offset[g]);
      const __m256  weight = _mm256_setr_ps(w[o[0]], w[o[1]], w[o[2]], w[o[3]], w[o[4]], w[o[5]], w[o[6]], w[o[7]]);
      const __m512d term = _mm512_mul_pd(_mm512_sub_pd(end, a[g]), _mm512_cvtps_pd(weight));
      sum[g] = _mm512_add_pd(sum[g], term);
      const __mmask8 go = _mm512_cmp_pd_mask(nearest, aOut[g], _CMP_LT_OQ);
      a[g] = end;
      any |= go;
      for (unsigned int r = 0; r < 3; ++r)
      {
        const __mmask8 crossing = _mm512_mask_cmp_pd_mask(go, next[g][r], nearest, _CMP_EQ_OQ);
        next[g][r] = _mm512_mask_add_pd(next[g][r], crossing, next[g][r], step[g][r]);
        offset[g] = _mm256_mask_add_epi32(offset[g], crossing, offset[g], offsetStep[g][r]);
      }
    }
    if (!any)
    {
      break;
    }
  }
  for (unsigned int g = 0; g < Groups; ++g)
  {
    alignas(64) double sums[8];
    _mm512_store_pd(sums, sum[g]);
    for (unsigned int i = 0; i < 8 && 8 * g + i < n; ++i)
    {
      out[8 * g + i] = inside[8 * g + i] ? sums[i] : 0.0;
    }
  }
}
#endif
} // namespace

AttenuationVolume::AttenuationVolume()
  : m_Vectorised(ProcessorHasPacketWalk())
{}

bool
AttenuationVolume::ProcessorHasPacketWalk()
{
#ifdef LFDRR_PACKET_WALK
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
  return has;
#else
  return false;
#endif
}

void
AttenuationVolume::SetVectorised(bool on)
{
  m_Vectorised = on && ProcessorHasPacketWalk();
}

void
AttenuationVolume::Allocate(const int low[3], const int size[3])
{
  m_Weights.reset();
  long long cells = 1;
  long long padded = 1;
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_Low[d] = low[d];
    m_Size[d] = std::max(size[d], 0);
    cells *= m_Size[d];
  }
  m_Count = 0;
  if (cells == 0)
  {
    return;
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_Stride[d] = padded;
    padded *= m_Size[d] + 2;
  }
  m_Count = padded;
  m_Weights.reset(AllocateLargeFloatBuffer(static_cast<std::size_t>(padded)));
  std::fill(m_Weights.get(), m_Weights.get() + padded, 0.0f);
}

float *
AttenuationVolume::GetRow(int y, int z)
{
  return m_Weights.get() + m_Stride[0] + m_Stride[1] * (y + 1) + m_Stride[2] * (z + 1);
}

double
AttenuationVolume::Integrate(const double g0[3], const double dg[3]) const
{
  double out = 0.0;
  this->IntegratePacket(g0, dg, 1, &out);
  return out;
}

void
AttenuationVolume::IntegratePacket(const double * g0, const double * dg, unsigned int n, double * out) const
{
  if (m_Count == 0)
  {
    std::fill(out, out + n, 0.0);
    return;
  }
  const float * w = m_Weights.get();
#ifdef LFDRR_PACKET_WALK
  const bool packets = m_Vectorised && n > 1 && m_Count < (1LL << 31);
#endif
  for (unsigned int first = 0; first < n; first += PacketSize)
  {
    const unsigned int count = std::min(PacketSize, n - first);
    RayEntry           rays[PacketSize];
    bool               inside[PacketSize];
    for (unsigned int i = 0; i < count; ++i)
    {
      const double * o = g0 + 3 * (first + i);
      const double   local[3] = { o[0] - m_Low[0], o[1] - m_Low[1], o[2] - m_Low[2] };
      inside[i] = Enter(m_Size, m_Stride, local, dg + 3 * (first + i), rays[i]);
    }
#ifdef LFDRR_PACKET_WALK
    if (packets)
    {
      WalkPacket(w, rays, inside, count, out + first);
      continue;
    }
#endif
    for (unsigned int i = 0; i < count; ++i)
    {
      out[first + i] = inside[i] ? WalkOne(w, rays[i]) : 0.0;
    }
  }
}

void
AttenuationVolume::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Low: [" << m_Low[0] << ", " << m_Low[1] << ", " << m_Low[2] << "]" << std::endl;
  os << indent << "Size: [" << m_Size[0] << ", " << m_Size[1] << ", " << m_Size[2] << "]" << std::endl;
  os << indent << "Vectorised: " << (m_Vectorised ? "On" : "Off") << std::endl;
}
} // namespace itk
