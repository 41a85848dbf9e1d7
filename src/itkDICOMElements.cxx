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
#include "itkDICOMElements.h"

#include "gdcmDicts.h"
#include "gdcmGlobal.h"
#include "gdcmSequenceOfItems.h"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace itk
{
std::string
DICOMElements::Decimal(double v)
{
  if (std::abs(v) < 1e-14)
  {
    v = 0.0;
  }
  char text[64];
  for (int digits = 15; digits > 0; --digits)
  {
    std::snprintf(text, sizeof(text), "%.*g", digits, v);
    if (std::string(text).size() <= 16)
    {
      break;
    }
  }
  return text;
}

std::string
DICOMElements::Decimals(std::initializer_list<double> values)
{
  std::string out;
  for (double v : values)
  {
    out += (out.empty() ? "" : "\\") + Decimal(v);
  }
  return out;
}

std::string
DICOMElements::Now(const char * format)
{
  char              text[32];
  const std::time_t t = std::time(nullptr);
  std::tm           parts{};
  gmtime_r(&t, &parts);
  std::strftime(text, sizeof(text), format, &parts);
  return text;
}

void
DICOMElements::Put(gdcm::DataSet & ds, const gdcm::Tag & tag, std::string value)
{
  const gdcm::DictEntry & entry = gdcm::Global::GetInstance().GetDicts().GetDictEntry(tag);
  gdcm::DataElement       element(tag);
  element.SetVR(entry.GetVR());
  if (value.size() % 2 != 0)
  {
    value += entry.GetVR() == gdcm::VR::UI ? '\0' : ' ';
  }
  element.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(element);
}

void
DICOMElements::PutSequence(gdcm::DataSet & ds, const gdcm::Tag & tag, const std::vector<gdcm::DataSet> & items)
{
  gdcm::SmartPointer<gdcm::SequenceOfItems> sequence = new gdcm::SequenceOfItems();
  sequence->SetLengthToUndefined();
  for (const auto & nested : items)
  {
    gdcm::Item item;
    item.SetVLToUndefined();
    item.SetNestedDataSet(nested);
    sequence->AddItem(item);
  }
  gdcm::DataElement element(tag);
  element.SetVR(gdcm::VR::SQ);
  element.SetValue(*sequence);
  element.SetVLToUndefined();
  ds.Replace(element);
}

std::string
DICOMElements::Text(const gdcm::DataSet & ds, const gdcm::Tag & tag)
{
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty())
  {
    return {};
  }
  const gdcm::ByteValue * bytes = ds.GetDataElement(tag).GetByteValue();
  if (!bytes)
  {
    return {};
  }
  std::string s(bytes->GetPointer(), bytes->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  return s;
}

std::vector<gdcm::DataSet>
DICOMElements::Items(const gdcm::DataSet & ds, const gdcm::Tag & tag)
{
  std::vector<gdcm::DataSet> items;
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty())
  {
    return items;
  }
  const gdcm::SmartPointer<gdcm::SequenceOfItems> sequence = ds.GetDataElement(tag).GetValueAsSQ();
  if (sequence)
  {
    for (gdcm::SequenceOfItems::SizeType k = 1; k <= sequence->GetNumberOfItems(); ++k)
    {
      items.push_back(sequence->GetItem(k).GetNestedDataSet());
    }
  }
  return items;
}
} // namespace itk
