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
#ifndef itkDRRBatchImageSource_h
#define itkDRRBatchImageSource_h

#include "LightFieldDRRExport.h"
#include "itkDRRImageSource.h"
#include "itkImageSource.h"

#include <string>
#include <vector>

namespace itk
{
/** \class DRRBatchImageSource
 * \brief DRRs of many poses in one call: a 3-D image whose slice k is the DRR of pose k, bit for bit what the
 * projector renders for SetPose(pose k) alone.
 *
 * The projector (any DRRImageSource: a LightFieldImageFilter or a RayCastDRRImageFilter, with its input, geometry
 * and thread count set) renders every pose. One that CanRenderPosesConcurrently() (the light field) renders one
 * pose per thread (DRRImageSource::RenderPose, each DRR serially, so the thread count changes no pixel), straight
 * into the stack, in its GetRenderOrderKey() order: no pipeline update, no copy; other projectors render the poses
 * one after another, each in parallel. The memory of the peak (the stack and the copies its
 * caller holds: GetRequiredBytes) is checked before anything is allocated; every pose is checked
 * before any is rendered (DRRImageSource::VerifyPose: a light field's against its slab's range).
 * Slices have the detector's grid (spacing su, sv; the third axis 1, the pose index). ProgressEvents per pose.
 *
 * Training sets for learning-based registration, pose sweeps, sensitivity studies: DiffDRR's use, on the CPU.
 *
 * \sa LightFieldImageFilter, RayCastDRRImageFilter
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT DRRBatchImageSource : public ImageSource<Image<float, 3>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(DRRBatchImageSource);

  using Self = DRRBatchImageSource;
  using Superclass = ImageSource<Image<float, 3>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(DRRBatchImageSource, ImageSource);

  using ProjectorType = DRRImageSource<Image<float, 2>>;
  using PoseType = ProjectionGeometry::PoseType;
  using OutputImageType = Image<float, 3>;

  /** The renderer, configured (input, geometry, threads). Required. */
  itkSetObjectMacro(Projector, ProjectorType);
  itkGetModifiableObjectMacro(Projector, ProjectorType);

  void
  SetPoses(const std::vector<PoseType> & poses)
  {
    m_Poses = poses;
    this->Modified();
  }
  const std::vector<PoseType> &
  GetPoses() const
  {
    return m_Poses;
  }

  /** How many copies of the whole stack the caller will hold beside it at once: 0 (the default) for one that
   * reads the output in place (Python's array does); AtomicFileWriter::ReadBackCopies for one that writes it to a
   * file (the file is read back whole to check it). Counted by the memory check. */
  itkSetMacro(StackCopies, unsigned int);
  itkGetConstMacro(StackCopies, unsigned int);
  /** The memory the check allows (bytes); 0 (the default): what the system can give now (MemAvailable). */
  itkSetMacro(MemoryLimit, double);
  itkGetConstMacro(MemoryLimit, double);
  /** The bytes the batch needs at its peak: the stack, StackCopies more, the projector's one DRR and the pose
   * order (per pose: the pose and its place in the order). Update() refuses, before allocating anything, when
   * this exceeds the limit. */
  double
  GetRequiredBytes() const;

  /** The last Update()'s rendering alone (s), without the allocation and the checks. */
  itkGetConstMacro(RenderSeconds, double);
  /** The last Update()'s allocation of the stack (s), its pages faulted in (in parallel, on huge pages where the
   * system gives them). */
  itkGetConstMacro(AllocationSeconds, double);
  /** Pixels of the last Update() whose rays left a light slab (0 for ray casts). */
  itkGetConstMacro(NumberOfRaysOutside, SizeValueType);

  /** Poses from a CSV file, one "tx,ty,tz,rx,ry,rz" per line (mm, degrees); a first line that is not numbers is
   * a header; blank lines are skipped. Throws, naming the file and line, for a missing or unreadable file, a
   * line of other than six finite numbers, or no pose. */
  static std::vector<PoseType>
  ReadPoses(const std::string & fileName);

protected:
  DRRBatchImageSource() = default;
  ~DRRBatchImageSource() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateOutputInformation() override;
  void
  GenerateData() override;

private:
  ProjectorType::Pointer m_Projector;
  std::vector<PoseType>  m_Poses;
  double                 m_RenderSeconds{ 0.0 };
  double                 m_AllocationSeconds{ 0.0 };
  SizeValueType          m_NumberOfRaysOutside{ 0 };
  unsigned int           m_StackCopies{ 0 };
  double                 m_MemoryLimit{ 0.0 };
};
} // namespace itk

#endif
