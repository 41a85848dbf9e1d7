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
#include "itkRadiographPreparation.h"
#include "itkCollimatorMaskImageFilter.h"
#include "itkLightFieldDRRCommon.h"
#include "itkRadiographToLineIntegralImageFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace itk
{
std::string
RadiographPreparation::Label() const
{
  return m_Name.empty() ? std::string("the radiograph") : m_Name;
}

RadiographPreparation::ROIType
RadiographPreparation::ParseROI(const std::string & text, const std::string & what)
{
  auto number = [&](const std::string & word) {
    char *       end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(x))
    {
      lfdrrExceptionMacro(what << " '" << text << "': '" << word << "' is not a finite number");
    }
    return x;
  };
  auto split = [](const std::string & line, char separator) {
    std::vector<std::string> parts;
    std::string              part;
    std::istringstream       in(line);
    while (std::getline(in, part, separator))
    {
      parts.push_back(part);
    }
    if (!line.empty() && line.back() == separator)
    {
      parts.emplace_back();
    }
    return parts;
  };
  ROIType roi;
  if (text.find(';') == std::string::npos)
  {
    const auto parts = split(text, ',');
    if (parts.size() != 4)
    {
      lfdrrExceptionMacro(what << " '" << text
                               << "': expected a rectangle x0,y0,x1,y1 or a polygon x,y;x,y;x,y (pixels)");
    }
    roi = { { { number(parts[0]), number(parts[1]) } }, { { number(parts[2]), number(parts[3]) } } };
    if (!(roi[0][0] < roi[1][0] && roi[0][1] < roi[1][1]))
    {
      lfdrrExceptionMacro(what << " '" << text << "': the rectangle needs x0 < x1 and y0 < y1");
    }
    return roi;
  }
  for (const auto & point : split(text, ';'))
  {
    const auto xy = split(point, ',');
    if (xy.size() != 2)
    {
      lfdrrExceptionMacro(what << " '" << text << "': each polygon point is x,y ('" << point << "' is not)");
    }
    roi.push_back({ { number(xy[0]), number(xy[1]) } });
  }
  if (roi.size() < 3)
  {
    lfdrrExceptionMacro(what << " '" << text << "': a polygon needs at least three points");
  }
  return roi;
}

void
RadiographPreparation::VerifyROI(const ROIType & roi, const ProjectionGeometry & geometry, const std::string & what)
{
  const auto & n = geometry.GetDetectorSize();
  for (const auto & p : roi)
  {
    for (unsigned int d = 0; d < 2; ++d)
    {
      if (!std::isfinite(p[d]) || p[d] < -0.5 || p[d] > static_cast<double>(n[d]) - 0.5)
      {
        lfdrrExceptionMacro(what << ": the point (" << p[0] << ", " << p[1] << ") lies outside the " << n[0] << "x"
                                 << n[1] << " detector (pixel coordinates -0.5 to " << n[0] - 0.5 << ", -0.5 to "
                                 << n[1] - 0.5 << ")");
      }
    }
  }
}

std::vector<unsigned char>
RadiographPreparation::ROIPixels(const ROIType & roi, const ProjectionGeometry & geometry)
{
  const auto &               n = geometry.GetDetectorSize();
  std::vector<unsigned char> use(n[0] * n[1], roi.empty() ? 1 : 0);
  if (roi.empty())
  {
    return use;
  }
  for (SizeValueType j = 0; j < n[1]; ++j)
  {
    const double y = static_cast<double>(j);
    for (SizeValueType i = 0; i < n[0]; ++i)
    {
      const double x = static_cast<double>(i);
      bool         inside = false;
      if (roi.size() == 2)
      {
        inside = x >= roi[0][0] && x <= roi[1][0] && y >= roi[0][1] && y <= roi[1][1];
      }
      else
      {
        // Even-odd rule: crossings of the row y by the edges to the right of x.
        for (std::size_t a = 0, b = roi.size() - 1; a < roi.size(); b = a++)
        {
          const auto & p = roi[a];
          const auto & q = roi[b];
          if ((p[1] > y) != (q[1] > y) && x < (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]) + p[0])
          {
            inside = !inside;
          }
        }
      }
      use[j * n[0] + i] = inside ? 1 : 0;
    }
  }
  return use;
}

