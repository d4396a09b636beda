# Shaders, presets (JSON), icons and the desktop entry.
add_library(fovea_resources STATIC)
qt_add_resources(fovea_resources fovea_presets PREFIX "/fovea"
  FILES presets/windows.json presets/lens.json presets/volume-rendering.json icons/fovea.svg shaders/raycast.vert shaders/raycast.frag)
target_link_libraries(fovea_resources PUBLIC Qt6::Core)

install(FILES fovea.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES icons/fovea.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps RENAME fovea.svg)
