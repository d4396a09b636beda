# Volume, camera, transfer functions, the optical model, the CPU ray caster
# and the GL context pass.
# Knows nothing of DICOM or widgets.
add_library(fovea_render STATIC
  Vec3.h
  Volume.h Volume.cpp
  VolumeChecks.h VolumeChecks.cpp
  RegularFile.h RegularFile.cpp
  AtomicFile.h AtomicFile.cpp
  Phantom.h Phantom.cpp
  Camera.h Camera.cpp
  PatientOrientation.h PatientOrientation.cpp
  TransferFunction.h TransferFunction.cpp
  OpacityCorrection.h
  Shading.h Shading.cpp
  ClassificationTable.h ClassificationTable.cpp
  MinMaxBlocks.h MinMaxBlocks.cpp
  VolumeHistogram.h VolumeHistogram.cpp
  SliceImage.h SliceImage.cpp
  ObliqueSlice.h ObliqueSlice.cpp
  EmptySpaceMap.h EmptySpaceMap.cpp
  Preintegration.h Preintegration.cpp
  PreparedTransferFunction.h PreparedTransferFunction.cpp
  ParallelRows.h ParallelRows.cpp
  Blend.h Blend.cpp
  Cuts.h Cuts.cpp
  MarchKernel.h MarchKernel.cpp
  RayMarch.h RayMarch.cpp
  march/Kernels.h march/Packet.h march/Shade.h march/PostMarch.h march/SegmentMarch.h march/ProjectionMarch.h
  march/ScalarLanes.h march/Avx2Lanes.h march/Avx512Lanes.h march/Transpose8.h march/KernelTarget.h
  march/KernelScalar.cpp march/KernelAvx2.cpp march/KernelAvx512.cpp
  VoxelWindow.h
  BrickFile.h BrickFile.cpp
  VolumeCache.h VolumeCache.cpp
  VoxelResidency.h VoxelResidency.cpp
  RayFootprint.h RayFootprint.cpp
  CpuRayCaster.h CpuRayCaster.cpp
  ReferenceRenderer.h ReferenceRenderer.cpp
  ContextFilter.h ContextFilter.cpp
  ContextVolume.h ContextVolume.cpp
  ContextSlabQueue.h ContextSlabQueue.cpp
  GlContext.h GlContext.cpp
  GlRayCaster.h GlRayCaster.cpp
  ContextPass.h ContextPass.cpp
  FullResolutionCache.h FullResolutionCache.cpp
  TransferFunctionCache.h TransferFunctionCache.cpp
  Median.h
)
target_include_directories(fovea_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The GL context pass needs Qt's GL classes; its shaders live in resources/.
target_link_libraries(fovea_render PUBLIC Qt6::Core Qt6::Gui Qt6::OpenGL PRIVATE fovea_resources fovea_warnings ZLIB::ZLIB)
set_target_properties(fovea_render PROPERTIES AUTOMOC OFF)
# The kernels agree bit for bit only without contraction into FMA (ISO
# mode's default, stated here so that no flag can change it).
set_source_files_properties(march/KernelScalar.cpp march/KernelAvx2.cpp march/KernelAvx512.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
