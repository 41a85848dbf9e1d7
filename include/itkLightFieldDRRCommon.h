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
#ifndef itkLightFieldDRRCommon_h
#define itkLightFieldDRRCommon_h

#include "LightFieldDRRExport.h"
#include "itkMacro.h"

#include <sstream>
#include <string>
#include <vector>

/** Throws an itk::ExceptionObject carrying the caller's file and line whose description is the message
 * alone: one line, no class name and object address (itkExceptionMacro's "ITK ERROR: Class(0x...)"), so that a
 * front end can show it to a user as it is, even where it quotes a file's bytes (control characters are escaped).
 * Usable in member and free functions. */
#define lfdrrExceptionMacro(x)                                                                                         \
  {                                                                                                                    \
    std::ostringstream lfdrrMessage;                                                                                   \
    lfdrrMessage << x;                                                                                                 \
    throw ::itk::ExceptionObject(                                                                                      \
      __FILE__, __LINE__, ::itk::EscapeControlCharacters(lfdrrMessage.str()), ITK_LOCATION);                           \
  }

namespace itk
{
/** The most threads any of the module's filters accepts. */
constexpr int LightFieldDRRMaximumNumberOfThreads = 1024;

/** The thread count the module's parallel kernels use for a requested one: 0 means every processor of the
 * machine; 1 to LightFieldDRRMaximumNumberOfThreads as given; anything else throws. The one place that
 * default is decided. */
LightFieldDRR_EXPORT int
LightFieldDRRNumberOfThreads(int requested);

/** The median of `values`: the middle one, or the mean of the two middle ones for an even count; NaN for none.
 * Linear time (nth_element). */
LightFieldDRR_EXPORT double
LightFieldDRRMedian(std::vector<double> values);

/** The bounds of the water attenuation mu_water (1/mm) of the HU -> mu conversion, which the front ends check and
 * print in their help. */
constexpr double LightFieldDRRMinimumWaterAttenuation = 1e-6;
constexpr double LightFieldDRRMaximumWaterAttenuation = 10.0;

/** Throws unless a thread count given by a user is from 1 to LightFieldDRRMaximumNumberOfThreads (0, "all",
 * is the default a user gets by giving none). */
LightFieldDRR_EXPORT void
LightFieldDRRVerifyThreadCount(int threads);

/** Rethrows an exception about a file as one line that names it: as it is when its description already begins
 * with "<path>:" (the module's own checks), else as "<path>: <what>: <its first line>" (ITK's IO). */
[[noreturn]] LightFieldDRR_EXPORT void
RethrowNamingFile(const ExceptionObject & e, const std::string & path, const std::string & what);

/** `text` with each control character (a line break, a tab, a NUL, DEL) written as a C escape (\n, \x01), so
 * that a message quoting a file's bytes stays one printable line. */
LightFieldDRR_EXPORT std::string
                     EscapeControlCharacters(const std::string & text);

/** `text` without leading and trailing white space. */
LightFieldDRR_EXPORT std::string
                     TrimWhitespace(const std::string & text);

/** The first non-empty line of an exception's description, trimmed: ITK's own descriptions span several lines,
 * a user is shown one. */
LightFieldDRR_EXPORT std::string
                     OneLineDescription(const std::string & description);
} // namespace itk

#endif
