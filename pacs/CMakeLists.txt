# Fovea on the DICOM network (DCMTK's dcmnet): C-ECHO, C-FIND, C-GET and
# C-MOVE as a client, and the storage SCP a C-MOVE sends to; DICOMweb
# (QIDO-RS, WADO-RS, STOW-RS over Qt Network) behind the same calls.
# Knows nothing of volumes or widgets: it moves files.
find_package(DCMTK CONFIG REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Core Network)

add_library(fovea_pacs STATIC
  PacsNode.h PacsNode.cpp
  StoragePresentation.h StoragePresentation.cpp
  StorageReceiver.h StorageReceiver.cpp
  PacsClient.h PacsClient.cpp
  FileKind.h FileKind.cpp
  MultipartReader.h MultipartReader.cpp
  WebSession.h WebSession.cpp
  DicomJson.h DicomJson.cpp
  DicomWebClient.h DicomWebClient.cpp
)
target_include_directories(fovea_pacs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_pacs PUBLIC Qt6::Core PRIVATE Qt6::Network DCMTK::dcmnet DCMTK::dcmdata fovea_warnings)
set_target_properties(fovea_pacs PROPERTIES AUTOMOC OFF)
