set(LightFieldDRR_SRCS
    itkLightFieldDRRCommon.cxx
    itkImageFileChecks.cxx
    itkAtomicFileWriter.cxx
    itkRTImageFile.cxx
    itkCTVolumeReader.cxx
    itkRadiographReader.cxx
    itkProjectionGeometry.cxx
    itkPlastimatchProjector.cxx
    itkLightSlabGeometry.cxx
    itkLightSlab.cxx
    itkLightSlabLineKernels.cxx
    itkLightSlabFileIO.cxx
    itkMappedFile.cxx
    itkLightFieldDRRMemory.cxx
    itkAttenuationVolume.cxx
    itkDRRImageToImageMetric.cxx
    itkRadiographRegistration.cxx
    itkCaptureRangeProtocol.cxx
    itkDRRBatchImageSource.cxx)
itk_module_add_library(LightFieldDRR ${LightFieldDRR_SRCS})
# ITK's own itk_module_add_library links ITK modules only.
target_link_libraries(LightFieldDRR PUBLIC OpenMP::OpenMP_CXX PRIVATE nlohmann_json::nlohmann_json)
# One walk with fused multiply-adds and the other without would give a ray different bits on different processors.
set_source_files_properties(itkAttenuationVolume.cxx PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# RT Images are written with GDCM itself (ITK's GDCMImageIO writes Secondary Capture only); Debian's ITK is built
# on the system GDCM, so this is the same library ITK reads DICOM with.
# (Found by path: Debian's GDCMConfig.cmake names every gdcm tool and warns for each one not installed.)
find_path(LightFieldDRR_GDCM_INCLUDE_DIR gdcmReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
find_library(LightFieldDRR_GDCM_MSFF gdcmMSFF REQUIRED)
target_include_directories(LightFieldDRR PRIVATE ${LightFieldDRR_GDCM_INCLUDE_DIR})
target_link_libraries(LightFieldDRR PRIVATE ${LightFieldDRR_GDCM_MSFF})
