# The README doubles as the module description.
get_filename_component(MY_CURRENT_DIR "${CMAKE_CURRENT_LIST_FILE}" PATH)
file(READ "${MY_CURRENT_DIR}/README.md" DOCUMENTATION)

itk_module(
  LightFieldDRR
  DEPENDS
  ITKCommon
  ITKImageFunction
  ITKTransform
  ITKImageGrid
  ITKRegistrationCommon
  ITKOptimizers
  ITKIOImageBase
  ITKIONRRD
  TEST_DEPENDS
  ITKTestKernel
  ITKGoogleTest
  ITKIOImageBase
  ITKIOMeta
  ITKIONIFTI
  ITKIONRRD
  ITKIOPNG
  ITKIOTIFF
  ITKIOGDCM
  ITKImageIntensity
  ITKSmoothing
  DESCRIPTION "${DOCUMENTATION}"
  EXCLUDE_FROM_DEFAULT
  ENABLE_SHARED)
