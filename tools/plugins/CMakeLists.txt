# Gaze-source plugins: each a MODULE in its own folder, built into one
# folder of the build tree and installed into lib/fovea/plugins, where the
# loader finds them. Each plugin's source class is also a static library
# (position-independent) that its unit test links directly.
find_package(Qt6 REQUIRED COMPONENTS Gui Network)

function(fovea_gaze_plugin name)
  cmake_parse_arguments(P "" "" "CORE;PLUGIN;LIBS" ${ARGN})
  add_library(fovea_gaze_${name}_core STATIC ${P_CORE})
  target_include_directories(fovea_gaze_${name}_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  target_link_libraries(fovea_gaze_${name}_core PUBLIC fovea_gazeapi ${P_LIBS} PRIVATE fovea_warnings)
  set_target_properties(fovea_gaze_${name}_core PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)

  add_library(fovea_gaze_${name} MODULE ${P_PLUGIN})
  target_link_libraries(fovea_gaze_${name} PRIVATE fovea_gaze_${name}_core fovea_warnings)
  set_target_properties(fovea_gaze_${name} PROPERTIES AUTOMOC ON
    LIBRARY_OUTPUT_DIRECTORY ${FOVEA_BUILD_PLUGIN_DIR}
    INSTALL_RPATH "$ORIGIN/..")
  install(TARGETS fovea_gaze_${name} LIBRARY DESTINATION ${FOVEA_PLUGIN_INSTALL_DIR})
  add_dependencies(fovea_gaze_plugins fovea_gaze_${name})
endfunction()

# Depend on this to have every plugin built (the program does).
add_custom_target(fovea_gaze_plugins)

fovea_gaze_plugin(mouse
  CORE mouse/MouseGazeSource.h mouse/MouseGazeSource.cpp
  PLUGIN mouse/MousePlugin.cpp mouse/mouse.json
  LIBS Qt6::Gui)
fovea_gaze_plugin(replay
  CORE replay/ReplayCsv.h replay/ReplayCsv.cpp replay/ReplayGazeSource.h replay/ReplayGazeSource.cpp
  PLUGIN replay/ReplayPlugin.cpp replay/replay.json)
fovea_gaze_plugin(opengaze
  CORE opengaze/OpenGazeRecord.h opengaze/OpenGazeRecord.cpp
       opengaze/OpenGazeSource.h opengaze/OpenGazeSource.cpp
  PLUGIN opengaze/OpenGazePlugin.cpp opengaze/opengaze.json
  LIBS Qt6::Network)
