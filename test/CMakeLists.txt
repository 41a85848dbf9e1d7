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
    itkDRRBatchGTest.cxx)
CreateGoogleTestDriver(LightFieldDRR "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRGTests}")

# Registrations in parallel threads sharing one light slab (its own driver, so that a ThreadSanitizer build
# can compile just this one; docs/RELIABILITY.md).
set(LightFieldDRRSharedSlabGTests itkSharedSlabGTest.cxx)
CreateGoogleTestDriver(LightFieldDRRSharedSlab "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRSharedSlabGTests}")

# Tests on the real CT volumes and against plastimatch.
set(LightFieldDRRData_TEST_LABEL RUNS_LONG)
set(LightFieldDRRDataGTests itkRealDataGTest.cxx itkDetectorImageRealDataGTest.cxx itkDetectorRegistrationRealDataGTest.cxx)
CreateGoogleTestDriver(LightFieldDRRData "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRDataGTests}")
target_compile_definitions(LightFieldDRRDataGTestDriver PRIVATE LFDRR_DEFAULT_DATA_DIR="${LFDRR_DATA_DIR}")

# libFuzzer targets (clang): configure with -DLightFieldDRR_BUILD_FUZZERS=ON and
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so that the library is instrumented too (.ci/run).
option(LightFieldDRR_BUILD_FUZZERS "Build the libFuzzer targets in test/fuzz (clang only)" OFF)
if(LightFieldDRR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

