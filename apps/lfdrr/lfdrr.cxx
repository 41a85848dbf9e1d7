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
// lfdrr: the LightFieldDRR command-line tool. Each subcommand lives in its own lfdrr<Name>Command.cxx.
#include "lfdrrCommon.h"
#include "lfdrrPictures.h"

#include <iostream>

int
main(int argc, char * argv[])
{
  CLI::App app{ "lfdrr: fast digitally reconstructed radiographs (exact Siddon-Jacobs ray casting and light "
                "fields) for 2D-3D registration" };
  // Problems are reported as one line each, by lfdrr itself; ITK's multi-line warnings would bury them.
  itk::Object::GlobalWarningDisplayOff();
  itk::AtomicFileWriter::InstallSignalHandlers("lfdrr");
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfdrr 0.1.0");
  lfdrr::AddPhantomCommand(app);
  lfdrr::AddGeometryCommand(app);
  lfdrr::AddDRRCommand(app);
  lfdrr::AddSlabCommand(app);
  lfdrr::AddRegisterCommand(app);
  lfdrr::AddEvaluateCommand(app);
  lfdrr::AddSimilarityCommand(app);
  lfdrr::AddShowGeometryCommand(app);

  auto name = [&app]() {
    const auto subs = app.get_subcommands();
    return std::string("lfdrr") + (subs.empty() ? "" : " " + subs.front()->get_name());
  };
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::CallForHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForAllHelp & e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForVersion & e)
  {
    return app.exit(e);
  }
  catch (const CLI::ParseError & e)
  {
    std::cerr << name() << ": error: " << e.what() << " (see --help)" << std::endl;
    return 2;
  }
  catch (const lfdrr::Error & e)
  {
    std::cerr << name() << ": error: " << e.what() << std::endl;
    return 1;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << name() << ": error: " << itk::OneLineDescription(e.GetDescription()) << std::endl;
    return 1;
  }
  catch (const std::bad_alloc &)
  {
    std::cerr << name() << ": error: out of memory" << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << name() << ": error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
