# The benchmark harness (tests/bench): Fovea vs VTK's mappers. Only --smoke
# runs in the test suite (label bench); the full runs are by hand. The
# harness writes CSV; plots.py (matplotlib) draws the plots from it.
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel
  CommonMath ImagingCore RenderingCore RenderingOpenGL2 RenderingVolume RenderingVolumeOpenGL2)

add_executable(fovea_bench main.cpp CpuSuite.h CpuSuite.cpp GpuSuite.h GpuSuite.cpp HybridSuite.h HybridSuite.cpp OversamplingSuite.h OversamplingSuite.cpp FrameSuite.h FrameSuite.cpp ShadingSuite.h ShadingSuite.cpp ClassificationSuite.h ClassificationSuite.cpp ContextSuite.h ContextSuite.cpp SliceSuite.h SliceSuite.cpp ProjectionSuite.h ProjectionSuite.cpp CutSuite.h CutSuite.cpp JitterSuite.h JitterSuite.cpp SideBySide.h SideBySide.cpp ${PROJECT_SOURCE_DIR}/tests/support/ContextBaselines.cpp ${PROJECT_SOURCE_DIR}/tests/support/ResliceBaseline.cpp BenchCommon.h BenchCommon.cpp BenchReport.h BenchReport.cpp
  VtkBaseline.h VtkBaseline.cpp)
# ITK's filters are the context suite's baselines.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKSmoothing ITKImageGrid)
target_link_libraries(fovea_bench PRIVATE fovea_app ${VTK_LIBRARIES} ${ITK_LIBRARIES} Qt6::Widgets Qt6::Test fovea_warnings)
target_include_directories(fovea_bench SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_include_directories(fovea_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(fovea_bench PRIVATE FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vtk_module_autoinit(TARGETS fovea_bench MODULES ${VTK_LIBRARIES})

add_test(NAME bench_smoke COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24"
  $<TARGET_FILE:fovea_bench> --smoke --out ${CMAKE_CURRENT_BINARY_DIR}/smoke-results)
set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 600
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")

# Issue 3's load benchmark: a vhf-sized DICOM series against reading the same
# files raw, and peak RSS against the voxel bytes.
add_executable(bench_dicomload bench_dicomload.cpp)
target_link_libraries(bench_dicomload PRIVATE fovea_dicom Qt6::Core fovea_warnings)

# What the machine can do for the march: gather throughput and read
# bandwidth on one core (the README's roofline table).
add_executable(bench_roofline bench_roofline.cpp)
target_link_libraries(bench_roofline PRIVATE Qt6::Core fovea_warnings)

# The soak: a series opened, rendered and replaced in one MainWindow, again
# and again; peak RSS per cycle. The suite runs a short one with --check.
add_executable(fovea_soak soak.cpp)
target_link_libraries(fovea_soak PRIVATE fovea_app Qt6::Widgets Qt6::Test fovea_warnings)
target_include_directories(fovea_soak PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/dicom)
# 60 cycles, not 30: the peak after the tenth cycle jumps once by up to
# 4.5 MiB in some runs (before and after the lane-type march alike), which
# over 20 cycles came within 10 % of the leak criterion (half the 512 KiB
# series a cycle) and failed a CI run; over 50 it stays under 80 KiB a cycle.
add_test(NAME bench_soak COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24"
  $<TARGET_FILE:fovea_soak> --cycles 60 --slices 64 --check)
# Leak detection off, as for every DISPLAY test (and bench_smoke): under
# xcb and llvmpipe LeakSanitizer reports 112 bytes from a system library's
# start-up and 1 KiB from libdbus's failed session-bus connection, none of
# it Fovea's; what the soak measures is RSS.
set_tests_properties(bench_soak PROPERTIES LABELS bench TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=xcb;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")

# Issue 17's benchmark: the local index against the loader's header scan, and
# retrieval from a real Orthanc against DCMTK's getscu and movescu (by hand).
find_package(Qt6 REQUIRED COMPONENTS Network)
add_executable(bench_pacs bench_pacs.cpp)
target_link_libraries(bench_pacs PRIVATE fovea_pacs fovea_studies fovea_dicom Qt6::Network Qt6::Test fovea_warnings)
target_include_directories(bench_pacs PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Issue 18's out-of-core measurements through `fovea render` processes: the
# volume cache cold and warm, ROI frame time against the memory budget.
add_executable(bench_outofcore bench_outofcore.cpp BenchReport.h BenchReport.cpp)
target_link_libraries(bench_outofcore PRIVATE fovea_render Qt6::Gui fovea_warnings)
target_compile_definitions(bench_outofcore PRIVATE FOVEA_BINARY="$<TARGET_FILE:fovea>" FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_outofcore fovea)

# Issue 36's movie measurement through `fovea` processes: `fovea movie
# --orbit N` frames a second against `fovea render`'s frame time.
add_executable(bench_movie bench_movie.cpp)
target_link_libraries(bench_movie PRIVATE fovea_render Qt6::Core fovea_warnings)
target_compile_definitions(bench_movie PRIVATE FOVEA_BINARY="$<TARGET_FILE:fovea>" FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_movie fovea)
