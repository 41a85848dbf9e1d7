# A short description (the README, with its backslashes and semicolons, would not survive CMake's argument parsing).
set(DOCUMENTATION
    "Fast digitally reconstructed radiographs (exact Siddon-Jacobs ray casting and light fields) and intensity-based 2D-3D registration of radiographs to a CT."
)

# DEPENDS: every ITK module whose headers the library's sources include, or whose image IO it reads and writes
# through (MetaImage, NIfTI, NRRD, PNG, TIFF, DICOM). ITK's build links the library against these alone, so a module
# used but not listed fails there; the test LightFieldDRR.ModuleDependsAreComplete checks it against an installed
# ITK. GDCM comes through ITK's module (ITKGDCM: the GDCM that ITK itself reads DICOM with).
itk_module(
  LightFieldDRR
  DEPENDS
  ITKCommon
  ITKImageFunction
  ITKImageIntensity
  ITKImageFeature
  ITKImageGradient
  ITKSmoothing
  ITKTransform
  ITKSpatialObjects
  ITKRegistrationCommon
  ITKOptimizers
  ITKIOImageBase
  ITKIOMeta
  ITKIONIFTI
  ITKIONRRD
  ITKIOPNG
  ITKIOTIFF
  ITKIOGDCM
  PRIVATE_DEPENDS
  ITKGDCM
  TEST_DEPENDS
  ITKTestKernel
  ITKGoogleTest
  ITKImageGrid
  ITKImageCompare
  DESCRIPTION "${DOCUMENTATION}"
  EXCLUDE_FROM_DEFAULT
  ENABLE_SHARED)
