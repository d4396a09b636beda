# fovea_add_test(NAME tst_x SOURCES ... LIBS ... LABELS unit|gl|gui [DISPLAY])
# DISPLAY tests run under Xvfb with a wide screen (1440-pixel views) and with
# leak detection off, since Mesa's own allocations are reported.
find_program(XVFB_RUN xvfb-run)
function(fovea_add_test)
  cmake_parse_arguments(T "DISPLAY" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} Qt6::Test fovea_warnings)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${T_NAME} PRIVATE
    FOVEA_BINARY="$<TARGET_FILE:fovea>"
    FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(T_DISPLAY)
    if(NOT XVFB_RUN)
      message(FATAL_ERROR "xvfb-run is needed for ${T_NAME}: run packaging/install-deps.sh")
    endif()
    add_test(NAME ${T_NAME} COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:${T_NAME}>)
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;QT_QPA_PLATFORM=xcb")
  else()
    add_test(NAME ${T_NAME} COMMAND ${T_NAME})
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT
      "QT_QPA_PLATFORM=offscreen;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600)
endfunction()
