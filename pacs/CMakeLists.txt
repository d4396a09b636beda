# Fovea on the DICOM network (DCMTK's dcmnet): C-ECHO, C-FIND, C-GET and
# C-MOVE as a client, and the storage SCP a C-MOVE sends to.
# Knows nothing of volumes or widgets: it moves files.
find_package(DCMTK CONFIG REQUIRED)

add_library(fovea_pacs STATIC
  PacsNode.h PacsNode.cpp
  StoragePresentation.h StoragePresentation.cpp
  StorageReceiver.h StorageReceiver.cpp
  PacsClient.h PacsClient.cpp
)
target_include_directories(fovea_pacs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_pacs PRIVATE DCMTK::dcmnet DCMTK::dcmdata fovea_warnings)
set_target_properties(fovea_pacs PROPERTIES AUTOMOC OFF)
