set(LightFieldDRR_SRCS
    itkLightFieldDRRCommon.cxx
    itkImageFileChecks.cxx
    itkAtomicFileWriter.cxx
    itkCTVolumeReader.cxx
    itkRadiographReader.cxx
    itkProjectionGeometry.cxx
    itkPlastimatchProjector.cxx
    itkLightSlabGeometry.cxx
    itkLightSlab.cxx
    itkLightSlabLineKernels.cxx
    itkLightSlabFileIO.cxx
    itkLightFieldDRRMemory.cxx
    itkDRRImageToImageMetric.cxx
    itkRadiographRegistration.cxx
    itkCaptureRangeProtocol.cxx
    itkDRRBatchImageSource.cxx)
itk_module_add_library(LightFieldDRR ${LightFieldDRR_SRCS})
# ITK's own itk_module_add_library links ITK modules only.
target_link_libraries(LightFieldDRR PUBLIC OpenMP::OpenMP_CXX PRIVATE nlohmann_json::nlohmann_json)
