set(LightFieldDRR_SRCS
    itkLightFieldDRRCommon.cxx
    itkImageFileChecks.cxx
    itkAtomicFileWriter.cxx
    itkPatientIdentity.cxx
    itkRTImageFile.cxx
    itkSpatialRegistrationFile.cxx
    itkRTStructureSetFile.cxx
    itkCTMarkerDetector.cxx
    itkRadiographMarkerDetector.cxx
    itkCTVolumeReader.cxx
    itkDICOMFileCheck.cxx
    itkDICOMElements.cxx
    itkRadiographReader.cxx
    itkPatientPosition.cxx
    itkProjectionGeometry.cxx
    itkPlastimatchProjector.cxx
    itkLightSlabGeometry.cxx
    itkLightSlab.cxx
    itkLightSlabLineKernels.cxx
    itkLightSlabFileIO.cxx
    itkMappedFile.cxx
    itkMappedSlabGuard.cxx
    itkLightFieldDRRMemory.cxx
    itkCTRegion.cxx
    itkAttenuationVolume.cxx
    itkSimilarityMeasure.cxx
    itkCorrelationCoefficientMeasure.cxx
    itkMutualInformationMeasure.cxx
    itkGradientCorrelationMeasure.cxx
    itkPatchGradientCorrelationMeasure.cxx
    itkDRRImageToImageMetric.cxx
    itkPoseErrorMeasures.cxx
    itkRadiographRegistrationEnums.cxx
    itkRadiographPreparation.cxx
    itkRegistrationPyramid.cxx
    itkRegistrationSettings.cxx
    itkRegistrationResult.cxx
    itkRegistrationResultJSON.cxx
    itkRegistrationReview.cxx
    itkRayCastCorrection.cxx
    itkRadiographRegistration.cxx
    itkRegistrationTracker.cxx
    itkTrackingStream.cxx
    itkCaptureRangeProtocol.cxx
    itkRegistrationExperiment.cxx
    itkMarkerRegistration.cxx
    itkDRRBatchImageSource.cxx)
itk_module_add_library(LightFieldDRR ${LightFieldDRR_SRCS})
# ITK's own itk_module_add_library links ITK modules only.
target_link_libraries(LightFieldDRR PUBLIC OpenMP::OpenMP_CXX PRIVATE nlohmann_json::nlohmann_json)
# One walk (or gradient correlation's clone) with fused multiply-adds and another without would give different bits
# on different processors.
set_source_files_properties(itkAttenuationVolume.cxx itkGradientCorrelationMeasure.cxx PROPERTIES COMPILE_OPTIONS
                                                                                        "-ffp-contract=off")
# RT Images are written with GDCM itself (ITK's GDCMImageIO writes Secondary Capture only), the GDCM of ITK's
# ITKGDCM module (a PRIVATE_DEPENDS of itk-module.cmake): its libraries and headers come with the module's.
