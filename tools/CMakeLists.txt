# Inspection tools: gaze filtering (the plugins, governor, lens and
# oversampling policies come with their issues).
add_library(fovea_tools STATIC
  OneEuroFilter.h OneEuroFilter.cpp
)
target_include_directories(fovea_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_tools PUBLIC fovea_render PRIVATE fovea_warnings)
set_target_properties(fovea_tools PROPERTIES AUTOMOC OFF)
