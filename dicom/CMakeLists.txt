# Volume import: NRRD / MetaImage / NIfTI through ITK (DICOM through DCMTK
# comes with the DICOM import issue). Knows nothing of rendering beyond Volume.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})

add_library(fovea_dicom STATIC
  VolumeFileReader.h VolumeFileReader.cpp
)
target_include_directories(fovea_dicom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_dicom PUBLIC fovea_render PRIVATE ${ITK_LIBRARIES} fovea_warnings)
set_target_properties(fovea_dicom PROPERTIES AUTOMOC OFF)
