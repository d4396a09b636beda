# Volume import: DICOM through DCMTK (discovery, geometry, decoding, and the
# DICOM phantom writer used by tests), NRRD / MetaImage / NIfTI through ITK.
# Knows nothing of rendering beyond Volume (and the thread-pool helper).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
find_package(DCMTK CONFIG REQUIRED)
# GDCM (with OpenJPEG) only for JPEG 2000, which free DCMTK cannot decode.
find_package(GDCM REQUIRED)

add_library(fovea_dicom STATIC
  VolumeFileReader.h VolumeFileReader.cpp
  VolumeFileHeader.h VolumeFileHeader.cpp
  DicomCodecs.h DicomCodecs.cpp
  LibraryVersions.h LibraryVersions.cpp
  DicomHeader.h DicomHeader.cpp
  DicomTags.h DicomTags.cpp
  DicomPrefix.h DicomPrefix.cpp
  DicomFileChecks.h DicomFileChecks.cpp
  DicomGeometry.h DicomGeometry.cpp
  DicomScan.h DicomScan.cpp
  DicomPixels.h DicomPixels.cpp
  DicomLoader.h DicomLoader.cpp
  DicomWriter.h DicomWriter.cpp
  SecondaryCapture.h SecondaryCapture.cpp
  DicomJpeg2000.h DicomJpeg2000.cpp
)
target_include_directories(fovea_dicom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(fovea_dicom SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
target_link_libraries(fovea_dicom PUBLIC fovea_render
  PRIVATE ${ITK_LIBRARIES} DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::dcmimgle gdcmMSFF ZLIB::ZLIB fovea_warnings)
set_target_properties(fovea_dicom PROPERTIES AUTOMOC OFF)
