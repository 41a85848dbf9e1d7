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
#ifndef itkDRRImageSource_h
#define itkDRRImageSource_h

#include "itkImageSource.h"
#include "itkLightFieldDRRCommon.h"
#include "itkProjectionGeometry.h"
#include "itkTransform.h"

#include <array>

namespace itk
{
/** \class DRRImageSource
 * \brief The base of the DRR projectors (RayCastDRRImageFilter, LightFieldImageFilter): what every DRR of a
 * ProjectionGeometry shares, as rtk::ForwardProjectionImageFilter is the base of RTK's projectors.
 *
 * It holds the geometry (required), the pose, given as the motion of the CT (SetTransform) or as a pose vector
 * (SetPose, turned into ProjectionGeometry::MakePoseTransform() when rendering), the thread count (0: every
 * processor, LightFieldDRRNumberOfThreads) and the serial switch; its output has the detector's pixel grid
 * (ProjectionGeometry::SetDetectorGridOf); it re-executes when the geometry or the transform change. A subclass
 * sets its input and renders in GenerateData(), moving the rays by GetInverseMotion().
 *
 * \ingroup LightFieldDRR
 */
template <typename TOutputImage = Image<float, 2>>
class ITK_TEMPLATE_EXPORT DRRImageSource : public ImageSource<TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(DRRImageSource);

  using Self = DRRImageSource;
  using Superclass = ImageSource<TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkTypeMacro(DRRImageSource, ImageSource);

  using OutputImageType = TOutputImage;
  using OutputPixelType = typename OutputImageType::PixelType;
  using GeometryType = ProjectionGeometry;
  using TransformType = Transform<double, 3, 3>;
  using PoseType = ProjectionGeometry::PoseType;
  static_assert(TOutputImage::ImageDimension == 2, "the DRR is 2-D");

  /** The source and detector. Required. */
  itkSetConstObjectMacro(Geometry, GeometryType);
  itkGetConstObjectMacro(Geometry, GeometryType);

  /** The motion of the CT (the pose); the identity if none is set. Must be invertible. Clears a pose given by
   * SetPose() or SetRayTransform(). */
  void
  SetTransform(const TransformType * transform);
  itkGetConstObjectMacro(Transform, TransformType);

  /** The pose as the inverse of the motion: the transform that moves the rays (source and detector) into the CT,
   * which is what a registration's transform is (ProjectionGeometry::MakeRegistrationParameters). Rendering uses
   * it as it is, so that a registration does not invert its transform twice per DRR. GetTransform() then returns
   * it, and GetTransformMovesTheRays() is true. Clears a transform given by SetTransform() and a pose given by
   * SetPose(). */
  void
  SetRayTransform(const TransformType * transform);
  itkGetConstMacro(TransformMovesTheRays, bool);

  /** The pose as a vector (docs/CONVENTIONS.md §2): the motion MakePoseTransform(pose) of the geometry. Clears a
   * transform given by SetTransform(). */
  void
  SetPose(const PoseType & pose);
  /** Whether the pose was given as a vector, and which. */
  bool
  GetPose(PoseType & pose) const;

  /** Threads of the parallel mode; 0 means all processors. */
  itkSetMacro(NumberOfThreads, int);
  itkGetConstMacro(NumberOfThreads, int);

  /** The detector pixels that must be rendered, a region of the detector's index grid (pixel (i, j) at index
   * (i, j)); an empty region (the default) means all. A registration that compares only some pixels (a collimator,
   * masks) renders their bounding box: the pixels inside hold the values of the whole DRR bit for bit, those
   * outside it 0 (LightFieldImageFilter, RayCastDRRImageFilter; a projector that ignores the window renders them).
   * A window that does not lie inside the detector is refused when rendering. */
  void
  SetRenderWindow(const ImageRegion<2> & window)
  {
    if (window != m_RenderWindow)
    {
      m_RenderWindow = window;
      this->Modified();
    }
  }
  const ImageRegion<2> &
  GetRenderWindow() const
  {
    return m_RenderWindow;
  }

  /** Render on the calling thread only (the paper's RC and LF). */
  itkSetMacro(Serial, bool);
  itkGetConstMacro(Serial, bool);
  itkBooleanMacro(Serial);

