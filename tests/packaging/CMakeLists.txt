# The .deb check runs on optimised builds only: an ASan binary is no package.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME tst_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tst_package.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
  set_tests_properties(tst_package PROPERTIES LABELS package TIMEOUT 900 RUN_SERIAL ON)
endif()
