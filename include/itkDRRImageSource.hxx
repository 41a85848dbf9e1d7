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
#ifndef itkDRRImageSource_hxx
#define itkDRRImageSource_hxx

#include "itkDRRImageSource.h"

namespace itk
{
template <typename TOutputImage>
DRRImageSource<TOutputImage>::DRRImageSource()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TOutputImage>
void
DRRImageSource<TOutputImage>::SetTransform(const TransformType * transform)
{
  if (transform != m_Transform || m_PoseIsSet || m_TransformMovesTheRays)
  {
    m_Transform = transform;
    m_TransformMovesTheRays = false;
    m_PoseIsSet = false;
    this->Modified();
  }
}

template <typename TOutputImage>
void
DRRImageSource<TOutputImage>::SetRayTransform(const TransformType * transform)
{
  if (transform != m_Transform || m_PoseIsSet || !m_TransformMovesTheRays)
  {
    m_Transform = transform;
    m_TransformMovesTheRays = true;
    m_PoseIsSet = false;
    this->Modified();
  }
}

template <typename TOutputImage>
void
DRRImageSource<TOutputImage>::SetPose(const PoseType & pose)
{
  if (!m_PoseIsSet || pose != m_Pose)
  {
    m_Pose = pose;
    m_PoseIsSet = true;
    m_Transform = nullptr;
    m_TransformMovesTheRays = false;
    this->Modified();
  }
}

template <typename TOutputImage>
bool
DRRImageSource<TOutputImage>::GetPose(PoseType & pose) const
{
  if (m_PoseIsSet)
  {
    pose = m_Pose;
  }
  return m_PoseIsSet;
}

template <typename TOutputImage>
ModifiedTimeType
DRRImageSource<TOutputImage>::GetMTime() const
{
  ModifiedTimeType t = Superclass::GetMTime();
  if (m_Geometry)
  {
    t = std::max(t, m_Geometry->GetMTime());
  }
  if (m_Transform)
  {
    t = std::max(t, m_Transform->GetMTime());
  }
  return t;
}

template <typename TOutputImage>
void
DRRImageSource<TOutputImage>::GenerateOutputInformation()
{
  if (!m_Geometry)
  {
    lfdrrExceptionMacro("no projection geometry is set");
  }
  m_Geometry->Validate();
  m_Geometry->SetDetectorGridOf(this->GetOutput());
}

template <typename TOutputImage>
ImageRegion<2>
DRRImageSource<TOutputImage>::GetPixelsToRender() const
{
  const auto &         size = m_Geometry->GetDetectorSize();
  const ImageRegion<2> detector({ { 0, 0 } }, { { size[0], size[1] } });
  if (m_RenderWindow.GetNumberOfPixels() == 0)
  {
    return detector;
  }
  if (!detector.IsInside(m_RenderWindow))
  {
    lfdrrExceptionMacro("the render window " << m_RenderWindow.GetIndex() << " + " << m_RenderWindow.GetSize()
                                             << " does not lie inside the " << size[0] << "x" << size[1]
                                             << " detector");
  }
  return m_RenderWindow;
}

template <typename TOutputImage>
auto
DRRImageSource<TOutputImage>::GetInverseMotion() const -> typename TransformType::ConstPointer
{
  if (m_PoseIsSet)
  {
    return this->GetInverseMotion(m_Pose);
  }
  typename TransformType::ConstPointer motion = m_Transform;
  if (!motion || m_TransformMovesTheRays)
  {
    return motion;
  }
  typename TransformType::ConstPointer inverse = motion->GetInverseTransform().GetPointer();
  if (!inverse)
  {
    lfdrrExceptionMacro("the pose transform is not invertible");
  }
  return inverse;
}

template <typename TOutputImage>
auto
DRRImageSource<TOutputImage>::GetInverseMotion(const PoseType & pose) const -> typename TransformType::ConstPointer
{
  if (!m_Geometry)
  {
    lfdrrExceptionMacro("the DRR needs a projection geometry");
  }
  typename TransformType::ConstPointer inverse =
    m_Geometry->MakePoseTransform(pose)->GetInverseTransform().GetPointer();
  if (!inverse)
  {
    lfdrrExceptionMacro("the pose transform is not invertible");
  }
  return inverse;
}

template <typename TOutputImage>
void
DRRImageSource<TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Geometry);
  itkPrintSelfObjectMacro(Transform);
  os << indent << "Pose: ";
  if (m_PoseIsSet)
  {
    os << m_Pose[0] << " " << m_Pose[1] << " " << m_Pose[2] << " " << m_Pose[3] << " " << m_Pose[4] << " " << m_Pose[5]
       << std::endl;
  }
  else
  {
    os << "(none: the transform)" << std::endl;
  }
  os << indent << "TransformMovesTheRays: " << (m_TransformMovesTheRays ? "On" : "Off") << std::endl;
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << std::endl;
  os << indent << "Serial: " << (m_Serial ? "On" : "Off") << std::endl;
  os << indent << "RenderWindow: " << m_RenderWindow.GetIndex() << " + " << m_RenderWindow.GetSize() << std::endl;
}
} // namespace itk

#endif
