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
#ifndef itkMultiViewDRRImageToImageMetric_h
#define itkMultiViewDRRImageToImageMetric_h

#include "itkDRRImageToImageMetric.h"

#include <vector>

namespace itk
{
/** \class MultiViewDRRImageToImageMetric
 * \brief The weighted mean of the similarities of several radiographs of one CT, each with its own
 * geometry, DRR renderer and mask, at one pose: the cost of registering two or more views at once.
 *
 * A single projection sees the depth along its beam only through magnification; a second view at another
 * angle sees that axis in its plane, which is why clinical positioning systems register pairs (orthogonal kV
 * pairs, ExacTrac's oblique views, CyberKnife's stereo pair). As in ITK's TwoProjectionRegistration
 * (TwoImageToOneImageMetric, Insight Journal 2008) this metric holds one DRRImageToImageMetric per view
 * (AddView) and returns
 * \f[ c(x) = \sum_k w_k\, c_k(x) \Big/ \sum_k w_k, \f]
 * \f$c_k\f$ the (negated) MI, CC or gradient correlation of view k, so that ImageRegistrationMethod,
 * PowellOptimizer and PenalisedImageToImageMetric work unchanged. ImageRegistrationMethod needs one fixed
 * image and one interpolator: give it view 0's; each view keeps its own. The moving image (the CT, or a
 * stand-in with light slabs only) is shared; each view gets its own copy of the transform, so that the views
 * can render at once (ParallelViews: one view per thread, each rendered serially; otherwise one view after
 * the other, each with NumberOfThreads). The values are summed in view order: the same result either way.
 *
 * \ingroup LightFieldDRR
 * \ingroup RegistrationMetrics
 */
template <typename TFixedImage, typename TMovingImage>
class ITK_TEMPLATE_EXPORT MultiViewDRRImageToImageMetric : public ImageToImageMetric<TFixedImage, TMovingImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MultiViewDRRImageToImageMetric);

  using Self = MultiViewDRRImageToImageMetric;
  using Superclass = ImageToImageMetric<TFixedImage, TMovingImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MultiViewDRRImageToImageMetric, ImageToImageMetric);

  using MeasureType = typename Superclass::MeasureType;
  using DerivativeType = typename Superclass::DerivativeType;
  using ParametersType = typename Superclass::ParametersType;
  using FixedImageType = TFixedImage;
  using InterpolatorType = typename Superclass::InterpolatorType;
  using ViewMetricType = DRRImageToImageMetric<TFixedImage, TMovingImage>;

  /** The largest number of views. */
  static constexpr unsigned int MaximumNumberOfViews = 8;

  /** Adds a view: its metric (with its geometry, similarity and mask set), its radiograph as a fixed image,
   * the interpolator that makes its renderer, and its weight (> 0). */
  void
  AddView(ViewMetricType * metric, const FixedImageType * fixedImage, InterpolatorType * interpolator,
          double weight = 1.0);
  void
  RemoveAllViews();
  unsigned int
  GetNumberOfViews() const
  {
    return static_cast<unsigned int>(m_Views.size());
  }
  ViewMetricType *
  GetViewMetric(unsigned int view) const;
  double
  GetViewWeight(unsigned int view) const;
  /** The similarity c_k of each view at the last evaluation (negated, as minimised). */
  MeasureType
  GetLastViewValue(unsigned int view) const;

  /** Threads of each view's renderer when the views render one after the other; 0: all processors. */
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);
  /** Render the views at once, one per thread (each serial), instead of one after the other. */
  itkSetMacro(ParallelViews, bool);
  itkGetConstMacro(ParallelViews, bool);
  itkBooleanMacro(ParallelViews);

  /** The weighted mean of the views' suprema. */
  double
  GetSupremum() const;

  /** DRRs rendered since Initialize(), all views together. */
  SizeValueType
  GetNumberOfEvaluations() const;

  MeasureType
  GetValue(const ParametersType & parameters) const override;
  void
  GetDerivative(const ParametersType & parameters, DerivativeType & derivative) const override;
  void
  GetValueAndDerivative(const ParametersType & parameters, MeasureType & value,
                        DerivativeType & derivative) const override;
  void
  Initialize() override;

protected:
  MultiViewDRRImageToImageMetric() = default;
  ~MultiViewDRRImageToImageMetric() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  struct View
  {
    typename ViewMetricType::Pointer      metric;
    typename FixedImageType::ConstPointer fixedImage;
    typename InterpolatorType::Pointer    interpolator;
    double                                weight;
  };
  std::vector<View>                m_Views;
  int                              m_NumberOfThreads{ 0 };
  bool                             m_ParallelViews{ false };
  mutable std::vector<MeasureType> m_LastViewValues;
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkMultiViewDRRImageToImageMetric.hxx"
#endif

#endif
