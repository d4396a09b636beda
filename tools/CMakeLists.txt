# Inspection tools: the gaze-source interface and its plugins, gaze
# smoothing, the ROI governor (lens and oversampling policies come with
# their issues).

# Installed, the gaze library sits in lib/fovea and the plugins in
# lib/fovea/plugins; the program finds both relative to itself (run path,
# loader), so an unpacked or relocated install works too. In the build
# tree every plugin lands in one folder, which the loader also searches.
set(FOVEA_PRIVATE_LIBDIR ${CMAKE_INSTALL_LIBDIR}/fovea)
set(FOVEA_PLUGIN_INSTALL_DIR ${FOVEA_PRIVATE_LIBDIR}/plugins)
set(FOVEA_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/plugins)
file(RELATIVE_PATH FOVEA_BIN_TO_PRIVATE_LIBDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/fovea)
set(FOVEA_BIN_TO_PRIVATE_LIBDIR ${FOVEA_BIN_TO_PRIVATE_LIBDIR} PARENT_SCOPE) # app/'s run path

# The interface is a shared library that the program and every plugin
# link: one copy of GazeSource's meta-object, so signals and qobject_cast
# work across the plugin boundary (a static copy in each would not).
add_library(fovea_gazeapi SHARED GazeSample.h GazeSource.h GazeSource.cpp)
target_include_directories(fovea_gazeapi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_gazeapi PUBLIC Qt6::Core PRIVATE fovea_warnings)
set_target_properties(fovea_gazeapi PROPERTIES AUTOMOC ON)
install(TARGETS fovea_gazeapi LIBRARY DESTINATION ${FOVEA_PRIVATE_LIBDIR} NAMELINK_SKIP)

add_library(fovea_tools STATIC
  OneEuroFilter.h OneEuroFilter.cpp
  GazeSmoother.h GazeSmoother.cpp
  GazePluginLoader.h GazePluginLoader.cpp
  GazeSession.h GazeSession.cpp
  RoiGovernor.h RoiGovernor.cpp
)
target_include_directories(fovea_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_tools PUBLIC fovea_render fovea_gazeapi PRIVATE fovea_warnings)
set_target_properties(fovea_tools PROPERTIES AUTOMOC ON)
set_source_files_properties(GazePluginLoader.cpp PROPERTIES COMPILE_DEFINITIONS
  "FOVEA_PLUGIN_RELDIR=\"${FOVEA_BIN_TO_PRIVATE_LIBDIR}/plugins\";FOVEA_BUILD_PLUGIN_DIR=\"${FOVEA_BUILD_PLUGIN_DIR}\";FOVEA_BUILD_DIR=\"${CMAKE_BINARY_DIR}\"")

add_subdirectory(plugins)
