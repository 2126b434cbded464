cmake_minimum_required(VERSION 3.20)
# VTK 9.1's config needs the C language (VTK::mpi fails to configure without it).
project(saccade VERSION 0.1.0 LANGUAGES C CXX)

option(SACCADE_GUI "Build the Qt5 + VTK workstation (widgets and the saccade GUI)" ON)
option(SACCADE_TESTS "Build the test suite" ON)
option(SACCADE_BENCH "Build saccade-bench (Google Benchmark)" ON)
option(SACCADE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SACCADE_TSAN "Build with -fsanitize=thread (the threaded jobs and their tests)" OFF)
option(SACCADE_FUZZ "Build the libFuzzer targets of every file reader too (needs clang; everything is built with ASan + UBSan and coverage)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(SACCADE_CCACHE ccache)
if(SACCADE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${SACCADE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SACCADE_CCACHE})
endif()

# The media module (libsaccade_media.so, opened on first use of an image or a
# video) lives in lib/ of the build tree; every executable finds it there.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_BUILD_RPATH ${CMAKE_BINARY_DIR}/lib)
# Installed, they keep the system library folders they were linked against.
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SaccadeHelpers)
include(SaccadeDependencies)

if(SACCADE_TESTS)
  enable_testing()
endif()

add_subdirectory(engine)
add_subdirectory(calibration)
if(SACCADE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SACCADE_GUI)
  add_subdirectory(widgets)
endif()
add_subdirectory(app)
if(SACCADE_TESTS OR SACCADE_BENCH)
  add_subdirectory(tests)
endif()

# The engine and calibration must stay Qt-free: fail the configure step if either
# links a Qt target, directly or through another target.
include(SaccadeCheckNoQt)
saccade_check_no_qt(saccade_engine)
saccade_check_no_qt(saccade_calibration)
if(TARGET _saccade)
  saccade_check_no_qt(_saccade)  # the Python module is a Qt-free front end too
endif()
