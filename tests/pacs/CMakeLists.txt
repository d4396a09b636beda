# The DICOM network suites, each against a real Orthanc it starts itself on
# 127.0.0.1 (label pacs; packaging/install-deps.sh installs Debian's orthanc).
find_package(Qt6 REQUIRED COMPONENTS Network)
find_package(DCMTK CONFIG REQUIRED)
fovea_add_test(NAME tst_pacs SOURCES tst_pacs.cpp LIBS fovea_app fovea_pacs Qt6::Network LABELS pacs)
target_include_directories(tst_pacs PRIVATE ${PROJECT_SOURCE_DIR}/tests/dicom)
add_dependencies(tst_pacs fovea)
fovea_add_test(NAME tst_dicomweb SOURCES tst_dicomweb.cpp LIBS fovea_app fovea_pacs Qt6::Network LABELS pacs)
target_include_directories(tst_dicomweb PRIVATE ${PROJECT_SOURCE_DIR}/tests/dicom)
add_dependencies(tst_dicomweb fovea)
fovea_add_test(NAME tst_multipart SOURCES tst_multipart.cpp LIBS fovea_pacs LABELS unit)
fovea_add_test(NAME tst_hostilepeers SOURCES tst_hostilepeers.cpp LIBS fovea_pacs DCMTK::dcmnet DCMTK::dcmdata Qt6::Network LABELS pacs faults)
