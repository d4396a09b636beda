# The Qt Widgets application: MainWindow, VolumeView, dock panels and the
# command line, over the widget-free frame (frame/).
find_package(Qt6 REQUIRED COMPONENTS Concurrent)
# VTK is the benchmark's baseline, not linked here: Help → About names the
# version the build was measured against.
find_package(VTK 9.1 QUIET COMPONENTS CommonCore)
if(NOT VTK_VERSION)
  set(VTK_VERSION "not found")
endif()
configure_file(Version.h.in ${CMAKE_CURRENT_BINARY_DIR}/Version.h @ONLY)

add_library(fovea_app STATIC
  VolumeLoader.h VolumeLoader.cpp
  GazeRoiDriver.h GazeRoiDriver.cpp
  WidgetNames.h PresetFile.h
  VolumeView.h VolumeView.cpp
  OrientationOverlay.h OrientationOverlay.cpp
  CropOutline.h CropOutline.cpp
  CutHandles.h CutHandles.cpp
  Annotations.h Annotations.cpp
  ImageFile.h ImageFile.cpp
  ExportFile.h ExportFile.cpp
  ExportDialog.h ExportDialog.cpp
  DicomTagsDock.h DicomTagsDock.cpp
  SliceView.h SliceView.cpp
  ViewArea.h ViewArea.cpp
  VolumePicker.h VolumePicker.cpp
  WindowLevelDock.h WindowLevelDock.cpp
  BlendCombo.h BlendCombo.cpp
  RenderingDock.h RenderingDock.cpp
  MemoryBudgetRow.h MemoryBudgetRow.cpp
  ShadingGroup.h ShadingGroup.cpp
  GradientOpacityEditor.h GradientOpacityEditor.cpp
  PerformanceDock.h PerformanceDock.cpp
  LensDock.h LensDock.cpp
  TransferFunctionEditor.h TransferFunctionEditor.cpp
  VolumeRenderingPresets.h VolumeRenderingPresets.cpp
  TransferFunctionDock.h TransferFunctionDock.cpp
  OversamplingDock.h OversamplingDock.cpp
  CutDock.h CutDock.cpp
  EyeTrackerDock.h EyeTrackerDock.cpp
  GazeRecorder.h GazeRecorder.cpp
  FrameTimePlot.h FrameTimePlot.cpp
  OpenVolumeFlow.h OpenVolumeFlow.cpp
  RecentFiles.h RecentFiles.cpp
  PacsSettings.h PacsSettings.cpp
  PacsNodesDialog.h PacsNodesDialog.cpp
  StudyBrowserDock.h StudyBrowserDock.cpp
  MainWindow.h MainWindow.cpp MainWindowExport.cpp
  HelpDialogs.h HelpDialogs.cpp
  GuardedApplication.h GuardedApplication.cpp
  Commands.h CommandLine.h CommandLine.cpp
  RenderCommand.cpp InfoCommand.cpp GazeCommand.cpp PacsCommand.cpp MovieCommand.cpp
)
target_include_directories(fovea_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fovea_app
  PUBLIC fovea_frame fovea_render fovea_tools fovea_dicom fovea_pacs fovea_studies fovea_resources Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent
  PRIVATE fovea_warnings)

add_executable(fovea main.cpp)
target_link_libraries(fovea PRIVATE fovea_app fovea_warnings)
install(TARGETS fovea RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The gaze plugins come with the program, and it finds the gaze interface
# library (lib/fovea) relative to itself once installed.
add_dependencies(fovea fovea_gaze_plugins)
set_target_properties(fovea PROPERTIES INSTALL_RPATH "$ORIGIN/${FOVEA_BIN_TO_PRIVATE_LIBDIR}")
