itk_module_test()

# Where the real CT volumes live (../shared/data beside the project unless LFDRR_DATA_DIR says otherwise).
set(LFDRR_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the real CT volumes")

# Unit tests against analytic oracles and ITK's own classes: fast, no data needed.
set(LightFieldDRRGTests
    itkProjectionGeometryGTest.cxx
    itkPlastimatchProjectorGTest.cxx
    itkExactRayCastInterpolateImageFunctionGTest.cxx
    itkRayCastDRRImageFilterGTest.cxx
    itkLightFieldGTest.cxx
    itkPenalisedImageToImageMetricGTest.cxx
    itkMultiViewRegistrationGTest.cxx
    itkDRRImageToImageMetricGTest.cxx
    itkDetectorImageGTest.cxx
    lfdrrDetectorSimulatorGTest.cxx
    itkCaptureRangeGTest.cxx
    itkDRRBatchGTest.cxx
    itkAtomicFileWriterGTest.cxx
    itkFileFormatsGTest.cxx
    itkSpatialRegistrationFileGTest.cxx
    itkHostileFilesGTest.cxx
    itkRegistrationExperimentGTest.cxx
    itkRegistrationReviewGTest.cxx
    itkMarkerDetectionGTest.cxx
    itkMarkerRegistrationGTest.cxx
    itkRegistrationTrackerGTest.cxx
    lfdrrSeedProjectorGTest.cxx)
CreateGoogleTestDriver(LightFieldDRR "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRGTests}")

# Registrations in parallel threads sharing one light slab (its own driver, so that a ThreadSanitizer build
# can compile just this one; docs/RELIABILITY.md).
set(LightFieldDRRSharedSlabGTests itkSharedSlabGTest.cxx)
CreateGoogleTestDriver(LightFieldDRRSharedSlab "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRSharedSlabGTests}")

# Tests on the real CT volumes and against plastimatch.
set(LightFieldDRRData_TEST_LABEL RUNS_LONG)
set(LightFieldDRRDataGTests itkRealDataGTest.cxx itkDetectorImageRealDataGTest.cxx itkDetectorRegistrationRealDataGTest.cxx
                            itkPatientPositionRealDataGTest.cxx itkMarkerRegistrationRealDataGTest.cxx
                            itkMarkerPlastimatchBenchGTest.cxx)
CreateGoogleTestDriver(LightFieldDRRData "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRDataGTests}")
target_compile_definitions(LightFieldDRRDataGTestDriver PRIVATE LFDRR_DEFAULT_DATA_DIR="${LFDRR_DATA_DIR}")

# libFuzzer targets (clang): configure with -DLightFieldDRR_BUILD_FUZZERS=ON and
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so that the library is instrumented too (.ci/run).
option(LightFieldDRR_BUILD_FUZZERS "Build the libFuzzer targets in test/fuzz (clang only)" OFF)
if(LightFieldDRR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()


# itk-module.cmake's DEPENDS is complete: every ITK symbol the library uses comes from a listed module (what ITK's
# own build enforces by linking a module against its DEPENDS alone; an installed ITK links everything).
find_program(LightFieldDRR_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(LightFieldDRR_NM nm)
if(NOT ITK_SOURCE_DIR AND LightFieldDRR_PYTHON3 AND LightFieldDRR_NM)
  set(_lfdrr_files_of_depends "")
  set(_lfdrr_files_of_itk "")
  foreach(_list _lfdrr_module_LIBRARIES ITK_LIBRARIES)
    foreach(_lib ${${_list}})
      if(TARGET ${_lib})
        get_target_property(_type ${_lib} TYPE)
        if(_type STREQUAL "SHARED_LIBRARY")
          set(_file $<TARGET_FILE:${_lib}>)
        else()
          continue()
        endif()
      elseif(EXISTS ${_lib} AND _lib MATCHES "\\.so")
        set(_file ${_lib})
      else()
        continue()
      endif()
      if(_list STREQUAL "_lfdrr_module_LIBRARIES")
        list(APPEND _lfdrr_files_of_depends ${_file})
      endif()
      list(APPEND _lfdrr_files_of_itk ${_file})
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES _lfdrr_files_of_itk)
  add_test(NAME LightFieldDRR.ModuleDependsAreComplete
           COMMAND ${LightFieldDRR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lfdrrCheckModuleDepends.py
                   $<TARGET_FILE:LightFieldDRR> --depends ${_lfdrr_files_of_depends} --all ${_lfdrr_files_of_itk})
  set_tests_properties(LightFieldDRR.ModuleDependsAreComplete PROPERTIES LABELS MODULE)
endif()
