cmake_minimum_required(VERSION 3.25)
# C is needed by ITK's HDF5 configuration.
project(Fovea VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Hybrid CPU-GPU volume ray casting workstation for large CT/MR volumes")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

include(GNUInstallDirs)

option(FOVEA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FOVEA_BUILD_TESTS "Build the test suite" ON)
option(FOVEA_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)
option(FOVEA_TSAN "Build with ThreadSanitizer (the tsan preset)" OFF)

find_package(Qt6 6.2 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Test)
find_package(OpenGL REQUIRED)
# CRC-32 of the brick cache (render/BrickFile).
find_package(ZLIB REQUIRED)

add_library(fovea_warnings INTERFACE)
target_compile_options(fovea_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wconversion -Wsign-conversion -Wnull-dereference -Wdouble-promotion -Wformat=2
  -Wimplicit-fallthrough)

if(FOVEA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FOVEA_FUZZ)
  # Every library gets coverage instrumentation; only the fuzz targets link
  # libFuzzer's main (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    "SHELL:-include ${PROJECT_SOURCE_DIR}/tests/fuzz/ItkClangCompat.h")
  add_link_options(-fsanitize=address,undefined)
endif()
if(FOVEA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

add_subdirectory(resources)
add_subdirectory(render)
add_subdirectory(tools)
add_subdirectory(dicom)
add_subdirectory(pacs)
add_subdirectory(studies)
add_subdirectory(frame)
add_subdirectory(app)

if(FOVEA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(packaging/Packaging.cmake)
