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
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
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
    std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
    char absolute[4096];
    ASSERT_NE(realpath(dir.c_str(), absolute), nullptr);
    dir = absolute;
  }

  // Runs lfdrr in the folder; `prefix` goes before the executable (e.g. "ulimit -f 64;").
  Result
  Run(const std::string & args, const std::string & prefix = "") const
  {
    Result            r;
    const std::string out = dir + "/.stdout", err = dir + "/.stderr";
    const std::string cmd = std::string("cd '") + dir + "' && " + prefix + LFDRR_EXECUTABLE + " " + args + " >'" + out +
                            "' 2>'" + err + "' </dev/null";
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    r.out = ReadText(out);
    r.err = ReadText(err);
    std::remove(out.c_str());
    std::remove(err.c_str());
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
                const std::string & prefix = "") const
  {
    const auto before = Listing(dir);
    const auto r = Run(args, prefix);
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
