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
#ifndef itkSimilarityMeasure_h
#define itkSimilarityMeasure_h

#include "LightFieldDRRExport.h"
#include "itkObject.h"
#include "itkObjectFactory.h"

#include <limits>
#include <string>
#include <vector>

namespace itk
{
/** \class SimilarityMeasure
 * \brief One similarity of a radiograph a and a DRR b, negated (smaller is better, as ITK's optimisers
 * minimise): the strategy DRRImageToImageMetric compares with.
 *
 * A measure is told the radiograph once (SetRadiograph: its pixels, row after row, and the pixels that count),
 * keeps what does not change with the DRR, and then Evaluate()s DRRs of the radiograph's size, from any number
 * of threads at once (Evaluate is const and changes nothing).
 *
 * Measures are registered by name, the name users type (`--metric cc`): the built-in ones are
 * CorrelationCoefficientMeasure ("cc"), MutualInformationMeasure ("mi") and GradientCorrelationMeasure ("gc").
 * A new measure is one class (one file pair) and one line: its entry in the built-in list of
 * itkSimilarityMeasure.cxx, or a call of RegisterMeasure() by the program that brings it.
 *
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT SimilarityMeasure : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SimilarityMeasure);

  using Self = SimilarityMeasure;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  itkTypeMacro(SimilarityMeasure, Object);

  /** Makes a new measure of one kind. */
  using Creator = Pointer (*)();

  /** Adds a measure under `name` (lower case, what users type), with a few words of description for help
   * texts; a name given twice keeps the first. Returns whether it was added. Thread-safe. */
  static bool
  RegisterMeasure(const std::string & name, const std::string & description, Creator creator);
  /** A new measure of the kind registered as `name`; throws naming the registered ones for another name. */
  static Pointer
  Create(const std::string & name);
  /** Whether `name` is registered. */
  static bool
  IsRegistered(const std::string & name);
  /** The registered names, the built-in ones first ("cc", "mi", "gc"), then in the order registered. */
  static std::vector<std::string>
  GetRegisteredNames();
  /** The description a measure was registered with. */
  static std::string
  GetDescription(const std::string & name);

  /** The name it was created under (Create()). */
  itkGetStringMacro(Name);

  /** The radiograph a (width x height pixels, row after row) and the pixels that count: used[k] != 0 (nullptr:
   * every pixel). The arrays must outlive the evaluations. Throws with one line if the measure cannot compare
   * them (too few pixels). */
  virtual void
  SetRadiograph(const float * a, std::size_t width, std::size_t height, const unsigned char * used);

  /** The negated similarity of the radiograph and the DRR b (the radiograph's size); [bLow, bHigh] is the range
   * of the DRR's values, for measures that bin them. Thread-safe. */
  virtual double
  Evaluate(const float * b, double bLow, double bHigh) const = 0;

  /** The largest value Evaluate() can return (its value for unrelated images), for the penalty's wall. */
  virtual double
  GetSupremum() const = 0;

  /** The similarity (not negated) below which a registration's fit is weak: the DRR at the answer hardly matches
   * the radiograph (RegistrationResult::Status::Weak). NaN, no level, unless a measure states one. */
  virtual double
  GetWeakSimilarity() const
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  /** The pixels Evaluate() compares (those used; GC: those whose 3 x 3 neighbourhood is used). */
  virtual SizeValueType
  GetNumberOfComparedPixels() const;

  /** Whether the measure needs the images' rows (GC's derivatives), not only their pixels. */
  virtual bool
  NeedsRows() const
  {
    return false;
  }

  /** The bins of each axis of a joint histogram, for the measures that bin values (MI). */
  itkSetClampMacro(NumberOfHistogramBins, unsigned int, 4, 1024);
  itkGetConstMacro(NumberOfHistogramBins, unsigned int);

protected:
  SimilarityMeasure() = default;
  ~SimilarityMeasure() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  const float *         m_Radiograph{ nullptr };
  std::size_t           m_Width{ 0 };
  std::size_t           m_Height{ 0 };
  const unsigned char * m_Used{ nullptr };
  std::size_t           m_NumberOfUsedPixels{ 0 };

private:
  std::string  m_Name;
  unsigned int m_NumberOfHistogramBins{ 32 };
};
} // namespace itk

#endif
