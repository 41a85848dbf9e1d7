# Finds the libraries LightFieldDRR needs that are not ITK modules, before the module is configured.
# ITK includes this file for every enabled module when the module is built inside ITK's source tree (a
# remote module); a build against an ITK build tree (ITKModuleExternal) includes it from the top-level
# CMakeLists.txt. The library target links them (src/CMakeLists.txt):
#  - OpenMP (C++): the DRR and light-slab filters' parallel loops; public, their .hxx include <omp.h>;
#  - nlohmann_json 3: the JSON geometry and slab headers; private, used in src/ only.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)

# A project that uses the module through find_package(ITK COMPONENTS LightFieldDRR) links the library's
# interface, which names these targets (nlohmann_json as a link-only dependency of a static build), so
# ITK's generated module file has to find them again.
set(LightFieldDRR_EXPORT_CODE_BUILD "
if(NOT TARGET OpenMP::OpenMP_CXX)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
")
set(LightFieldDRR_EXPORT_CODE_INSTALL "${LightFieldDRR_EXPORT_CODE_BUILD}")