void
RadiographPreparation::Update()
{
  if (!m_Radiograph || !m_Geometry)
  {
    lfdrrExceptionMacro(this->Label() << ": the preparation needs a radiograph and its geometry");
  }
  const auto & detector = m_Geometry->GetDetectorSize();
  const auto   onGrid = [&detector](const ImageBase<2> * image) {
    const auto & size = image->GetBufferedRegion().GetSize();
    return size[0] == detector[0] && size[1] == detector[1];
  };
  if (!onGrid(m_Radiograph) || (m_Mask && !onGrid(m_Mask)))
  {
    lfdrrExceptionMacro(this->Label() << ": the radiograph and its mask must be on the geometry's " << detector[0]
                                      << "x" << detector[1] << " detector grid");
  }
  PreparedView                 prepared;
  RadiographType::ConstPointer lineIntegrals = m_Radiograph;
  if (m_RadiographType == RadiographEnum::Intensity)
  {
    auto convert = RadiographToLineIntegralImageFilter<RadiographType>::New();
    convert->SetInput(m_Radiograph);
    convert->SetI0(m_I0);
    try
    {
      convert->Update();
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro(this->Label() << ": " << e.GetDescription());
    }
    lineIntegrals = convert->GetOutput();
    prepared.i0 = convert->GetUsedI0();
  }
  const auto pixels = detector[0] * detector[1];
  // The mask: the view's, within its ROI and the CT box's shadow, less the collimated borders.
  std::vector<unsigned char> use(pixels, 1);
  if (m_Mask)
  {
    std::copy(m_Mask->GetBufferPointer(), m_Mask->GetBufferPointer() + pixels, use.begin());
  }
  if (!m_ROI.empty())
  {
    VerifyROI(m_ROI, *m_Geometry, this->Label() + ": the ROI");
    const auto roi = ROIPixels(m_ROI, *m_Geometry);
    for (std::size_t p = 0; p < pixels; ++p)
    {
      use[p] = use[p] && roi[p];
    }
  }
  if (m_CTRegion.HasBox)
  {
    std::vector<unsigned char> shadow;
    try
    {
      shadow = m_CTRegion.ShadowOnDetector(*m_Geometry);
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro(this->Label() << ": " << e.GetDescription());
    }
    for (std::size_t p = 0; p < pixels; ++p)
    {
      use[p] = use[p] && shadow[p];
    }
  }
  if (m_Collimator)
  {
    auto collimator = CollimatorMaskImageFilter<RadiographType, MaskImageType>::New();
    collimator->SetInput(lineIntegrals);
    try
    {
      collimator->Update();
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro(this->Label() << ": " << e.GetDescription());
    }
    const auto & borders = collimator->GetBorders();
    std::copy(borders.begin(), borders.end(), prepared.collimatorBorders.begin());
    const unsigned char * field = collimator->GetOutput()->GetBufferPointer();
    for (std::size_t p = 0; p < pixels; ++p)
    {
      use[p] = use[p] && field[p];
    }
  }
  prepared.usedPixels =
    static_cast<SizeValueType>(std::count_if(use.begin(), use.end(), [](unsigned char v) { return v != 0; }));
  if (prepared.usedPixels < MinimumUsedPixels)
  {
    lfdrrExceptionMacro(this->Label() << ": the mask" << (m_ROI.empty() ? "" : ", the ROI")
                                      << (m_CTRegion.HasBox ? ", the CT box's shadow" : "")
                                      << " and the collimated borders leave " << prepared.usedPixels
                                      << " pixels; at least " << MinimumUsedPixels << " are needed to register");
  }
  const float * p = lineIntegrals->GetBufferPointer();
  float         low = std::numeric_limits<float>::infinity(), high = -low;
  for (std::size_t k = 0; k < pixels; ++k)
  {
    if (use[k])
    {
      low = std::min(low, p[k]);
      high = std::max(high, p[k]);
    }
  }
  if (!(high > low))
  {
    lfdrrExceptionMacro(this->Label() << ": the radiograph's line integrals are " << low
                                      << " at every pixel used: a constant image holds no pose");
  }
  prepared.geometry = m_Geometry;
  prepared.lineIntegrals = lineIntegrals;
  prepared.use = std::move(use);
  MakeFixedImageAndMask(prepared);
  m_Output = std::move(prepared);
}

void
RadiographPreparation::MakeFixedImageAndMask(PreparedView & view)
{
  view.fixed = MakeFixedImage(view.lineIntegrals, *view.geometry);
  view.mask = nullptr;
  if (std::find(view.use.begin(), view.use.end(), 0) != view.use.end())
  {
    auto maskImage = FixedMaskType::ImageType::New();
    maskImage->CopyInformation(view.fixed);
    maskImage->SetRegions(view.fixed->GetLargestPossibleRegion());
    maskImage->Allocate();
    std::copy(view.use.begin(), view.use.end(), maskImage->GetBufferPointer());
    view.mask = FixedMaskType::New();
    view.mask->SetImage(maskImage);
    view.mask->Update();
  }
}

