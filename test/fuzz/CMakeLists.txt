# libFuzzer targets (clang only): the geometry JSON reader, the light slab reader, the lfdrr option
# parsers and the DICOM readers (RT Image, radiograph, CT file and series folder), with AddressSanitizer and
# UndefinedBehaviorSanitizer; the library is instrumented through CMAKE_CXX_FLAGS (see test/CMakeLists.txt and
# .ci/run). Seeds are in corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LightFieldDRR_BUILD_FUZZERS needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
find_package(CLI11 REQUIRED)

add_executable(lfdrrFuzzGeometryJSON lfdrrFuzzGeometryJSON.cxx)
target_link_libraries(lfdrrFuzzGeometryJSON PRIVATE LightFieldDRR)

add_executable(lfdrrFuzzSlabReader lfdrrFuzzSlabReader.cxx)
target_link_libraries(lfdrrFuzzSlabReader PRIVATE LightFieldDRR)

add_executable(lfdrrFuzzOptions lfdrrFuzzOptions.cxx ${PROJECT_SOURCE_DIR}/apps/lfdrr/lfdrrCommon.cxx)
target_include_directories(lfdrrFuzzOptions PRIVATE ${PROJECT_SOURCE_DIR}/apps/lfdrr)
target_link_libraries(lfdrrFuzzOptions PRIVATE LightFieldDRR CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(lfdrrFuzzDICOM lfdrrFuzzDICOM.cxx)
target_link_libraries(lfdrrFuzzDICOM PRIVATE LightFieldDRR)

foreach(_target lfdrrFuzzGeometryJSON lfdrrFuzzSlabReader lfdrrFuzzOptions lfdrrFuzzDICOM)
  target_compile_options(${_target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${_target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
