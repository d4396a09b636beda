find_package(ITK 5.2 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
fovea_add_test(NAME tst_volumefilereader SOURCES tst_volumefilereader.cpp
  LIBS fovea_dicom ${ITK_LIBRARIES} LABELS unit)