RadiographPreparation::PreparedView
RadiographPreparation::Bin(const PreparedView & view, unsigned int factor)
{
  PreparedView binned;
  binned.geometry = view.geometry->MakeBinned(factor);
  const auto & fine = view.geometry->GetDetectorSize();
  const auto & coarse = binned.geometry->GetDetectorSize();
  auto         image = RadiographType::New();
  image->SetRegions(RadiographType::SizeType{ { coarse[0], coarse[1] } });
  image->Allocate();
  binned.use.assign(coarse[0] * coarse[1], 1);
  const float * in = view.lineIntegrals->GetBufferPointer();
  float *       out = image->GetBufferPointer();
  // A block's mean, summed in a fixed order (deterministic); it is used only if all its pixels are, so that
  // a collimated border or a mask's edge does not leak into the coarse similarity.
  for (SizeValueType j = 0; j < coarse[1]; ++j)
  {
    for (SizeValueType i = 0; i < coarse[0]; ++i)
    {
      double        sum = 0.0;
      unsigned char used = 1;
      for (unsigned int b = 0; b < factor; ++b)
      {
        const SizeValueType row = (j * factor + b) * fine[0] + i * factor;
        for (unsigned int a = 0; a < factor; ++a)
        {
          sum += in[row + a];
          used = used && view.use[row + a];
        }
      }
      out[j * coarse[0] + i] = static_cast<float>(sum / (factor * factor));
      binned.use[j * coarse[0] + i] = used;
    }
  }
  binned.usedPixels = static_cast<SizeValueType>(std::count(binned.use.begin(), binned.use.end(), 1));
  if (binned.usedPixels == 0)
  {
    lfdrrExceptionMacro("binned " << factor << "x" << factor << ", the mask and the collimated borders leave no pixel");
  }
  binned.i0 = view.i0;
  binned.collimatorBorders = view.collimatorBorders; // of the fine radiograph
  binned.lineIntegrals = image;
  MakeFixedImageAndMask(binned);
  return binned;
}

RadiographPreparation::FixedImageType::Pointer
RadiographPreparation::MakeFixedImage(const RadiographType * radiograph, const ProjectionGeometry & geometry)
{
  const auto & detector = geometry.GetDetectorSize();
  auto         fixed = FixedImageType::New();
  fixed->SetRegions(FixedImageType::SizeType{ { detector[0], detector[1], 1 } });
  FixedImageType::SpacingType spacing;
  spacing[0] = geometry.GetDetectorSpacing()[0];
  spacing[1] = geometry.GetDetectorSpacing()[1];
  spacing[2] = 1.0;
  fixed->SetSpacing(spacing);
  fixed->SetOrigin(geometry.GetDetectorOrigin());
  FixedImageType::DirectionType direction;
  for (int r = 0; r < 3; ++r)
  {
    direction[r][0] = geometry.GetDetectorU()[r];
    direction[r][1] = geometry.GetDetectorV()[r];
    direction[r][2] = geometry.GetDetectorNormal()[r];
  }
  fixed->SetDirection(direction);
  fixed->Allocate();
  std::copy(radiograph->GetBufferPointer(),
            radiograph->GetBufferPointer() + detector[0] * detector[1],
            fixed->GetBufferPointer());
  return fixed;
}

void
RadiographPreparation::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Radiograph);
  itkPrintSelfObjectMacro(Geometry);
  itkPrintSelfObjectMacro(Mask);
  os << indent << "Name: " << m_Name << std::endl;
  os << indent << "RadiographType: " << m_RadiographType << std::endl;
  os << indent << "I0: " << m_I0 << std::endl;
  os << indent << "Collimator: " << (m_Collimator ? "On" : "Off") << std::endl;
  os << indent << "ROI: " << m_ROI.size() << " points" << std::endl;
  os << indent << "CTRegion: " << m_CTRegion.Describe() << std::endl;
  os << indent << "Output: " << (m_Output.fixed ? "prepared" : "none") << ", I0 " << m_Output.i0 << ", used pixels "
     << m_Output.usedPixels << ", collimated borders " << m_Output.collimatorBorders[0] << " "
     << m_Output.collimatorBorders[1] << " " << m_Output.collimatorBorders[2] << " " << m_Output.collimatorBorders[3]
     << std::endl;
}
} // namespace itk
