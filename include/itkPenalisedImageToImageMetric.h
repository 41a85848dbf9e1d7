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
#ifndef itkPenalisedImageToImageMetric_h
#define itkPenalisedImageToImageMetric_h

#include "itkImageToImageMetric.h"

#include <functional>

namespace itk
{
/** \class PenalisedImageToImageMetric
 * \brief Wraps an image-to-image metric g and a box of half-widths \f$\varepsilon_i\f$ around nominal
 * parameters \f$x^0\f$, so that an unconstrained optimiser (Powell) stays where the light slab is defined.
 *
 * With \f$d(x) = \sum_i \max(0, |x_i - x^0_i| - \varepsilon_i)/\varepsilon_i\f$ (the distance from the box,
 * each axis in units of its half-width) and \f$\hat{x}\f$ the point of the box nearest to x (x clamped
 * axis by axis), the cost is
 * \f[ c(x) = \begin{cases} g(x) & d(x) = 0 \\
 *   g(\hat{x}) + \left(G - g(\hat{x})\right)\min(1, d(x)/\delta) + d(x) & d(x) > 0 \end{cases} \f]
 * with G the supremum of g (SupremumOfMetric: 0 for the negated CC and MI that ITK's metrics minimise) and
 * \f$\delta\f$ the width of a transition shell (TransitionWidth, default 0.01: 1 % of a half-width).
 * c is defined on all of \f$R^6\f$, continuous (at the box \f$d = 0\f$ and \f$c = g\f$), increasing with the
 * distance from the box along any outward path, and from \f$d \ge \delta\f$ on larger than any value of g
 * inside (\f$c \ge G + \delta\f$); no function can be continuous and larger than g everywhere outside, so
 * the shell is where the two meet. g is only ever evaluated inside the box. docs/CONVENTIONS.md §7; the paper
 * (Carstens and Muller) uses a value growing with \f$|x_i|\f$ beyond \f$\varepsilon_i\f$.
 *
 * The fixed and moving images, transform, interpolator and fixed region set on this metric (as
 * ImageRegistrationMethod does) are passed on to the wrapped metric by Initialize(). Only values are
 * provided: PowellOptimizer asks for no derivative.
 *
 * \ingroup LightFieldDRR
 * \ingroup RegistrationMetrics
 */
template <typename TFixedImage, typename TMovingImage>
class ITK_TEMPLATE_EXPORT PenalisedImageToImageMetric : public ImageToImageMetric<TFixedImage, TMovingImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PenalisedImageToImageMetric);

  using Self = PenalisedImageToImageMetric;
  using Superclass = ImageToImageMetric<TFixedImage, TMovingImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PenalisedImageToImageMetric, ImageToImageMetric);

  using MetricType = ImageToImageMetric<TFixedImage, TMovingImage>;
  using MeasureType = typename Superclass::MeasureType;
  using DerivativeType = typename Superclass::DerivativeType;
  using ParametersType = typename Superclass::ParametersType;

  /** The similarity g. Required. */
  itkSetObjectMacro(Metric, MetricType);
  itkGetModifiableObjectMacro(Metric, MetricType);

  /** The centre \f$x^0\f$ and the half-widths \f$\varepsilon_i > 0\f$ of the box, in transform parameters. */
  void
  SetBox(const ParametersType & nominal, const ParametersType & halfWidths);
  itkGetConstReferenceMacro(NominalParameters, ParametersType);
  itkGetConstReferenceMacro(HalfWidths, ParametersType);

  itkSetMacro(SupremumOfMetric, double);
  itkGetConstMacro(SupremumOfMetric, double);
  itkSetClampMacro(TransitionWidth, double, 1e-9, 1.0);
  itkGetConstMacro(TransitionWidth, double);

  /** Where the box lies: in the transform parameters themselves (the default), or in coordinates y = toBox(x)
   * with x = fromBox(y) back, e.g. the pose of the CT when the transform is the inverse of that motion (a
   * box on the pose is not a box on the inverse's parameters). d and \f$\hat{x}\f$ are then taken in y. */
  using CoordinateMapType = std::function<ParametersType(const ParametersType &)>;
  void
  SetBoxCoordinates(CoordinateMapType toBox, CoordinateMapType fromBox);
  /** The maps of SetBoxCoordinates(); empty when the box lies in the transform parameters. */
  const CoordinateMapType &
  GetToBox() const
  {
    return m_ToBox;
  }
  const CoordinateMapType &
  GetFromBox() const
  {
    return m_FromBox;
  }

  /** d(x): the distance of x from the box, each axis in half-widths; 0 inside. */
  double
  DistanceFromBox(const ParametersType & x) const;

  MeasureType
  GetValue(const ParametersType & x) const override;
  void
  GetDerivative(const ParametersType & x, DerivativeType & derivative) const override;
  void
  GetValueAndDerivative(const ParametersType & x, MeasureType & value, DerivativeType & derivative) const override;

  unsigned int
  GetNumberOfParameters() const override;

  void
  Initialize() override;

protected:
  PenalisedImageToImageMetric() = default;
  ~PenalisedImageToImageMetric() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  typename MetricType::Pointer m_Metric;
  ParametersType               m_NominalParameters;
  ParametersType               m_HalfWidths;
  double                       m_SupremumOfMetric{ 0.0 };
  double                       m_TransitionWidth{ 0.01 };
  CoordinateMapType            m_ToBox;
  CoordinateMapType            m_FromBox;
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkPenalisedImageToImageMetric.hxx"
#endif

#endif
