# saccade-cli: the headless front end of the engine.
add_library(saccade_cli_commands STATIC
  cli/annot_command.cpp
  cli/batch/batch_command.cpp
  cli/batch/manifest.cpp
  cli/batch/merge.cpp
  cli/batch/plan.cpp
  cli/batch/runner.cpp
  cli/batch/slurm.cpp
  cli/batch/status.cpp
  cli/calibrate_command.cpp
  cli/calibrate_event.cpp
  cli/cli_app.cpp
  cli/commands.cpp
  cli/cache_command.cpp
  cli/convert_command.cpp
  cli/demo_command.cpp
  cli/detect_command.cpp
  cli/eval_command.cpp
  cli/info_command.cpp
  cli/input_options.cpp
  cli/live_commands.cpp
  cli/render_command.cpp
  cli/train_command.cpp
  cli/ttc_command.cpp
)
target_include_directories(saccade_cli_commands PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(saccade_cli_commands PRIVATE ${SACCADE_WARNINGS})
target_link_libraries(saccade_cli_commands PUBLIC saccade_engine saccade_calibration CLI11::CLI11)

add_executable(saccade-cli cli/main.cpp)
option(SACCADE_PYTHON "Build the saccade Python module (pybind11)" ON)
if(SACCADE_PYTHON)
  add_subdirectory(python)
endif()
target_compile_options(saccade-cli PRIVATE ${SACCADE_WARNINGS})
target_link_libraries(saccade-cli PRIVATE saccade_cli_commands)

if(SACCADE_GUI)
  set(CMAKE_AUTOMOC ON)
  set(CMAKE_AUTORCC ON)
  add_library(saccade_app STATIC
    gui/annotation_controller.cpp
    gui/annotation_panel.cpp
    gui/annotation_tool.cpp
    gui/calibration_job.cpp
    gui/calibration_results.cpp
    gui/calibration_verify.cpp
    gui/calibration_wizard.cpp
    gui/roi_tool.cpp
    gui/app_options.cpp
    gui/detection_job.cpp
    gui/dock_fit.cpp
    gui/detection_panel.cpp
    gui/main_window.cpp
    gui/main_window_live.cpp
    gui/live_controller.cpp
    gui/sequence_job.cpp
    gui/gui_handover.cpp
    gui/cache_dialog.cpp
    gui/text_import_dialog.cpp
    gui/sequence_views.cpp
    gui/source_watcher.cpp
    gui/timeline_controller.cpp
    gui/timeline_panel.cpp
    gui/ttc_job.cpp
    gui/ttc_panel.cpp
    gui/recent_files.cpp
    gui/screenshot.cpp
    gui/theme.cpp
    gui/form_state.cpp
    gui/view_menu.cpp
    gui/demo_controller.cpp
    gui/session_controller.cpp
    ${PROJECT_SOURCE_DIR}/resources/saccade.qrc
  )
  target_include_directories(saccade_app PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(saccade_app PRIVATE ${SACCADE_WARNINGS})
  target_link_libraries(saccade_app PUBLIC saccade_widgets saccade_engine saccade_calibration)

  add_executable(saccade gui/main.cpp)
  target_compile_options(saccade PRIVATE ${SACCADE_WARNINGS})
  target_link_libraries(saccade PRIVATE saccade_app)
  vtk_module_autoinit(TARGETS saccade MODULES ${VTK_LIBRARIES})
endif()

# `cmake --install build --prefix P`: P/bin/saccade-cli (and saccade), and the
# media module in P/lib/saccade, where engine/core/media.cpp looks beside bin/.
install(TARGETS saccade-cli RUNTIME DESTINATION bin)
if(SACCADE_GUI)
  install(TARGETS saccade RUNTIME DESTINATION bin)
endif()
install(TARGETS saccade_media LIBRARY DESTINATION lib/saccade)
