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
// The kernels of LightSlab::EvaluateLine(), apart from the slab's data and interpolation: the only unit of the
// library compiled with target attributes, target clones and <immintrin.h>.
#include "itkLightSlabLineKernels.h"
#include "itkTargetClones.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#if defined(__x86_64__)
#  include <immintrin.h>
#endif

namespace itk
{
namespace
{
constexpr int          LineBlock = 64;
constexpr double       Magic = 6755399441055744.0;
constexpr std::int64_t MagicBits = 0x4338000000000000LL;
constexpr float        MagicFloat = 12582912.0f; // 1.5 * 2^23, for |x| < 2^22

// The rays begin <= i < end of a line, rendered into out[i], and what the kernels need of the slab.
struct LineTask
{
  const LightSlab::RayLine & line;
  int                        begin, end;
  float *                    out;
  float                      outside;
  const float *              buffer;
  const int *                size;
  const long long *          stride;
};

// Sample offsets and weights of the rays first, ..., first + m - 1 (m <= LineBlock). Checked: rays outside
// the slab get offset 0 and inside = 0; unchecked (rays known to be inside): only the clamping, which keeps
// every read in bounds whatever the rays. Inlined into each kernel, where it vectorises for its ISA.
template <bool Checked, bool Rows = false, typename TOffset>
inline __attribute__((always_inline)) void
LineSamples(const LineTask & task, int first, int m, TOffset * index, float (*f)[LineBlock], int * inside,
            int * rows = nullptr)
{
  constexpr double           tolerance = 1e-9;
  const LightSlab::RayLine & line = task.line;
  const int *                size = task.size;
  const double               upper[4] = { size[0] - 1.0, size[1] - 1.0, size[2] - 1.0, size[3] - 1.0 };
  const double               top[4] = { size[0] - 2.0, size[1] - 2.0, size[2] - 2.0, size[3] - 2.0 };
  // The last offset whose 16 samples lie in the slab.
  const double lastOffset =
    static_cast<double>(task.stride[1] * size[1] - 2 - task.stride[0] - task.stride[1] - task.stride[3]);
  const double step[4] = {
    static_cast<double>(task.stride[0]), static_cast<double>(task.stride[1]), 1.0, static_cast<double>(task.stride[3])
  };
#pragma omp simd
  for (int l = 0; l < m; ++l)
  {
    const double i = first + l;
    const double r = 1.0 / (line.z0 + line.dz * i);
    const double x = (line.x0 + line.dx * i) * r;
    const double y = (line.y0 + line.dy * i) * r;
    const double c[4] = { line.offset[0] + line.scale[0] * x,
                          line.offset[1] + line.scale[1] * y,
                          line.offset[2] + line.scale[2] * x,
                          line.offset[3] + line.scale[3] * y };
    int          in = 1;
    if (Checked)
    {
      for (int k = 0; k < 4; ++k)
      {
        in &= (c[k] >= -tolerance) & (c[k] <= upper[k] + tolerance);
      }
    }
    // floor() and the conversion to an integer by the magic number 1.5 * 2^52, whose sum with x holds the
    // rounded x in its low mantissa bits: no conversion instructions, the slow part of this loop otherwise.
    // Rounding x - 1/2 gives floor(x), or x - 1 for an integer x (then the weight is 1): both interpolate.
    double cell[4];
    for (int k = 0; k < 4; ++k)
    {
      const double xk = Checked && !in ? 0.0 : c[k];
      double       b = (xk - 0.5 + Magic) - Magic;
      if (Checked) // keeps every read in bounds, whatever the ray
      {
        b = b < 0.0 ? 0.0 : b;
        b = b > top[k] ? top[k] : b;
      }
      f[k][l] = static_cast<float>(xk - b);
      cell[k] = b;
    }
    const double row = cell[3] * step[3] + cell[1] * step[1] + cell[0] * step[0];
    if (Rows) // the offset of the ray's row of samples along s, for the AVX-512 kernel
    {
      const double rowBits = row + Magic;
      std::int64_t bits;
      std::memcpy(&bits, &rowBits, sizeof(bits));
      rows[l] = static_cast<int>(bits - MagicBits);
    }
    double offset = cell[2] + row;
    if (!Checked) // rays well inside: one clamp of the offset keeps the reads in bounds, whatever rounding did
    {
      offset = offset < 0.0 ? 0.0 : offset;
      offset = offset > lastOffset ? lastOffset : offset;
    }
    offset += Magic;
    std::int64_t bits;
    std::memcpy(&bits, &offset, sizeof(bits));
    index[l] = static_cast<TOffset>(bits - MagicBits);
    inside[l] = in;
  }
}

// GCC clones the portable kernel per x86-64 level (itkTargetClones.h).

// The float path of rays known to be inside (EvaluateLinePart<false>): blocks of eight rays about their centre
// ic, where x(ic + d) = x(ic) + K / z(ic)^2 * d / (1 + rho d), with K = dx z0 - x0 dz and rho = dz / z(ic) (and
// so for y), so that each index is c_k(ic + d) = frac_k + step_k g(d) in cells from cell_k = floor(c_k(ic)),
// with g(d) = d / (1 + rho d): the centre in double once per block, the rays in float, a block to a register.
// FloatPathFits() admits lines of at most 1.5 cells per ray and |rho| <= 0.01, for which |q| < 6.5 and the
// error of an index stays below 2e-6 cells (double: 3e-8; the weights are floats either way); InsideRange's
// margin of 1e-4 cells keeps such errors inside the slab.
constexpr int FloatRays = 8;    // rays per block, centred on d = -3.5, ..., 3.5
constexpr int FloatBlocks = 32; // blocks per pass of FloatBlockParameters()

struct FloatBlockSet
{
  alignas(64) float rho[FloatBlocks];
  alignas(64) float step[4][FloatBlocks];
  alignas(64) float frac[4][FloatBlocks];
  alignas(64) int cell[4][FloatBlocks];
  // Blocks whose eight rays share their u and v cells and take at most two neighbouring t cells (most of a
  // detector row): kind 2 (one t cell) or 3 (two, those rays with the cell low[t] + 1 reading one row further),
  // their rows of samples from start, the s cell of ray r at start + cell_s(r) - low[s] in each; kind 0 else.
  alignas(64) int kind[FloatBlocks];
  alignas(64) long long start[FloatBlocks];
  alignas(64) float low[4][FloatBlocks]; // the lowest cell of the block's rays, as FloatCell gives it
};

// The float arithmetic of a ray d of a block, shared by every float kernel.
inline __attribute__((always_inline)) float
FloatG(float rho, float d)
{
  return d / std::fma(rho, d, 1.0f);
}
inline __attribute__((always_inline)) float
FloatCell(float q) // floor(q), or q - 1 for an integer q
{
  return (q - 0.5f + MagicFloat) - MagicFloat;
}

// The parameters of the n blocks of eight rays from ray first on (strides and samples those of the slab); one
// function for every kernel, so that all see the same bits.
LFDRR_TARGET_CLONES void
FloatBlockParameters(const LightSlab::RayLine & line, const long long * stride, long long samples, int first, int n,
                     FloatBlockSet & blocks)
{
  const double kx = line.dx * line.z0 - line.x0 * line.dz, ky = line.dy * line.z0 - line.y0 * line.dz;
  const double centre = first + 0.5 * (FloatRays - 1);
  const double strides[4] = {
    static_cast<double>(stride[0]), static_cast<double>(stride[1]), 1.0, static_cast<double>(stride[3])
  };
  double rho[FloatBlocks], step[4][FloatBlocks], frac[4][FloatBlocks], cell[4][FloatBlocks];
  double rowBase[FloatBlocks];
  // Apart by type: GCC 12 vectorises no loop on an int j, with floor(), or that mixes double arithmetic with
  // float stores. The cell by the magic number, as in LineSamples (frac is then in [0, 1]).
#pragma omp simd
  for (int j = 0; j < n; ++j)
  {
    const double ic = centre + FloatRays * static_cast<double>(j);
    const double r = 1.0 / (line.z0 + line.dz * ic);
    const double x = (line.x0 + line.dx * ic) * r, y = (line.y0 + line.dy * ic) * r;
    rho[j] = line.dz * r;
    rowBase[j] = 0.0;
    for (int a = 0; a < 4; ++a)
    {
      const double c = line.offset[a] + line.scale[a] * (a % 2 ? y : x);
      cell[a][j] = (c - 0.5 + Magic) - Magic;
      frac[a][j] = c - cell[a][j];
      step[a][j] = line.scale[a] * (a % 2 ? ky : kx) * r * r;
      rowBase[j] += cell[a][j] * strides[a];
    }
  }
#pragma omp simd
  for (int j = 0; j < n; ++j)
  {
    blocks.rho[j] = static_cast<float>(rho[j]);
    for (int a = 0; a < 4; ++a)
    {
      blocks.step[a][j] = static_cast<float>(step[a][j]);
      blocks.frac[a][j] = static_cast<float>(frac[a][j]);
      blocks.cell[a][j] = static_cast<int>(cell[a][j]);
    }
  }
  // The cells of the first and last rays, as the kernels compute them: the cells are monotone along a block
  // (each step of the float arithmetic is a monotone rounding of a monotone function), so those bound all.
  float kind[FloatBlocks];
#pragma omp simd
  for (int j = 0; j < n; ++j)
  {
    const float dEnd = 0.5f * (FloatRays - 1);
    const float g0 = FloatG(blocks.rho[j], -dEnd), g1 = FloatG(blocks.rho[j], dEnd);
    float       lo[4], hi[4];
    for (int a = 0; a < 4; ++a)
    {
      const float c0 = FloatCell(std::fma(blocks.step[a][j], g0, blocks.frac[a][j]));
      const float c1 = FloatCell(std::fma(blocks.step[a][j], g1, blocks.frac[a][j]));
      lo[a] = c0 < c1 ? c0 : c1;
      hi[a] = c0 < c1 ? c1 : c0;
      blocks.low[a][j] = lo[a];
    }
    const bool rows = lo[0] == hi[0] && lo[1] == hi[1] && hi[3] - lo[3] <= 1.0f && hi[2] - lo[2] <= 14.0f;
    kind[j] = rows ? 2.0f + (hi[3] - lo[3]) : 0.0f;
  }
  const double last = static_cast<double>(samples - 16) - strides[0] - strides[1] - 2.0 * strides[3];
#pragma omp simd
  for (int j = 0; j < n; ++j)
  {
    double offset = rowBase[j];
    for (int a = 0; a < 4; ++a)
    {
      offset += blocks.low[a][j] * strides[a];
    }
    const bool inBounds = offset >= 0.0 && offset <= last;
    blocks.start[j] = inBounds ? static_cast<long long>(offset) : 0;
    blocks.kind[j] = inBounds ? static_cast<int>(kind[j]) : 0;
  }
}

// Whether the rays begin, ..., end - 1 (inside the slab by InsideRange's margin) take the float path: a build
// whose kernels all fuse multiply-adds, and a line whose indices change by at most 1.5 cells per ray.
bool
FloatPathFits(const LightSlab::RayLine & line, int begin, int end)
{
#if defined(LFDRR_HAVE_CLONES)
  static const bool fused = __builtin_cpu_supports("x86-64-v3");
  if (!fused || end - begin < 1)
  {
    return false;
  }
  const double k[2] = { line.dx * line.z0 - line.x0 * line.dz, line.dy * line.z0 - line.y0 * line.dz };
  for (const double i : { begin - 4.0, end + 4.0 }) // the centres of the end blocks lie within 4 rays
  {
    const double r = 1.0 / (line.z0 + line.dz * i);
    if (!(std::abs(line.dz * r) <= 1e-2))
    {
      return false;
    }
    for (int a = 0; a < 4; ++a)
    {
      if (!(std::abs(line.scale[a] * k[a % 2]) * r * r <= 1.5))
      {
        return false;
      }
    }
  }
  return true;
#else
  (void)line;
  (void)begin;
  (void)end;
  return false;
#endif
}

// The offsets and weights of the rays of blocks j0, ..., j0 + n - 1 (n <= LineBlock / FloatRays), as
// LineSamples gives them; the arithmetic of EvaluateFloatAVX512.
template <typename TOffset>
inline __attribute__((always_inline)) void
FloatSamples(const LineTask & task, const FloatBlockSet & blocks, int j0, int n, TOffset * index, float (*f)[LineBlock])
{
  const TOffset su = static_cast<TOffset>(task.stride[0]), sv = static_cast<TOffset>(task.stride[1]);
  const TOffset ns = static_cast<TOffset>(task.stride[3]);
  const TOffset lastOffset = static_cast<TOffset>(task.stride[1] * task.size[1] - 2) - su - sv - ns;
  for (int b = 0; b < n; ++b)
  {
    const int j = j0 + b;
#pragma omp simd
    for (int l = 0; l < FloatRays; ++l)
    {
      const float d = static_cast<float>(l) - 0.5f * (FloatRays - 1);
      const float g = FloatG(blocks.rho[j], d);
      TOffset     c[4];
      for (int a = 0; a < 4; ++a)
      {
        const float q = std::fma(blocks.step[a][j], g, blocks.frac[a][j]);
        const float cell = FloatCell(q);
        f[a][FloatRays * b + l] = q - cell;
        c[a] = static_cast<TOffset>(blocks.cell[a][j]) + static_cast<TOffset>(cell);
      }
      TOffset offset = c[3] * ns + c[1] * sv + c[0] * su + c[2];
      offset = offset < 0 ? 0 : offset;
      index[FloatRays * b + l] = offset > lastOffset ? lastOffset : offset;
    }
  }
}

// Prefetches, for the rays of a block of the float path, the rows of samples one and two further along t,
// that the next two detector rows read and nothing has read yet (the hardware prefetchers miss these starts).
// The address is computed as an integer: it may lie past the slab's last sample, and a prefetch never faults.
inline __attribute__((always_inline)) void
Prefetch(const float * base, long long offset)
{
  __builtin_prefetch(reinterpret_cast<const void *>(reinterpret_cast<std::uintptr_t>(base) +
                                                    offset * static_cast<long long>(sizeof(float))));
}

template <typename TOffset>
inline __attribute__((always_inline)) void
PrefetchNextRows(const LineTask & task, const TOffset * index, int m)
{
  const long long corner[4] = { 0, task.stride[0], task.stride[1], task.stride[0] + task.stride[1] };
  for (int l = 0; l < m; l += FloatRays)
  {
    for (int k = 0; k < 4; ++k)
    {
      Prefetch(task.buffer, index[l] + corner[k] + 16 + 2 * task.stride[3]);
      Prefetch(task.buffer, index[l] + corner[k] + 16 + 3 * task.stride[3]);
    }
  }
}

// Runs kernel(blocks, b, e) over the rays of the task in passes of FloatBlocks blocks.
template <typename TKernel>
inline __attribute__((always_inline)) void
ForFloatBlocks(const LineTask & task, TKernel && kernel)
{
  FloatBlockSet blocks;
  for (int b = task.begin; b < task.end; b += FloatBlocks * FloatRays)
  {
    const int e = std::min(task.end, b + FloatBlocks * FloatRays);
    FloatBlockParameters(
      task.line, task.stride, task.stride[1] * task.size[1], b, (e - b + FloatRays - 1) / FloatRays, blocks);
    kernel(blocks, b, e);
  }
}

// The 16 samples and the blend of rays first, ..., first + m - 1 (offsets and weights by LineSamples or
// FloatSamples; inside == nullptr: all inside), in the order of the AVX2 kernel; returns how many were outside.
template <typename TOffset>
inline __attribute__((always_inline)) SizeValueType
BlendPortable(const LineTask & task, int first, int m, const TOffset * index, const float (*f)[LineBlock],
              const int * inside)
{
  const TOffset su = static_cast<TOffset>(task.stride[0]), sv = static_cast<TOffset>(task.stride[1]);
  const TOffset ns = static_cast<TOffset>(task.stride[3]);
  float *       out = task.out + first;
  SizeValueType missed = 0;
#pragma omp simd reduction(+ : missed)
  for (int l = 0; l < m; ++l)
  {
    // Along t, u and v for the samples at s and at s + 1, then along s; fused multiply-adds written out, as
    // the vector kernels' lerp() computes them, so that no compiler's contraction (or its absence: GCC at -O2
    // under the sanitizers) changes a bit.
    const float * p = task.buffer + index[l];
    float         along[2];
    for (int e = 0; e < 2; ++e)
    {
      float corner[4];
      for (int k = 0; k < 4; ++k)
      {
        const float * q = p + (k & 1 ? su : 0) + (k & 2 ? sv : 0) + e;
        corner[k] = std::fma(f[3][l], q[ns] - q[0], q[0]);
      }
      const float a = std::fma(f[0][l], corner[1] - corner[0], corner[0]);
      const float b = std::fma(f[0][l], corner[3] - corner[2], corner[2]);
      along[e] = std::fma(f[1][l], b - a, a);
    }
    const float value = std::fma(f[2][l], along[1] - along[0], along[0]);
    const int   in = inside ? inside[l] : 1;
    out[l] = in ? value : task.outside;
    missed += 1 - in;
  }
  return missed;
}

// The portable kernel: LineSamples, then BlendPortable.
template <bool Checked, typename TOffset>
LFDRR_TARGET_CLONES SizeValueType
EvaluateLinePortable(const LineTask & task)
{
  TOffset       index[LineBlock];
  float         f[4][LineBlock];
  int           inside[LineBlock];
  SizeValueType missed = 0;
  for (int first = task.begin; first < task.end; first += LineBlock)
  {
    const int m = std::min(LineBlock, task.end - first);
    LineSamples<Checked>(task, first, m, index, f, inside);
    missed += BlendPortable(task, first, m, index, f, inside);
  }
  return missed;
}

// The portable kernel of the float path: FloatSamples, then BlendPortable.
template <typename TOffset>
LFDRR_TARGET_CLONES void
EvaluateFloatPortable(const LineTask & task)
{
  ForFloatBlocks(task, [&task](const FloatBlockSet & blocks, int b, int e) {
    TOffset index[LineBlock];
    float   f[4][LineBlock];
    for (int first = b; first < e; first += LineBlock)
    {
      const int m = std::min(LineBlock, e - first);
      FloatSamples(task, blocks, (first - b) / FloatRays, (m + FloatRays - 1) / FloatRays, index, f);
      PrefetchNextRows(task, index, m);
      BlendPortable<TOffset>(task, first, m, index, f, nullptr);
    }
  });
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#  define LFDRR_HAVE_AVX2_KERNEL 1
#  pragma GCC push_options
#  pragma GCC target("avx2,fma")
// The samples (s, s + 1) at four offsets, as one register of pairs: broadcasts and blends, which load
// without the shuffle unit (the bottleneck of this kernel).
inline __attribute__((always_inline)) __m256
Pairs(const float * p, const int * at, int i0, int i1, int i2, int i3)
{
  auto          pair = [p, at](int i) { return _mm256_broadcast_sd(reinterpret_cast<const double *>(p + at[i])); };
  const __m256d lo = _mm256_blend_pd(pair(i0), pair(i1), 0b0010);
  const __m256d hi = _mm256_blend_pd(pair(i2), pair(i3), 0b1000);
  return _mm256_castpd_ps(_mm256_blend_pd(lo, hi, 0b1100));
}

inline __attribute__((always_inline)) __m256
lerp(__m256 w, __m256 a, __m256 b)
{
  return _mm256_fmadd_ps(w, _mm256_sub_ps(b, a), a);
}

// A block's m rays rounded up to whole registers of LineSamples, which then has no scalar remainder loop
// (the extra rays are computed, then overwritten by PadBlock and never stored).
constexpr int
Padded(int m)
{
  return (m + 15) / 16 * 16;
}

// Padding of a block to whole registers: outside rays reading sample 0.
inline void
PadBlock(int m, int * index, float (*f)[LineBlock], int * inside)
{
  for (int l = m; l < Padded(m); ++l)
  {
    index[l] = 0;
    inside[l] = 0;
    f[0][l] = f[1][l] = f[2][l] = f[3][l] = 0.0f;
  }
}

// Eight rays l, ..., l + 7 of a block, by AVX2. (s, s + 1) are adjacent, so one 64-bit load fetches both:
// separate loads beat gathers here. Rays {0, 1, 4, 5} and {2, 3, 6, 7} go to two registers of pairs, so
// that the even/odd split at the end returns them in order. Along t, u and v on the pairs, then along s:
// the arithmetic of the portable kernel, so that both give the same bits.
inline __attribute__((always_inline)) __m256
BlendPairs(const float * const * base, int ns, const int * at, const float (*f)[LineBlock], int l)
{
  const __m256i pairsA = _mm256_setr_epi32(0, 0, 1, 1, 4, 4, 5, 5), pairsB = _mm256_setr_epi32(2, 2, 3, 3, 6, 6, 7, 7);
  __m256        wA[4], wB[4]; // the weights of u, v and t, each twice, in the order of the pairs
  for (int k : { 0, 1, 3 })
  {
    const __m256 w = _mm256_load_ps(f[k] + l);
    wA[k] = _mm256_permutevar8x32_ps(w, pairsA);
    wB[k] = _mm256_permutevar8x32_ps(w, pairsB);
  }
  __m256 tA[4], tB[4];
  for (int k = 0; k < 4; ++k)
  {
    tA[k] = lerp(wA[3], Pairs(base[k], at, 0, 1, 4, 5), Pairs(base[k] + ns, at, 0, 1, 4, 5));
    tB[k] = lerp(wB[3], Pairs(base[k], at, 2, 3, 6, 7), Pairs(base[k] + ns, at, 2, 3, 6, 7));
  }
  const __m256 vA = lerp(wA[1], lerp(wA[0], tA[0], tA[1]), lerp(wA[0], tA[2], tA[3]));
  const __m256 vB = lerp(wB[1], lerp(wB[0], tB[0], tB[1]), lerp(wB[0], tB[2], tB[3]));
  const __m256 atS = _mm256_shuffle_ps(vA, vB, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 atS1 = _mm256_shuffle_ps(vA, vB, _MM_SHUFFLE(3, 1, 3, 1));
  return lerp(_mm256_load_ps(f[2] + l), atS, atS1);
}

// Stores the n <= 8 values of rays l, ..., l + n - 1 (outside where the ray is); returns how many were.
inline __attribute__((always_inline)) SizeValueType
StoreRays(__m256 value, const int * inside, float outside, int n, float * out)
{
  const __m256 in = _mm256_castsi256_ps(
    _mm256_cmpgt_epi32(_mm256_load_si256(reinterpret_cast<const __m256i *>(inside)), _mm256_setzero_si256()));
  value = _mm256_blendv_ps(_mm256_set1_ps(outside), value, in);
  if (n == 8)
  {
    _mm256_storeu_ps(out, value);
  }
  else
  {
    alignas(32) float rest[8];
    _mm256_store_ps(rest, value);
    std::copy(rest, rest + n, out);
  }
  return n - __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(in)));
}

// The AVX2 kernel: LineSamples, then BlendPairs eight rays at a time (GCC does not vectorise this itself).
template <bool Checked>
SizeValueType
EvaluateLineAVX2(const LineTask & task)
{
  const int         su = static_cast<int>(task.stride[0]), sv = static_cast<int>(task.stride[1]);
  const int         ns = static_cast<int>(task.stride[3]);
  const float *     base[4] = { task.buffer, task.buffer + su, task.buffer + sv, task.buffer + su + sv };
  alignas(32) int   index[LineBlock];
  alignas(32) float f[4][LineBlock];
  alignas(32) int   inside[LineBlock];
  SizeValueType     missed = 0;
  for (int first = task.begin; first < task.end; first += LineBlock)
  {
    const int m = std::min(LineBlock, task.end - first);
    LineSamples<Checked>(task, first, Padded(m), index, f, inside);
    PadBlock(m, index, f, inside);
    for (int l = 0; l < m; l += 8)
    {
      missed += StoreRays(
        BlendPairs(base, ns, index + l, f, l), inside + l, task.outside, std::min(8, m - l), task.out + first + l);
    }
  }
  return missed;
}

// The AVX2 kernel of the float path: FloatSamples, then BlendPairs.
void
EvaluateFloatAVX2(const LineTask & task)
{
  const int                    su = static_cast<int>(task.stride[0]), sv = static_cast<int>(task.stride[1]);
  const int                    ns = static_cast<int>(task.stride[3]);
  const float *                base[4] = { task.buffer, task.buffer + su, task.buffer + sv, task.buffer + su + sv };
  alignas(32) static const int inside[8] = { 1, 1, 1, 1, 1, 1, 1, 1 };
  ForFloatBlocks(task, [&](const FloatBlockSet & blocks, int b, int e) {
    alignas(32) int   index[LineBlock];
    alignas(32) float f[4][LineBlock];
    for (int first = b; first < e; first += LineBlock)
    {
      const int m = std::min(LineBlock, e - first);
      FloatSamples(task, blocks, (first - b) / FloatRays, (m + FloatRays - 1) / FloatRays, index, f);
      PrefetchNextRows(task, index, m);
      for (int l = 0; l < m; l += 8)
      {
        StoreRays(
          BlendPairs(base, ns, index + l, f, l), inside, task.outside, std::min(8, m - l), task.out + first + l);
      }
    }
  });
}
#  pragma GCC pop_options

#  pragma GCC push_options
#  pragma GCC target("arch=x86-64-v4")
// GCC 12's own intrinsics (_mm512_permutexvar_ps, _mm512_extractf32x8_ps) trip its uninitialised-use warning.
#  pragma GCC diagnostic push
#  pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
inline __attribute__((always_inline)) __m512
lerp(__m512 w, __m512 a, __m512 b)
{
  return _mm512_fmadd_ps(w, _mm512_sub_ps(b, a), a);
}

// Eight rays l, ..., l + 7 of a block that share their rows of samples, the sample at s of ray r being
// i0 + rel[r] in each row (0 <= rel <= 14): one register holds the samples at s (low half) and at s + 1
// (high half) of the eight rays, so one load of 16 samples and one permute fetch a row, and the blend along
// t, u and v runs on both at once. ThreeRows: the rays' t cells are t or t + 1 (those in upper), the rows of t
// beginning at i0, and each takes its two of three rows per (u, v) corner. The arithmetic of BlendPairs, so
// the same bits.
template <bool ThreeRows>
inline __attribute__((always_inline)) __m256
BlendSharedRows(const float * const * base, int ns, long long i0, __m256i rel, __mmask8 upper,
                const float (*f)[LineBlock], int l)
{
  const __m512i both = _mm512_inserti32x8(_mm512_castsi256_si512(rel), _mm256_add_epi32(rel, _mm256_set1_epi32(1)), 1);
  const __mmask16 upper2 = static_cast<__mmask16>(upper | (upper << 8));
  __m512          w[4];
  for (int k = 0; k < 4; ++k)
  {
    const __m256 wk = _mm256_load_ps(f[k] + l);
    w[k] = _mm512_insertf32x8(_mm512_castps256_ps512(wk), wk, 1);
  }
  __m512 t[4]; // along t
  for (int k = 0; k < 4; ++k)
  {
    const float * p = base[k] + i0;
    const __m512  r0 = _mm512_permutexvar_ps(both, _mm512_loadu_ps(p));
    const __m512  r1 = _mm512_permutexvar_ps(both, _mm512_loadu_ps(p + ns));
    if (ThreeRows)
    {
      const __m512 r2 = _mm512_permutexvar_ps(both, _mm512_loadu_ps(p + 2 * ns));
      t[k] = lerp(w[3], _mm512_mask_blend_ps(upper2, r0, r1), _mm512_mask_blend_ps(upper2, r1, r2));
    }
    else
    {
      t[k] = lerp(w[3], r0, r1);
    }
  }
  const __m512 v = lerp(w[1], lerp(w[0], t[0], t[1]), lerp(w[0], t[2], t[3]));
  return lerp(_mm512_castps512_ps256(w[2]), _mm512_castps512_ps256(v), _mm512_extractf32x8_ps(v, 1));
}

// The AVX-512 kernel: LineSamples over eight doubles, and BlendSharedRows where eight rays share their rows of
// samples (the same u, v and t cells) and their s cells span at most 15, BlendPairs for the rest. Same
// arithmetic, so the same bits.
template <bool Checked>
SizeValueType
EvaluateLineAVX512(const LineTask & task)
{
  const int         su = static_cast<int>(task.stride[0]), sv = static_cast<int>(task.stride[1]);
  const int         ns = static_cast<int>(task.stride[3]);
  const float *     base[4] = { task.buffer, task.buffer + su, task.buffer + sv, task.buffer + su + sv };
  const long long   samples = task.stride[1] * task.size[1];
  alignas(32) int   index[LineBlock];
  alignas(32) int   rows[LineBlock];
  alignas(32) float f[4][LineBlock];
  alignas(32) int   inside[LineBlock];
  SizeValueType     missed = 0;
  for (int first = task.begin; first < task.end; first += LineBlock)
  {
    const int m = std::min(LineBlock, task.end - first);
    LineSamples<Checked, true>(task, first, Padded(m), index, f, inside, rows);
    PadBlock(m, index, f, inside);
    for (int l = m; l < Padded(m); ++l)
    {
      rows[l] = -1;
    }
    for (int l = 0; l < m; l += 8)
    {
      const __m256i at = _mm256_load_si256(reinterpret_cast<const __m256i *>(index + l));
      const __m256i row = _mm256_load_si256(reinterpret_cast<const __m256i *>(rows + l));
      const int     i0 = index[l] - 7; // the 16 samples i0, ..., i0 + 15 around the first ray's
      const __m256i rel = _mm256_sub_epi32(at, _mm256_set1_epi32(i0));
      const bool    shared = _mm256_cmpeq_epi32_mask(row, _mm256_set1_epi32(rows[l])) == 0xFF &&
                          _mm256_cmple_epu32_mask(rel, _mm256_set1_epi32(14)) == 0xFF && i0 >= 0 &&
                          i0 + su + sv + ns + 16 <= samples;
      __m256 value;
      if (shared)
      {
        value = BlendSharedRows<false>(base, ns, i0, rel, 0, f, l);
      }
      else
      {
        value = BlendPairs(base, ns, index + l, f, l);
      }
      missed += StoreRays(value, inside + l, task.outside, std::min(8, m - l), task.out + first + l);
    }
  }
  return missed;
}

// FloatCell on eight lanes.
inline __attribute__((always_inline)) __m256
FloatCell(__m256 q)
{
  return _mm256_sub_ps(_mm256_add_ps(_mm256_sub_ps(q, _mm256_set1_ps(0.5f)), _mm256_set1_ps(MagicFloat)),
                       _mm256_set1_ps(MagicFloat));
}

// The AVX-512 kernel of the float path: the arithmetic of FloatSamples on eight rays at a time, in registers,
// and BlendSharedRows where the eight share their rows of samples (BlendPairs otherwise).
void
EvaluateFloatAVX512(const LineTask & task)
{
  const int                    su = static_cast<int>(task.stride[0]), sv = static_cast<int>(task.stride[1]);
  const int                    ns = static_cast<int>(task.stride[3]);
  const float *                base[4] = { task.buffer, task.buffer + su, task.buffer + sv, task.buffer + su + sv };
  const long long              samples = task.stride[1] * task.size[1];
  const int                    lastOffset = static_cast<int>(samples - 2) - su - sv - ns;
  const __m256                 d = _mm256_setr_ps(-3.5f, -2.5f, -1.5f, -0.5f, 0.5f, 1.5f, 2.5f, 3.5f);
  alignas(32) static const int inside[8] = { 1, 1, 1, 1, 1, 1, 1, 1 };
  ForFloatBlocks(task, [&](const FloatBlockSet & blocks, int b, int e) {
    alignas(32) float f[4][LineBlock];
    alignas(32) int   index[8];
    for (int j = 0, first = b; first < e; ++j, first += FloatRays)
    {
      const __m256 g = _mm256_div_ps(d, _mm256_fmadd_ps(_mm256_set1_ps(blocks.rho[j]), d, _mm256_set1_ps(1.0f)));
      __m256       q[4], cell[4];
      for (int a = 0; a < 4; ++a)
      {
        q[a] = _mm256_fmadd_ps(_mm256_set1_ps(blocks.step[a][j]), g, _mm256_set1_ps(blocks.frac[a][j]));
      }
      __m256    value;
      const int kind = blocks.kind[j];
      if (kind != 0)
      {
        // The rays' u and v cells are the block's; s and t vary.
        cell[0] = _mm256_set1_ps(blocks.low[0][j]);
        cell[1] = _mm256_set1_ps(blocks.low[1][j]);
        cell[2] = FloatCell(q[2]);
        cell[3] = FloatCell(q[3]);
        for (int a = 0; a < 4; ++a)
        {
          _mm256_store_ps(f[a], _mm256_sub_ps(q[a], cell[a]));
        }
        const long long start = blocks.start[j];
        const __m256i   rel = _mm256_cvttps_epi32(_mm256_sub_ps(cell[2], _mm256_set1_ps(blocks.low[2][j])));
        // The next two detector rows read the rows one and two further along t, that nothing has read yet;
        // every other block, as the rays advance some eight samples, half a cache line, a block.
        if (j % 2 == 0)
        {
          for (int k = 0; k < 4; ++k)
          {
            Prefetch(base[k], start + 2 * ns + 16);
            Prefetch(base[k], start + 3 * ns + 16);
          }
        }
        const __mmask8 upper = _mm256_cmp_ps_mask(cell[3], _mm256_set1_ps(blocks.low[3][j] + 1.0f), _CMP_EQ_OQ);
        value = kind == 3 ? BlendSharedRows<true>(base, ns, start, rel, upper, f, 0)
                          : BlendSharedRows<false>(base, ns, start, rel, 0, f, 0);
      }
      else
      {
        __m256i offset = _mm256_setzero_si256();
        for (int a = 0; a < 4; ++a)
        {
          cell[a] = FloatCell(q[a]);
          _mm256_store_ps(f[a], _mm256_sub_ps(q[a], cell[a]));
          const __m256i c = _mm256_add_epi32(_mm256_set1_epi32(blocks.cell[a][j]), _mm256_cvttps_epi32(cell[a]));
          const int     stride = a == 0 ? su : a == 1 ? sv : a == 2 ? 1 : ns;
          offset = _mm256_add_epi32(offset, _mm256_mullo_epi32(c, _mm256_set1_epi32(stride)));
        }
        offset = _mm256_min_epi32(_mm256_max_epi32(offset, _mm256_setzero_si256()), _mm256_set1_epi32(lastOffset));
        _mm256_store_si256(reinterpret_cast<__m256i *>(index), offset);
        value = BlendPairs(base, ns, index, f, 0);
      }
      StoreRays(value, inside, task.outside, std::min(FloatRays, e - first), task.out + first);
    }
  });
}
#  pragma GCC diagnostic pop
#  pragma GCC            pop_options
#endif

// The rays i of the line in [lo, hi), lo <= hi, for which every sample index lies inside the slab by a margin,
// by solving the linear inequalities c_k(i) >= margin and c_k(i) <= size_k - 1 - margin (c_k is a ratio of
// linear functions of i with a denominator of one sign along the row). The margin (1e-4 cells, some 1e11 times
// the rounding error of c_k in double and 70 times the error bound of the float path) keeps rounding from
// admitting a ray outside. These rays skip the per-ray test. Empty if the line has a pole.
std::pair<int, int>
InsideRange(const LightSlab::RayLine & line, int count, const int * size)
{
  const double zFirst = line.z0, zLast = line.z0 + line.dz * (count - 1);
  if (!(zFirst * zLast > 0.0))
  {
    return { 0, 0 };
  }
  const double sign = zFirst > 0.0 ? 1.0 : -1.0;
  double       lo = 0.0, hi = count - 1.0;
  auto         keep = [&](double a, double b) { // keeps the i with sign * (a + b i) >= 0
    a *= sign;
    b *= sign;
    if (b > 0.0)
    {
              lo = std::max(lo, -a / b);
    }
    else if (b < 0.0)
    {
              hi = std::min(hi, -a / b);
    }
    else if (!(a > 0.0)) // constant, on a face or outside: left to the checked kernel
    {
              hi = -1.0;
    }
  };
  constexpr double margin = 1e-4;
  for (int k = 0; k < 4; ++k)
  {
    const double p0 = k % 2 ? line.y0 : line.x0, dp = k % 2 ? line.dy : line.dx;
    // c_k z = offset z + scale p;  c_k - margin >= 0  and  size - 1 - margin - c_k >= 0, each times z.
    const double bottom = line.offset[k] - margin;
    keep(bottom * line.z0 + line.scale[k] * p0, bottom * line.dz + line.scale[k] * dp);
    const double top = size[k] - 1.0 - margin - line.offset[k];
    keep(top * line.z0 - line.scale[k] * p0, top * line.dz - line.scale[k] * dp);
  }
  const double first = std::ceil(lo), last = std::floor(hi);
  if (!(first <= last))
  {
    return { 0, 0 };
  }
  return { static_cast<int>(first), static_cast<int>(last) + 1 };
}

// The rays of a task inside the slab by InsideRange's margin, on the float path (FloatPathFits()): none outside.
SizeValueType
EvaluateFloatPart(const LineTask & task, LightSlab::LineKernel kernel, bool smallSlab)
{
  if (!smallSlab)
  {
    EvaluateFloatPortable<long long>(task);
    return 0;
  }
  switch (kernel)
  {
#ifdef LFDRR_HAVE_AVX2_KERNEL
    case LightSlab::LineKernel::AVX512:
      EvaluateFloatAVX512(task);
      return 0;
    case LightSlab::LineKernel::AVX2:
      EvaluateFloatAVX2(task);
      return 0;
#endif
    default:
      EvaluateFloatPortable<int>(task);
      return 0;
  }
}

template <bool Checked>
SizeValueType
EvaluateLinePart(const LineTask & task, LightSlab::LineKernel kernel, bool smallSlab)
{
  if (task.begin >= task.end)
  {
    return 0;
  }
  if (!smallSlab) // 64-bit sample offsets
  {
    return EvaluateLinePortable<Checked, long long>(task);
  }
  if (task.end - task.begin < 8) // a few rays (a row's ends): the vector kernels' set-up costs more than they do
  {
    return EvaluateLinePortable<Checked, int>(task);
  }
  switch (kernel)
  {
#ifdef LFDRR_HAVE_AVX2_KERNEL
    case LightSlab::LineKernel::AVX512:
      return EvaluateLineAVX512<Checked>(task);
    case LightSlab::LineKernel::AVX2:
      return EvaluateLineAVX2<Checked>(task);
#endif
    default:
      return EvaluateLinePortable<Checked, int>(task);
  }
}
} // namespace

bool
LightSlabLineKernels::IsAvailable(LineKernel kernel)
{
  switch (kernel)
  {
#ifdef LFDRR_HAVE_AVX2_KERNEL
    case LineKernel::AVX512:
      return __builtin_cpu_supports("x86-64-v4");
    case LineKernel::AVX2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif
    case LineKernel::Automatic:
    case LineKernel::Portable:
      return true;
    default:
      return false;
  }
}

SizeValueType
LightSlabLineKernels::Evaluate(const Samples & slab, const RayLine & line, int count, float * out, float outside,
                               LineKernel kernel, int first, int last)
{
  first = std::max(first, 0);
  last = std::min(last, count);
  if (first >= last)
  {
    return 0;
  }
  // 32-bit sample offsets where the slab allows (twice as many per register).
  const bool smallSlab = slab.stride[1] * slab.size[1] < (1LL << 31);
  // The parts as the whole line has them (where the per-ray test is skipped, whether the float path runs), cut to
  // the rays asked for: each ray's bits are then those of the whole line's render.
  const auto inner = InsideRange(line, count, slab.size);
  auto       task = [&](int begin, int end) {
    return LineTask{ line,       std::max(begin, first), std::min(end, last), out, outside, slab.buffer, slab.size,
                     slab.stride };
  };
  SizeValueType missed = EvaluateLinePart<true>(task(0, inner.first), kernel, smallSlab) +
                         EvaluateLinePart<true>(task(inner.second, count), kernel, smallSlab);
  auto middle = task(inner.first, inner.second);
  if (middle.begin >= middle.end)
  {
    return missed;
  }
  if (!FloatPathFits(line, inner.first, inner.second))
  {
    return missed + EvaluateLinePart<false>(middle, kernel, smallSlab);
  }
  // The float path computes each block of eight rays from the block's centre: the blocks start where the whole
  // line's do, and the rays of the first block before `first` are kept as they were.
  const int aligned = inner.first + (middle.begin - inner.first) / FloatRays * FloatRays;
  float     kept[FloatRays];
  std::copy(out + aligned, out + middle.begin, kept);
  const int before = middle.begin - aligned;
  middle.begin = aligned;
  missed += EvaluateFloatPart(middle, kernel, smallSlab);
  std::copy(kept, kept + before, out + aligned);
  return missed;
}
} // namespace itk
