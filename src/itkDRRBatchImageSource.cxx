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
#include "itkDRRBatchImageSource.h"
#include "itkImageFileChecks.h"
#include "itkLightFieldDRRCommon.h"
#include "itkLightFieldDRRMemory.h"
#include "itkLightFieldImageFilter.h"
#include "itkLightSlab.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <omp.h>
#include <sys/stat.h>

namespace itk
{
namespace
{
[[noreturn]] void
ThrowAborted()
{
  ProcessAborted e(__FILE__, __LINE__);
  e.SetDescription("rendering the DRRs was stopped");
  throw e;
}
} // namespace

std::vector<DRRBatchImageSource::PoseType>
DRRBatchImageSource::ReadPoses(const std::string & fileName)
{
  // stat, not open, first (a FIFO would block the open); then at most MaximumPoseFileBytes are read.
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    lfdrrExceptionMacro(fileName << ": cannot read the poses (no such file, or not readable)");
  }
  ImageFileChecks::CheckRegularFile(fileName, "pose file");
  std::istringstream    in(ImageFileChecks::ReadTextFile(fileName, "pose file", ImageFileChecks::MaximumPoseFileBytes));
  std::vector<PoseType> poses;
  std::string           line;
  for (std::size_t number = 1; std::getline(in, line); ++number)
  {
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0)
    {
      line.erase(0, 3); // a UTF-8 byte-order mark, which spreadsheets write
    }
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (line.size() > ImageFileChecks::MaximumPoseLineBytes)
    {
      lfdrrExceptionMacro(fileName << ": line " << number << " is longer than " << ImageFileChecks::MaximumPoseLineBytes
                                   << " characters: \"" << ImageFileChecks::Excerpt(line) << "\"");
    }
    if (line.find_first_not_of(" \t") == std::string::npos)
    {
      continue;
    }
    std::vector<double> values;
    std::stringstream   cells(line);
    bool                numbers = true;
    for (std::string cell; std::getline(cells, cell, ',');)
    {
      const auto   first = cell.find_first_not_of(" \t");
      const auto   last = cell.find_last_not_of(" \t");
      std::string  text = first == std::string::npos ? std::string() : cell.substr(first, last - first + 1);
      char *       end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      numbers = numbers && !text.empty() && *end == '\0';
      values.push_back(v);
    }
    if (!numbers && number == 1 && poses.empty())
    {
      continue; // the header
    }
    if (!numbers || values.size() != 6)
    {
      lfdrrExceptionMacro(fileName << ": line " << number << ": expected six numbers tx,ty,tz,rx,ry,rz, not \""
                                   << ImageFileChecks::Excerpt(line) << "\"");
    }
    PoseType pose;
    for (int k = 0; k < 6; ++k)
    {
      if (!std::isfinite(values[k]))
      {
        lfdrrExceptionMacro(fileName << ": line " << number << ": the values must be finite");
      }
      pose[k] = values[k];
    }
    if (poses.size() == ImageFileChecks::MaximumNumberOfPoses)
    {
      lfdrrExceptionMacro(fileName << ": more than " << ImageFileChecks::MaximumNumberOfPoses << " poses");
    }
    poses.push_back(pose);
  }
  if (poses.empty())
  {
    lfdrrExceptionMacro(fileName << ": no pose in the file");
  }
  return poses;
}

void
DRRBatchImageSource::GenerateOutputInformation()
{
  if (!m_Projector || !m_Projector->GetGeometry())
  {
    lfdrrExceptionMacro("the batch needs a projector with its geometry");
  }
  if (m_Poses.empty())
  {
    lfdrrExceptionMacro("the batch needs at least one pose");
  }
  const ProjectionGeometry & g = *m_Projector->GetGeometry();
  g.Validate();
  auto slice = Image<float, 2>::New();
  g.SetDetectorGridOf(slice.GetPointer());
  OutputImageType *            output = this->GetOutput();
  OutputImageType::SizeType    size{ { g.GetDetectorSize()[0], g.GetDetectorSize()[1], m_Poses.size() } };
  OutputImageType::SpacingType spacing;
  OutputImageType::PointType   origin;
  for (int d = 0; d < 2; ++d)
  {
    spacing[d] = slice->GetSpacing()[d];
    origin[d] = slice->GetOrigin()[d];
  }
  spacing[2] = 1.0;
  origin[2] = 0.0;
  output->SetLargestPossibleRegion(OutputImageType::RegionType(size));
  output->SetSpacing(spacing);
  output->SetOrigin(origin);
}

double
DRRBatchImageSource::GetRequiredBytes() const
{
  if (!m_Projector || !m_Projector->GetGeometry())
  {
    return 0.0;
  }
  const auto & detector = m_Projector->GetGeometry()->GetDetectorSize();
  const double drr = sizeof(float) * static_cast<double>(detector[0]) * static_cast<double>(detector[1]);
  const double perPose = sizeof(PoseType) + sizeof(std::pair<std::array<double, 2>, long long>);
  const double poses = static_cast<double>(m_Poses.size());
  return drr * poses * (1.0 + m_StackCopies) + drr + perPose * poses;
}

