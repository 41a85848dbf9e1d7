add_executable(lfdrr lfdrr/lfdrr.cxx)
target_link_libraries(lfdrr PRIVATE LightFieldDRR)
