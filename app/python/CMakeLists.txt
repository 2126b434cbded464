# The `saccade` Python module: _saccade (pybind11) beside the package's Python
# files in build/python/saccade, so that PYTHONPATH=build/python imports it.
# Debian's own Python (where python3-numpy and python3-pytest are), not one on
# PATH from a version manager.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the saccade module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "saccade Python module: off (pybind11-dev / python3-dev not found)")
  return()
endif()
# NO_EXTRAS: no link-time optimisation (a serial LTO pass of the whole engine
# would double the build; the hot loops are in the engine's own objects).
pybind11_add_module(_saccade NO_EXTRAS module.cpp)
target_include_directories(_saccade PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(_saccade PRIVATE ${SACCADE_WARNINGS})
target_link_libraries(_saccade PRIVATE saccade_cli_commands)
set(saccade_py_dir ${CMAKE_BINARY_DIR}/python/saccade)
set_target_properties(_saccade PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${saccade_py_dir})
# saccade-cli beside the module: the pipelines run it as a child process, so that
# Ctrl-C stops them at once (the in-process runner is the fallback).
add_dependencies(_saccade saccade-cli)
add_custom_command(TARGET _saccade POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:saccade-cli> ${saccade_py_dir}/saccade-cli VERBATIM)
foreach(f __init__.py __init__.pyi)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/saccade/${f} ${saccade_py_dir}/${f} COPYONLY)
endforeach()
file(TOUCH ${saccade_py_dir}/py.typed)
# cmake --install: into Python's site-packages (or SACCADE_PYTHON_DIR).
set(SACCADE_PYTHON_DIR "${Python3_SITEARCH}" CACHE PATH "Where cmake --install puts the saccade package")
install(TARGETS _saccade LIBRARY DESTINATION ${SACCADE_PYTHON_DIR}/saccade)
install(PROGRAMS $<TARGET_FILE:saccade-cli> DESTINATION ${SACCADE_PYTHON_DIR}/saccade)
install(FILES saccade/__init__.py saccade/__init__.pyi ${saccade_py_dir}/py.typed DESTINATION ${SACCADE_PYTHON_DIR}/saccade)
