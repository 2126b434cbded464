# Test support: the gtest main (seeded RNGs), matchers, generators, data paths
# (the benchmarks use the generators too).
if(SACCADE_TESTS OR SACCADE_BENCH)
  add_library(saccade_test_support STATIC support/test_data.cpp support/generators.cpp support/run_process.cpp support/event_encoders.cpp support/aedat4_writer.cpp support/aedat_legacy_writer.cpp support/motion_generators.cpp support/detection_scenes.cpp support/annotation_sets.cpp support/stream_server.cpp)
  target_include_directories(saccade_test_support PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(saccade_test_support PUBLIC saccade_engine saccade_opencv_media GTest::gtest GTest::gmock
    PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD flatbuffers::flatbuffers)

  add_library(saccade_test_main STATIC support/gtest_main.cpp)
  target_link_libraries(saccade_test_main PUBLIC saccade_test_support)
endif()

if(SACCADE_BENCH)
  add_executable(saccade-bench bench/bench_main.cpp)
  target_include_directories(saccade-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(saccade-bench PRIVATE ${SACCADE_WARNINGS})
  target_link_libraries(saccade-bench PRIVATE saccade_engine saccade_opencv_media benchmark::benchmark)
endif()

# The suites only with SACCADE_TESTS (some set properties of their targets); a
# benchmark-only build (SACCADE_TESTS=OFF, SACCADE_BENCH=ON) has just the benchmarks.
if(SACCADE_TESTS)
  add_subdirectory(engine)
  add_subdirectory(calibration)
  add_subdirectory(e2e)
  add_subdirectory(cmake)
  if(SACCADE_GUI)
    add_subdirectory(app)
  endif()
endif()
add_subdirectory(bench)

# The Python module's tests (pytest), with the build's module and saccade-cli.
if(SACCADE_TESTS AND TARGET _saccade AND Python3_EXECUTABLE)
  add_test(NAME python_test COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_test PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SACCADE_CLI=$<TARGET_FILE:saccade-cli>;SACCADE_SHARED_DIR=${SACCADE_SHARED_DIR};SACCADE_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endif()
