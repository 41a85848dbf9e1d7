find_package(CLI11 REQUIRED)

# lfdrr: the command-line tool, one file per subcommand.
add_executable(lfdrr
  lfdrr/lfdrr.cxx
  lfdrr/lfdrrCommon.cxx
  lfdrr/lfdrrPhantomCommand.cxx
  lfdrr/lfdrrGeometryCommand.cxx
  lfdrr/lfdrrDRRCommand.cxx
  lfdrr/lfdrrSlabCommand.cxx
  lfdrr/lfdrrRegisterCommand.cxx
  lfdrr/lfdrrEvaluateCommand.cxx
  lfdrr/lfdrrSimilarityCommand.cxx)
target_link_libraries(lfdrr PRIVATE LightFieldDRR CLI11::CLI11 nlohmann_json::nlohmann_json)

# The VTK pictures (lfdrr show-geometry, similarity --plot, evaluate --plot), off-screen through X/OpenGL; without
# VTK the options refuse with one line. The ITK -> VTK bridge needs ITK's ITKVTK module (no ITKVtkGlue on Debian).
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore FiltersSources
             ImagingCore IOImage RenderingCore RenderingOpenGL2 RenderingFreeType ChartsCore ViewsContext2D
             RenderingContextOpenGL2 RenderingContext2D InteractionStyle)
find_package(X11 QUIET)
if(VTK_FOUND AND X11_FOUND)
  find_package(ITK 5.2 REQUIRED COMPONENTS ITKVTK)
  target_sources(lfdrr PRIVATE lfdrr/lfdrrVTK.cxx lfdrr/lfdrrPlots.cxx lfdrr/lfdrrShowGeometryCommand.cxx)
  target_link_libraries(lfdrr PRIVATE ${VTK_LIBRARIES} ITKVTK X11::X11)
  vtk_module_autoinit(TARGETS lfdrr MODULES ${VTK_LIBRARIES})
  message(STATUS "lfdrr: VTK ${VTK_VERSION} found, building the pictures")
else()
  target_sources(lfdrr PRIVATE lfdrr/lfdrrNoVTK.cxx)
  message(STATUS "lfdrr: VTK 9 or X11 not found, building without the pictures")
endif()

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