void
DRRBatchImageSource::GenerateData()
{
  const ProjectionGeometry & g = *m_Projector->GetGeometry();
  const SizeValueType        pixels = g.GetDetectorSize()[0] * g.GetDetectorSize()[1];
  const double               bytes = this->GetRequiredBytes();
  const double available = m_MemoryLimit > 0.0 ? m_MemoryLimit : static_cast<double>(LightSlab::AvailableMemory());
  if (available > 0.0 && bytes > available)
  {
    lfdrrExceptionMacro(
      "the stack of " << m_Poses.size() << " DRRs of " << g.GetDetectorSize()[0] << "x" << g.GetDetectorSize()[1]
                      << " needs " << std::llround(bytes / 1048576.0) << " MiB at its peak"
                      << (m_StackCopies ? " (with " + std::to_string(m_StackCopies) + " copy to write and check it)"
                                        : std::string())
                      << ", more than the " << std::llround(available / 1048576.0) << " MiB available");
  }
  const ProjectorType * projector = m_Projector;
  for (std::size_t k = 0; k < m_Poses.size(); ++k)
  {
    try
    {
      projector->VerifyPose(m_Poses[k]);
    }
    catch (const ExceptionObject & e)
    {
      lfdrrExceptionMacro("pose " << k + 1 << ": " << e.GetDescription());
    }
  }
  const auto        allocation = std::chrono::steady_clock::now();
  OutputImageType * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  float *    stack = output->GetBufferPointer();
  const auto values = static_cast<long long>(pixels * m_Poses.size());
  const int  threads = LightFieldDRRNumberOfThreads(m_Projector->GetNumberOfThreads());
  // The stack's pages are faulted in here, on huge pages where the system gives them: a 4 KiB page fault per
  // 1024 pixels costs more than a light-field DRR renders in, and belongs to the allocation, not the rendering.
  AdviseHugePages(stack, static_cast<std::size_t>(values) * sizeof(float));
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long block = 0; block < (values + 65535) / 65536; ++block)
  {
    std::fill(stack + block * 65536, stack + std::min(values, (block + 1) * 65536), 0.0f);
  }
  m_AllocationSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - allocation).count();
  const auto start = std::chrono::steady_clock::now();
  const auto n = static_cast<long long>(m_Poses.size());
  if (projector->CanRenderPosesConcurrently())
  {
    // One pose per thread, each DRR serial: a pixel does not depend on the thread count. Rendered in the
    // projector's order (the light field: its focal cells, row by row, each row the other way): the next pose
    // reads mostly the same data, from the caches (random poses otherwise read each DRR's ~4 focal images of
    // the slab from memory).
    std::vector<std::pair<std::array<double, 2>, long long>> order(m_Poses.size());
    for (std::size_t k = 0; k < m_Poses.size(); ++k)
    {
      order[k] = { projector->GetRenderOrderKey(m_Poses[k]), static_cast<long long>(k) };
    }
    std::sort(order.begin(), order.end());
    std::atomic<long long> done{ 0 };
    std::atomic<long long> outside{ 0 };
    std::atomic<bool>      failed{ false };
    std::atomic<bool>      aborted{ false };
    std::string            error;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long i = 0; i < n; ++i)
    {
      if (failed || aborted.load(std::memory_order_relaxed))
      {
        continue;
      }
      const long long k = order[i].second;
      try
      {
        outside += static_cast<long long>(projector->RenderPose(m_Poses[k], stack + k * pixels));
      }
      catch (const ExceptionObject & e)
      {
#pragma omp critical(lfdrrBatchError)
        {
          if (!failed.exchange(true))
          {
            error = e.GetDescription();
          }
        }
      }
      const long long finished = ++done;
      if (omp_get_thread_num() == 0 && finished % 64 == 0)
      {
        this->UpdateProgress(static_cast<float>(finished) / static_cast<float>(n));
        aborted = this->GetAbortGenerateData(); // thread 0 is the caller, where an observer may ask
      }
    }
    if (aborted)
    {
      ThrowAborted();
    }
    if (failed)
    {
      lfdrrExceptionMacro(error);
    }
    m_NumberOfRaysOutside = static_cast<SizeValueType>(outside);
  }
  else
  {
    m_NumberOfRaysOutside = 0;
    for (long long k = 0; k < n; ++k)
    {
      m_Projector->SetPose(m_Poses[k]);
      m_Projector->Update();
      std::memcpy(stack + k * pixels, m_Projector->GetOutput()->GetBufferPointer(), pixels * sizeof(float));
      this->UpdateProgress(static_cast<float>(k + 1) / static_cast<float>(n));
      if (this->GetAbortGenerateData())
      {
        ThrowAborted();
      }
    }
  }
  m_RenderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  this->UpdateProgress(1.0f);
}

void
DRRBatchImageSource::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  itkPrintSelfObjectMacro(Projector);
  os << indent << "Poses: " << m_Poses.size() << std::endl;
  os << indent << "AllocationSeconds: " << m_AllocationSeconds << std::endl;
  os << indent << "RenderSeconds: " << m_RenderSeconds << std::endl;
  os << indent << "NumberOfRaysOutside: " << m_NumberOfRaysOutside << std::endl;
  os << indent << "StackCopies: " << m_StackCopies << std::endl;
  os << indent << "MemoryLimit: " << m_MemoryLimit << std::endl;
}
} // namespace itk
