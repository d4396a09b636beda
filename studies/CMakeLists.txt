# The local study index: the folders a user adds, indexed (headers only) in
# SQLite through Qt SQL, with series thumbnails. Knows nothing of widgets.
find_package(Qt6 REQUIRED COMPONENTS Sql Gui)

add_library(fovea_studies STATIC
  StudyIndex.h StudyIndex.cpp
)
target_include_directories(fovea_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_studies PUBLIC Qt6::Core PRIVATE fovea_dicom fovea_render Qt6::Sql Qt6::Gui fovea_warnings)
set_target_properties(fovea_studies PROPERTIES AUTOMOC OFF)
