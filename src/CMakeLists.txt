set(LightFieldDRR_SRCS itkProjectionGeometry.cxx)
itk_module_add_library(LightFieldDRR ${LightFieldDRR_SRCS})
