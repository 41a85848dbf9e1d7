find_package(CLI11 REQUIRED)

# lfdrr: the command-line tool, one file per subcommand.
add_executable(lfdrr
  lfdrr.cxx
  lfdrrCommon.cxx
  lfdrrPhantomCommand.cxx
  lfdrrGeometryCommand.cxx
  lfdrrDRRCommand.cxx
  lfdrrSlabCommand.cxx
  lfdrrRegisterCommand.cxx
  lfdrrEvaluateCommand.cxx
  lfdrrSimilarityCommand.cxx
  lfdrrTrackCommand.cxx)
target_link_libraries(lfdrr PRIVATE LightFieldDRR CLI11::CLI11 nlohmann_json::nlohmann_json)

# The VTK pictures (lfdrr show-geometry, similarity --plot, evaluate --plot, register --review), off-screen through X/OpenGL; without
# VTK the options refuse with one line. The ITK -> VTK bridge needs ITK's ITKVTK module (no ITKVtkGlue on Debian).
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore FiltersSources
             ImagingCore IOImage RenderingCore RenderingOpenGL2 RenderingFreeType ChartsCore ViewsContext2D
             RenderingContextOpenGL2 RenderingContext2D InteractionStyle)
find_package(X11 QUIET)
if(VTK_FOUND AND X11_FOUND)
  find_package(ITK 5.2 REQUIRED COMPONENTS ITKVTK)
  target_sources(lfdrr PRIVATE lfdrrVTK.cxx lfdrrPlots.cxx lfdrrShowGeometryCommand.cxx lfdrrScene.cxx
                                  lfdrrReviewSheet.cxx)
  target_link_libraries(lfdrr PRIVATE ${VTK_LIBRARIES} ITKVTK X11::X11)
  vtk_module_autoinit(TARGETS lfdrr MODULES ${VTK_LIBRARIES})
  message(STATUS "lfdrr: VTK ${VTK_VERSION} found, building the pictures")
else()
  target_sources(lfdrr PRIVATE lfdrrNoVTK.cxx)
  message(STATUS "lfdrr: VTK 9 or X11 not found, building without the pictures")
endif()


# In bin/, as RTK's applications.
set_target_properties(lfdrr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS lfdrr RUNTIME DESTINATION bin)
