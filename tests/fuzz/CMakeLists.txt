# Fuzz targets (one per parser). Each target's source defines
# LLVMFuzzerTestOneInput and is built twice:
#  - <name>_replay: with the normal compiler and ReplayMain.cpp, replaying
#    the seed corpus in corpus/<name>; registered with CTest (label fuzz), so
#    the README test command replays every corpus under ASan and UBSan;
#  - <name>: the libFuzzer binary, only in the `fuzz` preset (clang,
#    -fsanitize=fuzzer,address,undefined); tests/fuzz/run.sh drives those.
add_custom_target(fovea_fuzzers)

function(fovea_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_replay ${F_SOURCES} ReplayMain.cpp)
  target_link_libraries(${name}_replay PRIVATE ${F_LIBS} fovea_warnings)
  target_include_directories(${name}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name}_corpus COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  if(FOVEA_FUZZ)
    add_executable(${name} ${F_SOURCES})
    target_link_libraries(${name} PRIVATE ${F_LIBS} fovea_warnings)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fovea_fuzzers ${name})
  endif()
endfunction()

find_package(Qt6 REQUIRED COMPONENTS Core)

# One line per target, added with the parser it covers:
# fovea_fuzz_target(fuzz_<parser> SOURCES fuzz_<parser>.cpp LIBS <libraries>)
fovea_fuzz_target(fuzz_dicom_file SOURCES fuzz_dicom_file.cpp FuzzSupport.h LIBS fovea_dicom)
fovea_fuzz_target(fuzz_dicomdir SOURCES fuzz_dicomdir.cpp FuzzSupport.h LIBS fovea_dicom)
fovea_fuzz_target(fuzz_scene_json SOURCES fuzz_scene_json.cpp FuzzSupport.h LIBS fovea_frame)
fovea_fuzz_target(fuzz_preset_list SOURCES fuzz_preset_list.cpp FuzzSupport.h LIBS fovea_app)

# Writes the DICOM and DICOMDIR seed corpora (run by hand; see make_seeds.cpp).
add_executable(fovea_fuzz_seeds make_seeds.cpp)
target_link_libraries(fovea_fuzz_seeds PRIVATE fovea_dicom Qt6::Core fovea_warnings)
target_include_directories(fovea_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/dicom)

# NRRD / MetaImage / NIfTI headers through readVolumeFile. ITK_USE_FILE
# registers the IO factories the reader finds the formats through.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
fovea_fuzz_target(fuzz_volume_header SOURCES fuzz_volume_header.cpp FuzzSupport.h LIBS fovea_dicom ${ITK_LIBRARIES})
fovea_fuzz_target(fuzz_replay_csv SOURCES fuzz_replay_csv.cpp LIBS fovea_gaze_replay_core fovea_tools)
fovea_fuzz_target(fuzz_opengaze_record SOURCES fuzz_opengaze_record.cpp LIBS fovea_gaze_opengaze_core)
fovea_fuzz_target(fuzz_pacs_node SOURCES fuzz_pacs_node.cpp LIBS fovea_pacs)
fovea_fuzz_target(fuzz_multipart SOURCES fuzz_multipart.cpp LIBS fovea_pacs)
fovea_fuzz_target(fuzz_dicom_json SOURCES fuzz_dicom_json.cpp LIBS fovea_pacs)
fovea_fuzz_target(fuzz_brick_file SOURCES fuzz_brick_file.cpp FuzzSupport.h LIBS fovea_render)
