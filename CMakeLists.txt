cmake_minimum_required(VERSION 3.16.3)
# C is enabled because ITK's HDF5 module try-compiles a C file during find_package(ITK).
project(LightFieldDRR VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(LightFieldDRR_LIBRARIES LightFieldDRR)

if(ITK_SOURCE_DIR) # built inside ITK's source tree as a remote module
  set(ITK_DIR ${CMAKE_BINARY_DIR})
  itk_module_impl()
else()
  find_package(ITK 5.2 REQUIRED)
  list(APPEND CMAKE_MODULE_PATH ${ITK_CMAKE_DIR})
  if(EXISTS "${ITK_CMAKE_DIR}/ITKModuleMacros.cmake")
    include(${CMAKE_CURRENT_SOURCE_DIR}/itk-module-init.cmake) # OpenMP and nlohmann_json, as ITK would
    include(ITKModuleExternal) # an ITK build tree (upstream CI)
  else()
    include(${CMAKE_CURRENT_SOURCE_DIR}/CMake/LightFieldDRRStandalone.cmake) # installed ITK (Debian)
  endif()
endif()

# lfdrr, the command-line tool (apps/, as RTK's applications/), and its tests.
option(LightFieldDRR_BUILD_APPLICATIONS "Build the lfdrr command-line tool" ON)
if(LightFieldDRR_BUILD_APPLICATIONS)
  add_subdirectory(apps/lfdrr)
  if(BUILD_TESTING)
    add_subdirectory(apps/lfdrr/test)
  endif()
endif()

itk_module_examples()

option(LightFieldDRR_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
if(LightFieldDRR_BUILD_BENCHMARKS AND NOT ITK_SOURCE_DIR)
  add_subdirectory(benchmark)
endif()

# The lightfielddrr Python module (pybind11 + NumPy) and its tests; ITK builds with wrapping on read wrapping/
# themselves (itk_module_impl).
option(LightFieldDRR_BUILD_PYTHON "Build the lightfielddrr Python module when pybind11 and NumPy are found" ON)
if(LightFieldDRR_BUILD_PYTHON AND NOT ITK_SOURCE_DIR AND NOT ITK_WRAPPING)
  add_subdirectory(wrapping)
endif()
