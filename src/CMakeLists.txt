set(LightFieldDRR_SRCS
    itkProjectionGeometry.cxx
    itkLightSlabGeometry.cxx
    itkLightSlab.cxx
    itkRadiographRegistration.cxx)
itk_module_add_library(LightFieldDRR ${LightFieldDRR_SRCS})
