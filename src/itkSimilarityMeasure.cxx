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
#include "itkSimilarityMeasure.h"
#include "itkCorrelationCoefficientMeasure.h"
#include "itkGradientCorrelationMeasure.h"
#include "itkLightFieldDRRCommon.h"
#include "itkMutualInformationMeasure.h"
#include "itkPatchGradientCorrelationMeasure.h"

#include <mutex>
#include <utility>

namespace itk
{
namespace
{
struct Entry
{
  std::string                name;
  std::string                description;
  SimilarityMeasure::Creator creator;
};

template <typename TMeasure>
SimilarityMeasure::Pointer
Make()
{
  return TMeasure::New().GetPointer();
}

// The registry: the built-in measures, one line each, then those registered at run time.
std::vector<Entry> &
Registry()
{
  static std::vector<Entry> entries = {
    { "cc", "correlation coefficient", &Make<CorrelationCoefficientMeasure> },
    { "mi", "mutual information", &Make<MutualInformationMeasure> },
    { "gc", "gradient correlation", &Make<GradientCorrelationMeasure> },
    { "pgc",
      "gradient correlation per patch, trimmed mean (a bone through moved tissue)",
      &Make<PatchGradientCorrelationMeasure> },
  };
  return entries;
}

std::mutex &
RegistryMutex()
{
  static std::mutex mutex;
  return mutex;
}

const Entry *
Find(const std::string & name)
{
  for (const auto & entry : Registry())
  {
    if (entry.name == name)
    {
      return &entry;
    }
  }
  return nullptr;
}
} // namespace

bool
SimilarityMeasure::RegisterMeasure(const std::string & name, const std::string & description, Creator creator)
{
  if (name.empty() || !creator)
  {
    lfdrrExceptionMacro("a similarity measure needs a name and a way to make it");
  }
  const std::lock_guard<std::mutex> lock(RegistryMutex());
  if (Find(name))
  {
    return false;
  }
  Registry().push_back({ name, description, creator });
  return true;
}

SimilarityMeasure::Pointer
SimilarityMeasure::Create(const std::string & name)
{
  Creator creator = nullptr;
  {
    const std::lock_guard<std::mutex> lock(RegistryMutex());
    if (const Entry * entry = Find(name))
    {
      creator = entry->creator;
    }
  }
  if (!creator)
  {
    const auto  names = GetRegisteredNames();
    std::string known;
    for (std::size_t k = 0; k < names.size(); ++k)
    {
      known += (k == 0 ? "'" : k + 1 == names.size() ? " or '" : ", '") + names[k] + "'";
    }
    lfdrrExceptionMacro("the similarity metric must be " << known << ", not '" << name << "'");
  }
  Pointer measure = creator();
  measure->m_Name = name;
  return measure;
}

bool
SimilarityMeasure::IsRegistered(const std::string & name)
{
  const std::lock_guard<std::mutex> lock(RegistryMutex());
  return Find(name) != nullptr;
}

std::vector<std::string>
SimilarityMeasure::GetRegisteredNames()
{
  const std::lock_guard<std::mutex> lock(RegistryMutex());
  std::vector<std::string>          names;
  for (const auto & entry : Registry())
  {
    names.push_back(entry.name);
  }
  return names;
}

std::string
SimilarityMeasure::GetDescription(const std::string & name)
{
  const std::lock_guard<std::mutex> lock(RegistryMutex());
  const Entry *                     entry = Find(name);
  return entry ? entry->description : std::string();
}

void
SimilarityMeasure::SetRadiograph(const float * a, std::size_t width, std::size_t height, const unsigned char * used)
{
  m_Radiograph = a;
  m_Width = width;
  m_Height = height;
  m_Used = used;
  m_NumberOfUsedPixels = width * height;
  if (used)
  {
    m_NumberOfUsedPixels = 0;
    for (std::size_t k = 0; k < width * height; ++k)
    {
      m_NumberOfUsedPixels += used[k] != 0;
    }
  }
  if (m_NumberOfUsedPixels == 0)
  {
    lfdrrExceptionMacro("the " << this->GetNameOfClass() << " needs a pixel to compare; there is none");
  }
  this->Modified();
}

SizeValueType
SimilarityMeasure::GetNumberOfComparedPixels() const
{
  return static_cast<SizeValueType>(m_NumberOfUsedPixels);
}

void
SimilarityMeasure::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Name: " << m_Name << std::endl;
  os << indent << "Radiograph: " << m_Width << "x" << m_Height << (m_Used ? ", masked" : "") << std::endl;
  os << indent << "NumberOfUsedPixels: " << m_NumberOfUsedPixels << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
}
} // namespace itk
