# The ITK way, in a page: ResampleImageFilter with the Siddon-Jacobs interpolator.
add_executable(DigitallyReconstructedRadiograph DigitallyReconstructedRadiograph.cxx)
target_link_libraries(DigitallyReconstructedRadiograph PRIVATE LightFieldDRR)
if(BUILD_TESTING)
  add_test(NAME DigitallyReconstructedRadiographExample
           COMMAND DigitallyReconstructedRadiograph ${ITK_TEST_OUTPUT_DIR}/example_drr.png)
  add_test(NAME DigitallyReconstructedRadiographExampleRotated
           COMMAND DigitallyReconstructedRadiograph ${ITK_TEST_OUTPUT_DIR}/example_drr_rot.png "" 0 0 30)
  set_tests_properties(DigitallyReconstructedRadiographExample DigitallyReconstructedRadiographExampleRotated
                       PROPERTIES LABELS EXAMPLE)
endif()

# 2D-3D registration the ITK way, top to bottom; exits non-zero unless xi < 2 %.
add_executable(RegisterRadiograph RegisterRadiograph.cxx)
target_link_libraries(RegisterRadiograph PRIVATE LightFieldDRR)
if(BUILD_TESTING)
  add_test(NAME RegisterRadiographExample COMMAND RegisterRadiograph 2 -1 3 -2 1.5 3)
  set_tests_properties(RegisterRadiographExample PROPERTIES LABELS EXAMPLE)
endif()
