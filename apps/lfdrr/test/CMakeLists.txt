# The lfdrr tool's tests: command line, bad input, interruption, pictures (label CLI).
itk_module_test()
set(LFDRR_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the real CT volumes")

# The lfdrr command line: exit codes, messages, files.
set(LightFieldDRRCommandLine_TEST_LABEL CLI)
set(LightFieldDRRCommandLineGTests lfdrrCommandLineGTest.cxx lfdrrBadInputGTest.cxx lfdrrInterruptionGTest.cxx
                                   lfdrrHostileFilesGTest.cxx lfdrrHostileDICOMGTest.cxx
                                   lfdrrSpatialRegistrationGTest.cxx)
CreateGoogleTestDriver(LightFieldDRRCommandLine "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRCommandLineGTests}")
target_include_directories(LightFieldDRRCommandLineGTestDriver PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(LightFieldDRRCommandLineGTestDriver PRIVATE LFDRR_EXECUTABLE="$<TARGET_FILE:lfdrr>"
                                                                       LFDRR_DEFAULT_DATA_DIR="${LFDRR_DATA_DIR}")
add_dependencies(LightFieldDRRCommandLineGTestDriver lfdrr)

# The VTK pictures of lfdrr, under xvfb-run (software GL), when lfdrr is built with them (examples/CMakeLists.txt).
find_package(VTK 9 QUIET COMPONENTS RenderingOpenGL2 ChartsCore)
find_package(X11 QUIET)
find_program(LFDRR_XVFB_RUN xvfb-run)
if(VTK_FOUND AND X11_FOUND AND LFDRR_XVFB_RUN)
  set(LightFieldDRRPictures_TEST_LABEL CLI)
  set(LightFieldDRRPicturesGTests lfdrrPicturesGTest.cxx)
  CreateGoogleTestDriver(LightFieldDRRPictures "${LightFieldDRR-Test_LIBRARIES}" "${LightFieldDRRPicturesGTests}")
  target_include_directories(LightFieldDRRPicturesGTestDriver PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_compile_definitions(LightFieldDRRPicturesGTestDriver PRIVATE LFDRR_EXECUTABLE="$<TARGET_FILE:lfdrr>"
                                                                      LFDRR_XVFB_RUN="${LFDRR_XVFB_RUN}")
  add_dependencies(LightFieldDRRPicturesGTestDriver lfdrr)
endif()