  /** Whether RenderPose() may render many poses at once, each on its own thread into its own buffer: the light
   * field can; a projector that renders through its pipeline (the ray caster) cannot, and DRRBatchImageSource then
   * renders one pose after the other through Update(). */
  virtual bool
  CanRenderPosesConcurrently() const
  {
    return false;
  }
  /** Throws unless `pose` can be rendered (the light field: inside its slab's range). A batch asks for every pose
   * before it renders any. */
  virtual void
  VerifyPose(const PoseType &) const
  {}
  /** Renders the DRR of `pose` into `buffer` (the detector's pixels, row after row) outside the pipeline, const and
   * thread-safe, what Update() renders for SetPose(pose) bit for bit; returns the rays that missed what the
   * projector samples. Only where CanRenderPosesConcurrently(). */
  virtual SizeValueType
  RenderPose(const PoseType &, OutputPixelType *) const
  {
    lfdrrExceptionMacro(this->GetNameOfClass() << " renders poses through Update() only");
  }
  /** Two numbers by which a batch orders its poses, so that neighbours in that order read the same data (the light
   * field: its focal cell). By default all poses are equal: the batch's own order. */
  virtual std::array<double, 2>
  GetRenderOrderKey(const PoseType &) const
  {
    return { { 0.0, 0.0 } };
  }

  /** Includes the geometry's and the transform's modification times. */
  ModifiedTimeType
  GetMTime() const override;

protected:
  DRRImageSource();
  ~DRRImageSource() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  /** Validates the geometry and gives the output the detector's grid. */
  void
  GenerateOutputInformation() override;

  /** A DRR is rendered whole: the request is always the whole detector, so that a new geometry (another detector
   * size) never inherits the previous request. */
  void
  EnlargeOutputRequestedRegion(DataObject * output) override
  {
    output->SetRequestedRegionToLargestPossibleRegion();
  }

  /** The inverse of the pose's motion, which moves the rays into the CT; nullptr for the identity. Throws when
   * the motion is not invertible. */
  typename TransformType::ConstPointer
  GetInverseMotion() const;
  /** The same for a pose vector (the inverse of the geometry's MakePoseTransform(pose)). */
  typename TransformType::ConstPointer
  GetInverseMotion(const PoseType & pose) const;

  /** The render window resolved: the whole detector where none is set; throws when it leaves the detector. */
  ImageRegion<2>
  GetPixelsToRender() const;

  /** The thread count to run with (NumberOfThreads resolved). */
  int
  GetThreadsToUse() const
  {
    return LightFieldDRRNumberOfThreads(m_NumberOfThreads);
  }

private:
  typename GeometryType::ConstPointer  m_Geometry;
  typename TransformType::ConstPointer m_Transform;
  bool                                 m_TransformMovesTheRays{ false }; //!< SetRayTransform: m_Transform is G^-1
  PoseType                             m_Pose{ { 0, 0, 0, 0, 0, 0 } };
  bool                                 m_PoseIsSet{ false };
  int                                  m_NumberOfThreads{ 0 };
  bool                                 m_Serial{ false };
  ImageRegion<2>                       m_RenderWindow; //!< empty: the whole detector
};

/** \class DRRProjectorFactory
 * \brief What an interpolator that stands for a DRR renderer offers DRRImageToImageMetric: the projector that
 * renders a whole DRR its way. ExactRayCastInterpolateImageFunction makes a RayCastDRRImageFilter of its image
 * with its HU settings, LightFieldInterpolateImageFunction a LightFieldImageFilter of its slab; so the
 * interpolator given to ImageRegistrationMethod chooses the renderer, and the metric just holds it.
 * \ingroup LightFieldDRR
 */
class DRRProjectorFactory
{
public:
  using ProjectorType = DRRImageSource<Image<float, 2>>;
  virtual ~DRRProjectorFactory() = default;
  /** A new projector of this interpolator's data (geometry, pose and threads left to the caller). `moving` is
   * the registration's moving image (the CT), which ImageRegistrationMethod has not yet given the interpolator
   * when the metric initialises; nullptr: the interpolator's own image. */
  virtual ProjectorType::Pointer
  CreateDRRProjector(const DataObject * moving) const = 0;
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkDRRImageSource.hxx"
#endif

#endif
