# saccade_add_library(NAME SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# saccade_add_test(NAME SOURCES ... [LIBS ...] [GUI])   GUI tests run under xvfb-run via scripts/test
# saccade_add_bench(SOURCES ... [LIBS ...])             sources are linked into the single saccade-bench

set(SACCADE_WARNINGS -Wall -Wextra)

function(saccade_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${SACCADE_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
endfunction()

function(saccade_add_test name)
  cmake_parse_arguments(ARG "GUI" "" "SOURCES;LIBS" ${ARGN})
  if(NOT SACCADE_TESTS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${SACCADE_WARNINGS})
  if(ARG_GUI)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} saccade_gui_test_main)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} saccade_test_main)
  endif()
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "SACCADE_SHARED_DIR=${SACCADE_SHARED_DIR};SACCADE_SOURCE_DIR=${PROJECT_SOURCE_DIR};SACCADE_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache;XDG_CONFIG_HOME=${PROJECT_BINARY_DIR}/test-config"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(ARG_GUI)
    set_property(TEST ${name} APPEND PROPERTY LABELS gui)
  endif()
endfunction()

function(saccade_add_bench)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT SACCADE_BENCH)
    return()
  endif()
  target_sources(saccade-bench PRIVATE ${ARG_SOURCES})
  target_link_libraries(saccade-bench PRIVATE ${ARG_LIBS})
endfunction()
