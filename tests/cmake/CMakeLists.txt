# The configure-time Qt check must catch Qt reached through another target, and
# pass a clean closure. Each test configures a tiny fixture project.
foreach(mode leaky clean)
  add_test(NAME cmake_no_qt_check_${mode}
    COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/no_qt_fixture
            -B ${CMAKE_CURRENT_BINARY_DIR}/no_qt_${mode} -G Ninja
            -DSACCADE_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DFIXTURE_MODE=${mode})
endforeach()
set_tests_properties(cmake_no_qt_check_leaky PROPERTIES
  PASS_REGULAR_EXPRESSION "fixture_engine links Qt through 'Qt5::Core'")
set_tests_properties(cmake_no_qt_check_clean PROPERTIES
  PASS_REGULAR_EXPRESSION "fixture_engine: link closure is Qt-free")
