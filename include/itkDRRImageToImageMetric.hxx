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
#include "itkGradientCorrelationMeasure.h"
#include "itkImageMaskSpatialObject.h"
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
  m_UsedWindow = ImageRegion<2>();
  if (this->m_FixedImageMask)
  {
    m_Used.assign(m_Radiograph.size(), 0);
    m_NumberOfUsedPixels = 0;
    const auto start = this->m_FixedImage->GetBufferedRegion().GetIndex();
    // A mask image on the radiograph's own grid (a collimator's) is read as it is: what IsInsideInWorldSpace
    // answers at each pixel's point, without a point's round trip per pixel (a tracker sets masks every frame).
    const auto * maskImage = SameGridMask(this->m_FixedImageMask, this->m_FixedImage);
    std::size_t  low[2] = { m_Width, height }, high[2] = { 0, 0 };
    for (std::size_t j = 0; j < height; ++j)
    {
      for (std::size_t i = 0; i < m_Width; ++i)
      {
        auto index = start;
        index[0] += static_cast<IndexValueType>(i);
        index[1] += static_cast<IndexValueType>(j);
        bool inside = false;
        if (maskImage)
        {
          inside = maskImage->GetPixel(index) != 0;
        }
        else
        {
          typename TFixedImage::PointType point;
          this->m_FixedImage->TransformIndexToPhysicalPoint(index, point);
          inside = this->m_FixedImageMask->IsInsideInWorldSpace(point);
        }
        if (inside)
        {
          m_Used[i + j * m_Width] = 1;
          ++m_NumberOfUsedPixels;
          low[0] = std::min(low[0], i);
          low[1] = std::min(low[1], j);
          high[0] = std::max(high[0], i);
          high[1] = std::max(high[1], j);
        }
      }
    }
    if (m_NumberOfUsedPixels == 0)
    {
      lfdrrExceptionMacro("the mask leaves no pixel of the radiograph");
    }
    m_UsedWindow = ImageRegion<2>({ { static_cast<IndexValueType>(low[0]), static_cast<IndexValueType>(low[1]) } },
                                  { { high[0] - low[0] + 1, high[1] - low[1] + 1 } });
  }
  // GC's pixels (the whole 3 x 3 neighbourhood in the image and in the mask), counted for every measure; the
  // measure keeps what it needs of the radiograph.
  const unsigned char * used = m_Used.empty() ? nullptr : m_Used.data();
  m_NumberOfGradientPixels =
    static_cast<SizeValueType>(GradientCorrelationMeasure::FindPixels(m_Width, height, used).size());
  m_Measure->SetRadiograph(m_Radiograph.data(), m_Width, height, used);
  m_Initialized = true;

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
  m_Projector->SetRenderWindow(m_RenderUsedPixelsOnly ? m_UsedWindow : ImageRegion<2>());
  // The DRR's bins: its range at the starting pose, widened by 10 %.
  const DRRType * first = this->Render(this->m_Transform->GetParameters());
  const auto      bins = ComputeDRRRange(first->GetBufferPointer(), m_Radiograph.size(), used);
  m_MovingLow = bins[0];
  m_MovingHigh = bins[1];
  m_NumberOfEvaluations = 0;
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::SameGridMask(const MaskType * mask, const TFixedImage * fixed)
  -> const MaskImageType *
{
  const auto * imageMask = dynamic_cast<const ImageMaskSpatialObject<3, unsigned char> *>(mask);
  if (!imageMask || !imageMask->GetImage() || imageMask->GetNumberOfChildren() != 0)
  {
    return nullptr;
  }
  const auto * toWorld = imageMask->GetObjectToWorldTransform();
  const auto * image = imageMask->GetImage();
  const bool   identity =
    !toWorld || (toWorld->GetMatrix().GetVnlMatrix().is_identity() && toWorld->GetOffset().GetNorm() == 0.0);
  const bool sameGrid = image->GetOrigin() == fixed->GetOrigin() && image->GetSpacing() == fixed->GetSpacing() &&
                        image->GetDirection() == fixed->GetDirection() &&
                        image->GetBufferedRegion().IsInside(fixed->GetBufferedRegion());
  return identity && sameGrid ? image : nullptr;
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::SetRenderUsedPixelsOnly(bool on)
{
  if (on != m_RenderUsedPixelsOnly)
  {
    m_RenderUsedPixelsOnly = on;
    if (m_Projector)
    {
      m_Projector->SetRenderWindow(on ? m_UsedWindow : ImageRegion<2>());
    }
    this->Modified();
  }
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Render(const ParametersType & parameters) const -> const DRRType *
{
  this->m_Transform->SetParameters(parameters);
  // The transform maps the detector into the CT (G^-1): the rays' transform, used as it is.
  m_Projector->SetRayTransform(this->m_Transform);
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
  return m_Measure->Evaluate(drr->GetBufferPointer(), m_MovingLow, m_MovingHigh);
}

template <typename TFixedImage, typename TMovingImage>
std::array<double, 2>
DRRImageToImageMetric<TFixedImage, TMovingImage>::ComputeDRRRange(const float * values, std::size_t n,
                                                                  const unsigned char * used)
{
  float low = std::numeric_limits<float>::max();
  float high = std::numeric_limits<float>::lowest();
  for (std::size_t k = 0; k < n; ++k)
  {
    if (!used || used[k])
    {
      low = std::min(low, values[k]);
      high = std::max(high, values[k]);
    }
  }
  const double width = std::max(1e-12, static_cast<double>(high - low));
  return { { low - 0.1 * width, high + 0.1 * width } };
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::SetSimilarityName(const std::string & name)
{
  if (name == m_Measure->GetName())
  {
    return;
  }
  auto measure = SimilarityMeasure::Create(name);
  measure->SetNumberOfHistogramBins(m_NumberOfHistogramBins);
  if (m_Initialized)
  {
    measure->SetRadiograph(
      m_Radiograph.data(), m_Width, m_Radiograph.size() / m_Width, m_Used.empty() ? nullptr : m_Used.data());
  }
  m_Measure = measure;
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
void
DRRImageToImageMetric<TFixedImage, TMovingImage>::SetNumberOfHistogramBins(unsigned int bins)
{
  m_Measure->SetNumberOfHistogramBins(bins);
  if (m_NumberOfHistogramBins != m_Measure->GetNumberOfHistogramBins())
  {
    m_NumberOfHistogramBins = m_Measure->GetNumberOfHistogramBins(); // clamped to [4, 1024]
    this->Modified();
  }
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Compare(const float * a, const float * b, std::size_t n, double bLow,
                                                          double bHigh) const -> MeasureType
{
  if (!m_Measure->NeedsRows())
  {
    return this->Compare(a, b, n, 1, bLow, bHigh);
  }
  if (!m_Geometry)
  {
    lfdrrExceptionMacro(m_Measure->GetNameOfClass()
                        << " of pixel arrays needs the geometry (its rows) or the image's width");
  }
  const auto & size = m_Geometry->GetDetectorSize();
  if (n != size[0] * size[1])
  {
    lfdrrExceptionMacro("the images have " << n << " pixels but the detector has " << size[0] << "x" << size[1]);
  }
  return this->Compare(a, b, size[0], size[1], bLow, bHigh);
}

template <typename TFixedImage, typename TMovingImage>
auto
DRRImageToImageMetric<TFixedImage, TMovingImage>::Compare(const float * a, const float * b, std::size_t width,
                                                          std::size_t height, double bLow, double bHigh) const
  -> MeasureType
{
  // A measure of its own: the one of the evaluations keeps the radiograph's.
  auto measure = SimilarityMeasure::Create(m_Measure->GetName());
  measure->SetNumberOfHistogramBins(m_NumberOfHistogramBins);
  measure->SetRadiograph(a, width, height, nullptr);
  return measure->Evaluate(b, bLow, bHigh);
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
  os << indent << "Similarity: " << m_Measure->GetName() << " (" << m_Measure->GetNameOfClass() << ")" << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << std::endl;
  os << indent << "Correction: " << (m_Correction ? "set" : "none") << std::endl;
  itkPrintSelfObjectMacro(Projector);
  os << indent << "RadiographPixels: " << m_Radiograph.size() << std::endl;
  os << indent << "Mask: " << (m_Used.empty() ? "none (every pixel used)" : "evaluated per pixel") << std::endl;
  os << indent << "UsedWindow: " << m_UsedWindow.GetIndex() << " + " << m_UsedWindow.GetSize() << std::endl;
  os << indent << "RenderUsedPixelsOnly: " << (m_RenderUsedPixelsOnly ? "On" : "Off") << std::endl;
  os << indent << "NumberOfUsedPixels: " << m_NumberOfUsedPixels << std::endl;
  os << indent << "Width: " << m_Width << std::endl;
  os << indent << "NumberOfGradientPixels: " << m_NumberOfGradientPixels << std::endl;
  os << indent << "DRR bins: [" << m_MovingLow << ", " << m_MovingHigh << "]" << std::endl;
}
} // namespace itk

#endif
