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
#ifndef itkTrackingStream_h
#define itkTrackingStream_h

#include "LightFieldDRRExport.h"

#include <istream>
#include <string>
#include <vector>

namespace itk
{
/** \class TrackingStream
 * \brief The rule of a stream of frame sets (`lfdrr track --stream`): how an imaging system hands a tracker its
 * frames as they are acquired.
 *
 * One line per frame set: the frame file of each view, in the views' order, separated by a tab character (a path
 * may hold spaces, not a tab or a line break); one path per line with one view. A line ends at '\n' ("\r\n" too:
 * the '\r' is dropped); an empty line is no frame set and is skipped, so that a system may send one to keep the
 * pipe alive. Paths are taken as they are (no quoting, no trimming). ReadFrameSet() reads the next frame set of
 * a stream, ParseLine() splits one line (for a host that reads its lines itself).
 *
 * \sa RegistrationTracker
 * \ingroup LightFieldDRR
 */
class LightFieldDRR_EXPORT TrackingStream
{
public:
  /** What separates a line's paths. */
  static constexpr char Separator = '\t';

  /** The paths of one line (without its '\n'; a final '\r' dropped) for `views` views; `frameSet` (0-based) and
   * `line` (1-based) name it in errors. Throws one line ("frame set 3 (line 4 of the stream): ..."): not one path
   * per view, an empty path, or a NUL byte. An empty line gives no paths (skipped, not an error). */
  static std::vector<std::string>
  ParseLine(std::string line, unsigned int views, unsigned int frameSet, unsigned int lineNumber);

  /** Reads lines of `in` up to the next frame set (empty lines skipped), its paths into `paths`; `lineNumber`
   * counts the lines read (start at 0). False at the end of the input (a last line without '\n' counts). Throws as
   * ParseLine, or where the input cannot be read. */
  static bool
  ReadFrameSet(std::istream & in, unsigned int views, unsigned int frameSet, unsigned int & lineNumber,
               std::vector<std::string> & paths);
};
} // namespace itk

#endif
