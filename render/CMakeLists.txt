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
  ContextVolume.h ContextVolume.cpp
)
target_include_directories(fovea_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# ITK resamples the context volume; its headers stay private to render/.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKSmoothing ITKImageGrid)
target_link_libraries(fovea_render PUBLIC Qt6::Core PRIVATE ${ITK_LIBRARIES} fovea_warnings)
target_include_directories(fovea_render SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
set_target_properties(fovea_render PROPERTIES AUTOMOC OFF)
