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
#ifndef lfdrrCommandLineTest_h
#define lfdrrCommandLineTest_h

// The fixture of the lfdrr command-line tests: a fresh folder per test, running lfdrr in it, and the check
// that a refused run exits 1 or 2 with one line naming the subject and the problem and leaves no file.
#include "lfdrrTestUtilities.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace lfdrr_test
{
struct Result
{
  int         status = -1;
  std::string out;
  std::string err;
};

inline std::string
ReadText(const std::string & path)
{
  std::ifstream     in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool
Exists(const std::string & path)
{
  std::ifstream in(path);
  return in.good();
}

inline std::set<std::string>
Listing(const std::string & dir)
{
  std::set<std::string> names;
  if (DIR * d = opendir(dir.c_str()))
  {
    while (dirent * e = readdir(d))
    {
      const std::string n = e->d_name;
      if (n != "." && n != "..")
      {
        names.insert(n);
      }
    }
    closedir(d);
  }
  return names;
}

// Splits the arguments of a test's command line into words, as a POSIX shell would, for the few forms the tests
// use: blanks separate words, '...' and "..." quote (and '' is an empty word). Anything else a shell would
// interpret (; | & < > ( ) $ ` \ * ? [, # or ~ starting a word) is refused with `problem`, so that no call
// site can mean more than its words.
inline bool
SplitArguments(const std::string & args, std::vector<std::string> & words, std::string & problem)
{
  std::string word;
  bool        inWord = false;
  for (std::size_t k = 0; k < args.size(); ++k)
  {
    const char c = args[k];
    if (c == ' ' || c == '\t' || c == '\n')
    {
      if (inWord)
      {
        words.push_back(word);
        word.clear();
        inWord = false;
      }
    }
    else if (c == '\'' || c == '"')
    {
      const std::size_t end = args.find(c, k + 1);
      if (end == std::string::npos)
      {
        problem = std::string("unterminated ") + c + " quote";
        return false;
      }
      const std::string quoted = args.substr(k + 1, end - k - 1);
      if (c == '"' && quoted.find_first_of("$`\\") != std::string::npos)
      {
        problem = "$, ` or \\ inside double quotes is shell syntax";
        return false;
      }
      word += quoted;
      inWord = true;
      k = end;
    }
    else if (std::string(";|&<>()$`\\*?[").find(c) != std::string::npos || (!inWord && (c == '#' || c == '~')))
    {
      problem = std::string("'") + c + "' is shell syntax; pass plain words";
      return false;
    }
    else
    {
      word += c;
      inWord = true;
    }
  }
  if (inWord)
  {
    words.push_back(word);
  }
  return true;
}

// A fresh folder per test, with the phantom and a geometry that fit each other.
class CommandLine : public ::testing::Test
{
protected:
  std::string dir;

  void
  SetUp() override
  {
    const auto * info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string  name = std::string(info->test_suite_name()) + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir = OutputDir() + "/cli_" + name;
    std::error_code error;
    std::filesystem::remove_all(dir, error);
    std::filesystem::create_directories(dir, error);
    char absolute[4096];
    ASSERT_NE(realpath(dir.c_str(), absolute), nullptr);
    dir = absolute;
  }

  // Runs lfdrr in the folder with `args`, split into words by SplitArguments (no shell), and `options` (a file-size
  // limit, another user, a watchdog, environment variables, a launcher such as xvfb-run); its input is /dev/null unless
  // options.stdinPath names a file.
  Result
  Run(const std::string & args, const RunOptions & options = {}) const
  {
    std::vector<std::string> words;
    std::string              problem;
    if (!SplitArguments(args, words, problem))
    {
      ADD_FAILURE() << "Run(\"" << args << "\"): " << problem;
      return {};
    }
    return RunWords(words, options);
  }

  // Runs lfdrr in the folder with these arguments, each one word whatever it holds (spaces, quotes, newlines).
  Result
  RunWords(const std::vector<std::string> & words, const RunOptions & options = {}) const
  {
    Result                   r;
    std::vector<std::string> argv{ LFDRR_EXECUTABLE };
    argv.insert(argv.end(), words.begin(), words.end());
    RunOptions how = options;
    how.directory = dir;
    how.stdoutPath = dir + "/.stdout";
    how.stderrPath = dir + "/.stderr";
    r.status = RunProgram(argv, how);
    r.out = ReadText(how.stdoutPath);
    r.err = ReadText(how.stderrPath);
    std::remove(how.stdoutPath.c_str());
    std::remove(how.stderrPath.c_str());
    return r;
  }

  void
  MakePhantomAndGeometry() const
  {
    ASSERT_EQ(Run("phantom --size 48 -o ct.mha").status, 0);
    ASSERT_EQ(
      Run("geometry --sad 1000 --sid 1500 --gantry 0 --detector 32x24 --spacing 8 --ct ct.mha -o g.json").status, 0);
  }

  // The run fails with status 1 or 2, one line on stderr naming `subject` and saying `problem`, and leaves the
  // folder as it was.
  void
  ExpectRefused(const std::string & args, const std::string & subject, const std::string & problem,
                const RunOptions & options = {}) const
  {
    const auto before = Listing(dir);
    const auto r = Run(args, options);
    EXPECT_TRUE(r.status == 1 || r.status == 2) << args << " exited " << r.status;
    EXPECT_NE(r.err.find(subject), std::string::npos) << args << " -> " << r.err;
    EXPECT_NE(r.err.find(problem), std::string::npos) << args << " -> " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(Listing(dir), before) << args << " left a file behind";
  }

  // A hand-written MetaImage, so that its header can say anything.
  void
  WriteMHA(const std::string & name, const std::string & header, const std::vector<float> & data) const
  {
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f << header << "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    f.write(reinterpret_cast<const char *>(data.data()), data.size() * sizeof(float));
  }
};
} // namespace lfdrr_test

#endif
