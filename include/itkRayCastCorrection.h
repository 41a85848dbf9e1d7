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
#ifndef itkRayCastCorrection_h
#define itkRayCastCorrection_h

#include "LightFieldDRRExport.h"
#include "itkCTRegion.h"
#include "itkEuler3DTransform.h"
#include "itkImageRegistrationMethod.h"
#include "itkMultiViewDRRImageToImageMetric.h"
#include "itkProjectionGeometry.h"

#include <functional>
#include <vector>

namespace itk
{
/** \class RayCastCorrection
 * \brief The defect correction of light-field registration by exact ray casts: at the found pose, each view's
 * ray-cast DRR less its light-field DRR is added to every later light-field DRR of that view
 * (DRRImageToImageMetric::SetCorrection), and a refinement run starts from there.
 *
 * Defect correction (Stetter 1978; Böhmer, Hemker and Stetter 1984) improves the solution of a cheap, inexact
 * problem with the defect of an exact operator at the current solution. Here the light field's interpolation
 * error changes little over the refinement's small moves, so the corrected cost is the exact cost near the pose,
 * for two DRRs per view and round. Along the depth, where the cost is flattest, the interpolation error still
 * varies with the pose, so the rounds converge geometrically; they stop after MaximumNumberOfRounds or when one
 * moves every axis of the pose by less than StepTolerance (mm, degrees).
 *
 * RadiographRegistration runs it after its light-field runs when it has both slabs and the CT.
 *
 * \sa RadiographRegistration, DRRImageToImageMetric::SetCorrection, RayCastDRRImageFilter
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT RayCastCorrection : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RayCastCorrection);

  using Self = RayCastCorrection;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RayCastCorrection, Object);

  using CTImageType = Image<float, 3>;
  using RadiographType = Image<float, 2>;
  using TransformType = Euler3DTransform<double>;
  using RegistrationMethodType = ImageRegistrationMethod<CTImageType, CTImageType>;
  using MultiViewMetricType = MultiViewDRRImageToImageMetric<CTImageType, CTImageType>;

  /** The CT the ray casts go through. */
  itkSetConstObjectMacro(CT, CTImageType);
  itkGetConstObjectMacro(CT, CTImageType);
  /** One geometry per view of the metric, in its order. */
  void
  SetGeometries(const std::vector<ProjectionGeometry::ConstPointer> & geometries);
  /** The part of the CT the ray casts integrate (RegistrationSettings::ctRegion). */
  void
  SetCTRegion(const CTRegion & region)
  {
    m_CTRegion = region;
  }
  itkSetMacro(ConvertHUToAttenuation, bool);
  itkGetConstMacro(ConvertHUToAttenuation, bool);
  itkSetMacro(WaterAttenuation, double);
  itkGetConstMacro(WaterAttenuation, double);
  /** Threads of the ray casts; 0: all processors. */
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);
  itkSetMacro(MaximumNumberOfRounds, unsigned int);
  itkGetConstMacro(MaximumNumberOfRounds, unsigned int);
  itkSetMacro(StepTolerance, double);
  itkGetConstMacro(StepTolerance, double);

  /** Runs the rounds on `similarity`, whose light-field views `registration` registered last (its last transform
   * parameters are the found pose); `refine` runs the refinement from there (and leaves its result as the
   * registration's last parameters). `transform` is the registration's: the rounds use it to map the parameters
   * to poses. */
  void
  Run(RegistrationMethodType * registration, MultiViewMetricType * similarity, TransformType * transform,
      const std::function<void()> & refine);

  /** The last Run()'s rounds and DRRs (a ray cast and a light-field DRR per view and round; refine's are its
   * own). */
  itkGetConstMacro(NumberOfRounds, unsigned int);
  itkGetConstMacro(NumberOfEvaluations, SizeValueType);

protected:
  RayCastCorrection() = default;
  ~RayCastCorrection() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  CTImageType::ConstPointer                     m_CT;
  std::vector<ProjectionGeometry::ConstPointer> m_Geometries;
  bool                                          m_ConvertHUToAttenuation{ true };
  CTRegion                                      m_CTRegion;
  double                                        m_WaterAttenuation{ 0.02 };
  int                                           m_NumberOfThreads{ 0 };
  unsigned int                                  m_MaximumNumberOfRounds{ 4 };
  double                                        m_StepTolerance{ 0.1 };
  unsigned int                                  m_NumberOfRounds{ 0 };
  SizeValueType                                 m_NumberOfEvaluations{ 0 };
};
} // namespace itk

#endif
