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
#ifndef itkPatchGradientCorrelationMeasure_h
#define itkPatchGradientCorrelationMeasure_h

#include "itkSimilarityMeasure.h"

#include <vector>

namespace itk
{
/** \class PatchGradientCorrelationMeasure
 * \brief Gradient correlation per patch, the patches combined robustly: the registration of a bone through
 * anatomy that moved (`--metric pgc`).
 *
 * Both images are smoothed by a Gaussian of Sigma pixels restricted to the pixels used (normalised convolution:
 * a collimated border or the edge of a box's shadow does not leak in), then differentiated by the 3 x 3 Sobel
 * operator at the pixels whose 3 x 3 neighbourhood is used, as GradientCorrelationMeasure does. The pixels are
 * cut into square patches of PatchSize pixels (a grid from the used pixels' corner; a patch counts if it holds at
 * least a quarter of its pixels; where none does, as on a coarse pyramid level of a narrow shadow, all the
 * pixels are one patch); each patch's gradient correlation is
 * \f$\frac{1}{2}(\mathrm{NCC}(\partial_i f, \partial_i g) + \mathrm{NCC}(\partial_j f, \partial_j g))\f$ over
 * its pixels, and the similarity is the trimmed mean of the patches' values: the TrimFraction lowest and highest
 * dropped (0.25: the interquartile mean). Where soft tissue, the heart or the diaphragm moved between the CT and
 * the radiograph, the patches they cross prefer another pose; trimmed, they are outvoted by the patches of the
 * bone that did not move, where one global correlation (GC) averages both. The smoothing takes the detector's
 * noise out of the derivatives of a narrow strip. Negated, in [-1, 1].
 *
 * \sa GradientCorrelationMeasure
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT PatchGradientCorrelationMeasure : public SimilarityMeasure
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PatchGradientCorrelationMeasure);

  using Self = PatchGradientCorrelationMeasure;
  using Superclass = SimilarityMeasure;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(PatchGradientCorrelationMeasure, SimilarityMeasure);

  /** The side of a patch, pixels of the image compared (default 16). Set before SetRadiograph(). */
  itkSetClampMacro(PatchSize, unsigned int, 3, 4096);
  itkGetConstMacro(PatchSize, unsigned int);
  /** The Gaussian's sigma, pixels (default 1; 0: no smoothing). Set before SetRadiograph(). */
  itkSetClampMacro(Sigma, double, 0.0, 32.0);
  itkGetConstMacro(Sigma, double);
  /** The fraction of the patches dropped at each end before averaging, in [0, 0.49] (default 0.25). */
  itkSetClampMacro(TrimFraction, double, 0.0, 0.49);
  itkGetConstMacro(TrimFraction, double);

  void
  SetRadiograph(const float * a, std::size_t width, std::size_t height, const unsigned char * used) override;

  double
  Evaluate(const float * b, double bLow, double bHigh) const override;

  double
  GetSupremum() const override
  {
    return 1.0;
  }
  SizeValueType
  GetNumberOfComparedPixels() const override;
  bool
  NeedsRows() const override
  {
    return true;
  }
  /** The patches that count (after SetRadiograph()). */
  std::size_t
  GetNumberOfPatches() const
  {
    return m_PatchStart.empty() ? 0 : m_PatchStart.size() - 1;
  }
  /** Each patch's gradient correlation of the radiograph and b (not negated), in patch order. */
  std::vector<double>
  EvaluatePatches(const float * b) const;

protected:
  PatchGradientCorrelationMeasure() = default;
  ~PatchGradientCorrelationMeasure() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** The image restricted to the used pixels and smoothed, on the box [m_X0, m_X1) x [m_Y0, m_Y1) (row-major,
   * that box's width). */
  void
  Smooth(const float * image, std::vector<float> & out) const;

  unsigned int m_PatchSize{ 16 };
  double       m_Sigma{ 1.0 };
  double       m_TrimFraction{ 0.25 };

  std::size_t         m_X0{ 0 }, m_X1{ 0 }, m_Y0{ 0 }, m_Y1{ 0 }; // the used pixels' box, with a border of one
  std::vector<double> m_Kernel;                                   // the Gaussian's half, centre first
  std::vector<float>  m_Weight;                                   // the smoothed used mask (the denominator)
  // The pixels compared, patch after patch: their offsets in the box, and the radiograph's derivatives.
  std::vector<std::size_t> m_Pixels;
  std::vector<std::size_t> m_PatchStart; // patch p holds m_Pixels[m_PatchStart[p] .. m_PatchStart[p + 1])
  std::vector<double>      m_RadiographI, m_RadiographJ;
};
} // namespace itk

#endif
