# Volume, camera, transfer functions, the optical model and the ray casters.
# Knows nothing of DICOM or widgets.
add_library(fovea_render STATIC
  Vec3.h
  Volume.h Volume.cpp
  Phantom.h Phantom.cpp
  Camera.h Camera.cpp
  TransferFunction.h TransferFunction.cpp
  OpacityCorrection.h
  ClassificationTable.h ClassificationTable.cpp
  MinMaxBlocks.h MinMaxBlocks.cpp
  EmptySpaceMap.h EmptySpaceMap.cpp
  ParallelRows.h ParallelRows.cpp
  RayMarch.h RayMarch.cpp RayMarchAvx2.cpp
  CpuRayCaster.h CpuRayCaster.cpp
  ReferenceRenderer.h ReferenceRenderer.cpp
)
target_include_directories(fovea_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_render PUBLIC Qt6::Core PRIVATE fovea_warnings)
set_target_properties(fovea_render PROPERTIES AUTOMOC OFF)
