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
#ifndef itkDRRImageToImageMetric_hxx
#define itkDRRImageToImageMetric_hxx

#include "itkDRRImageToImageMetric.h"
#include "itkLightFieldDRRCommon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::Initialize()
{
  if (!m_Geometry || !this->m_FixedImage || !this->m_Transform || !this->m_Interpolator)
  {
    lfdrrExceptionMacro("the geometry, the radiograph (fixed image), the transform and the interpolator are required");
  }
  const auto & size = m_Geometry->GetDetectorSize();
  const auto & fixedSize = this->m_FixedImage->GetBufferedRegion().GetSize();
  if (fixedSize[0] != size[0] || fixedSize[1] != size[1] || fixedSize[2] != 1)
  {
    lfdrrExceptionMacro("the radiograph is " << fixedSize[0] << "x" << fixedSize[1] << "x" << fixedSize[2]
                                             << " pixels but the detector is " << size[0] << "x" << size[1]);
  }
  const auto * fixed = this->m_FixedImage->GetBufferPointer();
  m_Radiograph.assign(fixed, fixed + size[0] * size[1]);
  m_Width = size[0];
  const std::size_t height = size[1];

  // The mask, once per pixel at its physical point; no mask leaves m_Used empty, the unmasked arithmetic.
  m_Used.clear();
  m_NumberOfUsedPixels = m_Radiograph.size();
  if (this->m_FixedImageMask)
  {
    m_Used.assign(m_Radiograph.size(), 0);
    m_NumberOfUsedPixels = 0;
    const auto start = this->m_FixedImage->GetBufferedRegion().GetIndex();
    for (std::size_t j = 0; j < height; ++j)
    {
      for (std::size_t i = 0; i < m_Width; ++i)
      {
        auto index = start;
        index[0] += static_cast<IndexValueType>(i);
        index[1] += static_cast<IndexValueType>(j);
        typename TFixedImage::PointType point;
        this->m_FixedImage->TransformIndexToPhysicalPoint(index, point);
        if (this->m_FixedImageMask->IsInsideInWorldSpace(point))
        {
          m_Used[i + j * m_Width] = 1;
          ++m_NumberOfUsedPixels;
        }
      }
    }
    if (m_NumberOfUsedPixels == 0)
    {
      lfdrrExceptionMacro("the mask leaves no pixel of the radiograph");
    }
  }
  // GC's pixels: the whole 3 x 3 neighbourhood in the image and in the mask; the radiograph's derivatives once.
  m_GradientPixels.clear();
  m_RadiographGradientI.clear();
  m_RadiographGradientJ.clear();
  for (std::size_t j = 1; j + 1 < height; ++j)
  {
    for (std::size_t i = 1; i + 1 < m_Width; ++i)
    {
      bool inside = true;
      if (!m_Used.empty())
      {
        for (std::size_t k = 0; k < 9 && inside; ++k)
        {
          inside = m_Used[(i + k % 3 - 1) + (j + k / 3 - 1) * m_Width] != 0;
        }
      }
      if (inside)
      {
        m_GradientPixels.push_back(i + j * m_Width);
      }
    }
  }
  m_RadiographGradientI.resize(m_GradientPixels.size());
  m_RadiographGradientJ.resize(m_GradientPixels.size());
  for (std::size_t m = 0; m < m_GradientPixels.size(); ++m)
  {
    Sobel(m_Radiograph.data() + m_GradientPixels[m],
          static_cast<std::ptrdiff_t>(m_Width),
          m_RadiographGradientI[m],
          m_RadiographGradientJ[m]);
  }
  if (m_Similarity == SimilarityEnum::GradientCorrelation && m_GradientPixels.empty())
  {
    lfdrrExceptionMacro("gradient correlation needs a pixel whose 3x3 neighbourhood is in the radiograph and in "
                        "the mask; there is none");
  }

  // The interpolator chooses the renderer: it makes the projector the metric holds.
  const auto * factory = dynamic_cast<const DRRProjectorFactory *>(this->m_Interpolator.GetPointer());
  if (!factory)
  {
    lfdrrExceptionMacro("the interpolator must render DRRs (a LightFieldInterpolateImageFunction or an "
                        "ExactRayCastInterpolateImageFunction)");
  }
  m_Projector = factory->CreateDRRProjector(this->m_MovingImage);
  m_Projector->SetGeometry(m_Geometry);
  m_Projector->SetNumberOfThreads(m_NumberOfThreads);
  // The DRR's bins: its range at the starting pose, widened by 10 %.
  const DRRType * first = this->Render(this->m_Transform->GetParameters());
  const float *   p = first->GetBufferPointer();
  const auto      range = std::minmax_element(p, p + m_Radiograph.size());
  float           low = *range.first, high = *range.second;
  if (!m_Used.empty())
  {
    low = std::numeric_limits<float>::max();
    high = std::numeric_limits<float>::lowest();
    for (std::size_t k = 0; k < m_Radiograph.size(); ++k)
    {
      if (m_Used[k])
      {
        low = std::min(low, p[k]);
        high = std::max(high, p[k]);
      }
    }
  }
  const double width = std::max(1e-12, static_cast<double>(high - low));
  m_MovingLow = low - 0.1 * width;
  m_MovingHigh = high + 0.1 * width;
  m_NumberOfEvaluations = 0;
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Render(const ParametersType & parameters) const -> const DRRType *
{
  this->m_Transform->SetParameters(parameters);
  // The transform maps the detector into the CT (G^-1); the filters take the motion G of the CT.
  const auto motion = this->m_Transform->GetInverseTransform();
  if (!motion)
  {
    lfdrrExceptionMacro("the transform is not invertible");
  }
  m_Projector->SetTransform(motion);
  m_Projector->Update();
  ++m_NumberOfEvaluations;
  m_LastDRR = m_Projector->GetOutput();
  if (m_Correction)
  {
    const float * drr = m_LastDRR->GetBufferPointer();
    const float * correction = m_Correction->GetBufferPointer();
    float *       corrected = m_CorrectedDRR->GetBufferPointer();
    for (std::size_t k = 0; k < m_Radiograph.size(); ++k)
    {
      corrected[k] = drr[k] + correction[k];
    }
    m_LastDRR = m_CorrectedDRR;
  }
  return m_LastDRR;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::SetCorrection(const DRRType * correction)
{
  if (correction)
  {
    if (!m_Geometry)
    {
      lfdrrExceptionMacro("set the geometry before the correction");
    }
    const auto & size = m_Geometry->GetDetectorSize();
    const auto & given = correction->GetBufferedRegion().GetSize();
    if (given[0] != size[0] || given[1] != size[1])
    {
      lfdrrExceptionMacro("the correction is " << given[0] << "x" << given[1] << " pixels but the detector is "
                                               << size[0] << "x" << size[1]);
    }
    m_CorrectedDRR = DRRType::New();
    m_CorrectedDRR->CopyInformation(correction);
    m_CorrectedDRR->SetRegions(correction->GetBufferedRegion());
    m_CorrectedDRR->Allocate();
  }
  m_Correction = correction;
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetValue(const ParametersType & parameters) const -> MeasureType
{
  const DRRType * drr = this->Render(parameters);
  if (m_Similarity == SimilarityEnum::GradientCorrelation)
  {
    if (m_GradientPixels.empty())
    {
      lfdrrExceptionMacro("gradient correlation needs a pixel whose 3x3 neighbourhood is in the radiograph and in "
                          "the mask; there is none");
    }
    return CompareGradients(
      m_RadiographGradientI, m_RadiographGradientJ, drr->GetBufferPointer(), m_Width, m_GradientPixels);
  }
  if (m_Used.empty())
  {
    return this->CompareValues(
      m_Radiograph.data(),
      drr->GetBufferPointer(),
      m_Radiograph.size(),
      [](std::size_t) { return true; },
      m_Radiograph.size(),
      m_MovingLow,
      m_MovingHigh);
  }
  const unsigned char * used = m_Used.data();
  return this->CompareValues(
    m_Radiograph.data(),
    drr->GetBufferPointer(),
    m_Radiograph.size(),
    [used](std::size_t k) { return used[k] != 0; },
    m_NumberOfUsedPixels,
    m_MovingLow,
    m_MovingHigh);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Compare(const float * a, const float * b, std::size_t n, double bLow,
                                                          double bHigh) const -> MeasureType
{
  if (m_Similarity == SimilarityEnum::GradientCorrelation)
  {
    if (!m_Geometry)
    {
      lfdrrExceptionMacro("gradient correlation of pixel arrays needs the geometry (its rows) or the image's width");
    }
    const auto & size = m_Geometry->GetDetectorSize();
    if (n != size[0] * size[1])
    {
      lfdrrExceptionMacro("the images have " << n << " pixels but the detector has " << size[0] << "x" << size[1]);
    }
    return this->Compare(a, b, size[0], size[1], bLow, bHigh);
  }
  return this->CompareValues(
    a, b, n, [](std::size_t) { return true; }, n, bLow, bHigh);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Compare(const float * a, const float * b, std::size_t width,
                                                          std::size_t height, double bLow, double bHigh) const
  -> MeasureType
{
  if (m_Similarity != SimilarityEnum::GradientCorrelation)
  {
    return this->CompareValues(
      a, b, width * height, [](std::size_t) { return true; }, width * height, bLow, bHigh);
  }
  if (width < 3 || height < 3)
  {
    lfdrrExceptionMacro("gradient correlation needs images of at least 3x3 pixels, not " << width << "x" << height);
  }
  std::vector<std::size_t> pixels;
  std::vector<double>      aI, aJ;
  for (std::size_t j = 1; j + 1 < height; ++j)
  {
    for (std::size_t i = 1; i + 1 < width; ++i)
    {
      const std::size_t k = i + j * width;
      double            di, dj;
      Sobel(a + k, static_cast<std::ptrdiff_t>(width), di, dj);
      pixels.push_back(k);
      aI.push_back(di);
      aJ.push_back(dj);
    }
  }
  return CompareGradients(aI, aJ, b, width, pixels);
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::Sobel(const float * c, std::ptrdiff_t w, double & di, double & dj)
{
  di = (c[1 - w] + 2.0 * c[1] + c[1 + w]) - (c[-1 - w] + 2.0 * c[-1] + c[w - 1]);
  dj = (c[w - 1] + 2.0 * c[w] + c[w + 1]) - (c[-1 - w] + 2.0 * c[-w] + c[1 - w]);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::CompareGradients(const std::vector<double> & aI,
                                                                   const std::vector<double> & aJ, const float * b,
                                                                   std::size_t                      width,
                                                                   const std::vector<std::size_t> & pixels)
  -> MeasureType
{
  // One pass over the pixels, no allocation: the DRR's derivatives are summed as they are computed (this runs
  // at every evaluation; the radiograph's derivatives were computed once).
  const std::size_t n = pixels.size();
  double            sa[2] = { 0, 0 }, sb[2] = { 0, 0 }, sab[2] = { 0, 0 }, saa[2] = { 0, 0 }, sbb[2] = { 0, 0 };
  for (std::size_t m = 0; m < n; ++m)
  {
    double bi, bj;
    Sobel(b + pixels[m], static_cast<std::ptrdiff_t>(width), bi, bj);
    const double x[2] = { aI[m], aJ[m] }, y[2] = { bi, bj };
    for (int d = 0; d < 2; ++d)
    {
      sa[d] += x[d];
      sb[d] += y[d];
      sab[d] += x[d] * y[d];
      saa[d] += x[d] * x[d];
      sbb[d] += y[d] * y[d];
    }
  }
  // NCC with the means subtracted; an image without variance correlates with nothing.
  double gc = 0.0;
  for (int d = 0; d < 2; ++d)
  {
    const double cov = sab[d] - sa[d] * sb[d] / n;
    const double va = saa[d] - sa[d] * sa[d] / n;
    const double vb = sbb[d] - sb[d] * sb[d] / n;
    gc += va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
  }
  return -0.5 * gc;
}

template <typename TFixedImage, typename TMovingImage>
template <typename TUsed>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::CompareValues(const float * a, const float * b, std::size_t n,
                                                                TUsed used, std::size_t count, double bLow,
                                                                double bHigh) const -> MeasureType
{
  // The sums run in pixel order, skipping the unused pixels: with every pixel used, the arithmetic of the
  // metric before masks, operation for operation.
  if (m_Similarity == SimilarityEnum::CorrelationCoefficient)
  {
    double ma = 0, mb = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      if (used(k))
      {
        ma += a[k];
        mb += b[k];
      }
    }
    ma /= count;
    mb /= count;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      if (!used(k))
      {
        continue;
      }
      const double x = a[k] - ma, y = b[k] - mb;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
    }
    return saa > 0 && sbb > 0 ? -sab / std::sqrt(saa * sbb) : 0.0;
  }
  float aMin = std::numeric_limits<float>::max(), aMax = std::numeric_limits<float>::lowest();
  for (std::size_t k = 0; k < n; ++k)
  {
    if (used(k))
    {
      aMin = std::min(aMin, a[k]);
      aMax = std::max(aMax, a[k]);
    }
  }
  const double        aLow = aMin;
  const double        aScale = (m_NumberOfHistogramBins - 1) / std::max(1e-12, static_cast<double>(aMax) - aLow);
  const double        bScale = (m_NumberOfHistogramBins - 1) / std::max(1e-12, bHigh - bLow);
  const unsigned int  bins = m_NumberOfHistogramBins;
  std::vector<double> joint(bins * bins, 0.0);
  auto                place = [bins](double x, unsigned int & index, double & weight) {
    x = std::min(std::max(x, 0.0), bins - 1.0);
    index = std::min(static_cast<unsigned int>(x), bins - 2);
    weight = x - index;
  };
  for (std::size_t k = 0; k < n; ++k)
  {
    if (!used(k))
    {
      continue;
    }
    unsigned int ia, ib;
    double       wa, wb;
    place((a[k] - aLow) * aScale, ia, wa);
    place((b[k] - bLow) * bScale, ib, wb);
    double * row = &joint[ia * bins + ib];
    row[0] += (1 - wa) * (1 - wb);
    row[1] += (1 - wa) * wb;
    row[bins] += wa * (1 - wb);
    row[bins + 1] += wa * wb;
  }
  std::vector<double> pa(bins, 0.0), pb(bins, 0.0);
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      joint[i * bins + j] /= count;
      pa[i] += joint[i * bins + j];
      pb[j] += joint[i * bins + j];
    }
  }
  double mi = 0.0;
  for (unsigned int i = 0; i < bins; ++i)
  {
    for (unsigned int j = 0; j < bins; ++j)
    {
      const double p = joint[i * bins + j];
      if (p > 0.0)
      {
        mi += p * std::log(p / (pa[i] * pb[j]));
      }
    }
  }
  return -mi;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetDerivative(const ParametersType &, DerivativeType &) const
{
  lfdrrExceptionMacro("DRRImageToImageMetric provides values only (for PowellOptimizer)");
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetValueAndDerivative(const ParametersType & parameters,
                                                                        MeasureType &          value,
                                                                        DerivativeType &       derivative) const
{
  value = this->GetValue(parameters);
  this->GetDerivative(parameters, derivative);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::GetLastDRR() const -> const DRRType *
{
  return m_LastDRR;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  os << indent << "Similarity: " << m_Similarity << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << std::endl;
  os << indent << "Correction: " << (m_Correction ? "set" : "none") << std::endl;
  itkPrintSelfObjectMacro(Projector);
  os << indent << "RadiographPixels: " << m_Radiograph.size() << std::endl;
  os << indent << "Mask: " << (m_Used.empty() ? "none (every pixel used)" : "evaluated per pixel") << std::endl;
  os << indent << "NumberOfUsedPixels: " << m_NumberOfUsedPixels << std::endl;
  os << indent << "Width: " << m_Width << std::endl;
  os << indent << "NumberOfGradientPixels: " << m_GradientPixels.size() << std::endl;
  os << indent << "RadiographGradients: " << m_RadiographGradientI.size() << " x 2" << std::endl;
  os << indent << "DRR bins: [" << m_MovingLow << ", " << m_MovingHigh << "]" << std::endl;
}
} // namespace itk

#endif
