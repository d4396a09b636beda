find_package(ITK 5.2 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI ITKIOGDCM)
include(${ITK_USE_FILE})
find_package(DCMTK CONFIG REQUIRED)
fovea_add_test(NAME tst_volumefilereader SOURCES tst_volumefilereader.cpp
  LIBS fovea_dicom ${ITK_LIBRARIES} LABELS unit)
fovea_add_test(NAME tst_dicomroundtrip SOURCES tst_dicomroundtrip.cpp DicomTestUtil.h
  LIBS fovea_dicom ${ITK_LIBRARIES} LABELS unit tsan)
fovea_add_test(NAME tst_dicommr SOURCES tst_dicommr.cpp DicomTestUtil.h
  LIBS fovea_dicom ${ITK_LIBRARIES} DCMTK::dcmdata LABELS unit)
fovea_add_test(NAME tst_dicomgeometry SOURCES tst_dicomgeometry.cpp
  LIBS fovea_dicom LABELS unit)
fovea_add_test(NAME tst_dicombadinput SOURCES tst_dicombadinput.cpp DicomBytes.h DicomTestUtil.h
  LIBS fovea_dicom LABELS unit tsan)
fovea_add_test(NAME tst_dicomtags SOURCES tst_dicomtags.cpp DicomBytes.h DicomTestUtil.h
  LIBS fovea_dicom LABELS unit)
fovea_add_test(NAME tst_info SOURCES tst_info.cpp DicomTestUtil.h
  LIBS fovea_dicom LABELS unit cli)
add_dependencies(tst_info fovea)
# Peak RSS of `fovea info` on hostile files: optimised builds only (label rss).
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  fovea_add_test(NAME tst_inforss SOURCES tst_inforss.cpp LIBS Qt6::Core LABELS rss)
  add_dependencies(tst_inforss fovea)
endif()
fovea_add_test(NAME tst_secondarycapture SOURCES tst_secondarycapture.cpp DicomTestUtil.h
  LIBS fovea_app DCMTK::dcmdata LABELS unit cli)
add_dependencies(tst_secondarycapture fovea)
