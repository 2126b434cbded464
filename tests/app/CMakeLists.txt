add_library(saccade_gui_test_main STATIC ../support/gui_test_main.cpp)
target_link_libraries(saccade_gui_test_main PUBLIC saccade_test_support saccade_app Qt5::Test)

saccade_add_test(app_main_window_test GUI SOURCES main_window_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_main_window_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_screenshot_e2e_test GUI SOURCES screenshot_e2e_test.cpp LIBS saccade_app)
target_compile_definitions(app_screenshot_e2e_test PRIVATE SACCADE_GUI_PATH="$<TARGET_FILE:saccade>")
add_dependencies(app_screenshot_e2e_test saccade)
vtk_module_autoinit(TARGETS app_screenshot_e2e_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_timeline_test GUI SOURCES timeline_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_timeline_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_ttc_panel_test GUI SOURCES ttc_panel_test.cpp LIBS saccade_app saccade_cli_commands)
vtk_module_autoinit(TARGETS app_ttc_panel_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_detection_panel_test GUI SOURCES detection_panel_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_detection_panel_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_annotation_test GUI SOURCES annotation_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_annotation_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_responsiveness_test GUI SOURCES responsiveness_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_responsiveness_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_calibration_wizard_test GUI SOURCES calibration_wizard_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_calibration_wizard_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_text_import_test GUI SOURCES text_import_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_text_import_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_layout_test GUI SOURCES layout_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_layout_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_cache_dialog_test GUI SOURCES cache_dialog_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_cache_dialog_test MODULES ${VTK_LIBRARIES})

saccade_add_test(app_live_test GUI SOURCES live_test.cpp LIBS saccade_app)
vtk_module_autoinit(TARGETS app_live_test MODULES ${VTK_LIBRARIES})
# Both measure the event loop's gaps while work runs behind it: on a 2-core machine a
# concurrent test takes the core the worker needs, so they run alone.
set_tests_properties(app_live_test app_responsiveness_test PROPERTIES RUN_SERIAL TRUE)
