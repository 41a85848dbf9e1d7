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
// The tracking benchmark's radiographs (benchmark/run_tracking_benchmark.sh): a cine of the CT at the poses of a
// CSV (one tx,ty,tz,rx,ry,rz a line), each frame of each view plastimatch's exact DRR through the detector model of
// test/lfdrrDetectorSimulator.h (photons, scatter, blur, beam hardening, couch, collimation, Poisson noise seeded
// per frame and view), written as OUT/v<view>/f<frame>.mha (detector intensities), on the geometries given (as
// `lfdrr geometry` writes them, so that `lfdrr track` reads the same ones).
#include "../test/lfdrrDetectorSimulator.h"

#include "itkRadiographReader.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

int
main(int argc, char * argv[])
{
  std::string              ctPath, posesPath, out;
  std::vector<std::string> geometries;
  std::uint64_t            seed = 29;
  CLI::App                 app("A cine through the detector model: plastimatch DRRs at a CSV's poses, per view");
  app.add_option("--ct", ctPath, "The CT volume")->required();
  app.add_option("--poses", posesPath, "The frames' poses, one tx,ty,tz,rx,ry,rz (mm, degrees) a line")->required();
  app.add_option("--geometry", geometries, "A view's geometry (JSON or RT Image); repeat per view")
    ->required()
    ->take_all();
  app.add_option("--seed", seed, "Seed of the detector noise (frame k of view v: seed + 1000 k + v)")
    ->capture_default_str();
  app.add_option("-o,--output", out, "The folder: v0/, v1/, ... of f000.mha, f001.mha, ...")->required();
  CLI11_PARSE(app, argc, argv);
  if (!itk::PlastimatchProjector::IsAvailable())
  {
    std::cerr << "lfdrrTrackingCine: plastimatch is not installed: the radiographs start from its exact DRR\n";
    return 1;
  }
  try
  {
    std::vector<itk::ProjectionGeometry::PoseType> poses;
    std::ifstream                                  in(posesPath);
    for (std::string line; std::getline(in, line);)
    {
      if (line.empty())
        continue;
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream                row(line);
      itk::ProjectionGeometry::PoseType p;
      for (auto & v : p)
        row >> v;
      if (!row)
        throw std::runtime_error(posesPath + ": not six numbers: " + line);
      poses.push_back(p);
    }
    if (poses.empty())
      throw std::runtime_error(posesPath + ": no poses");
    const auto        ct = itk::CTVolumeReader::Read(ctPath);
    const std::string work = itk::PlastimatchProjector::MakeWorkFolder();
    const auto        removeWork = std::unique_ptr<const std::string, void (*)(const std::string *)>(
      &work, [](const std::string * w) { itk::PlastimatchProjector::RemoveWorkFolder(*w); });
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t v = 0; v < geometries.size(); ++v)
    {
      const auto        geometry = itk::RadiographReader::ReadGeometry(geometries[v]);
      const std::string folder = out + "/v" + std::to_string(v);
      std::filesystem::create_directories(folder);
      for (std::size_t k = 0; k < poses.size(); ++k)
      {
        char name[32];
        std::snprintf(name, sizeof(name), "/f%03zu.mha", k);
        const auto image =
          lfdrr::SimulateRadiograph(ctPath, ct, *geometry, poses[k], lfdrr::DetectorModel{}, seed + 1000 * k + v, work);
        itk::WriteImage(image, folder + name);
      }
      std::cerr << geometries[v] << ": " << poses.size() << " frames in " << folder << std::endl;
    }
    std::cerr << "done in " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s"
              << std::endl;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "lfdrrTrackingCine: " << e.GetDescription() << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "lfdrrTrackingCine: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
