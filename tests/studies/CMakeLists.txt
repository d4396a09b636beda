find_package(Qt6 REQUIRED COMPONENTS Sql Gui)
fovea_add_test(NAME tst_studyindex SOURCES tst_studyindex.cpp LIBS fovea_studies fovea_dicom Qt6::Sql Qt6::Gui LABELS unit)
target_include_directories(tst_studyindex PRIVATE ${PROJECT_SOURCE_DIR}/tests/dicom)
