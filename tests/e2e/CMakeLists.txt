saccade_add_test(e2e_cli_test SOURCES cli_test.cpp LIBS saccade_cli_commands)
target_compile_definitions(e2e_cli_test PRIVATE SACCADE_CLI_PATH="$<TARGET_FILE:saccade-cli>")
add_dependencies(e2e_cli_test saccade-cli)
saccade_add_test(e2e_ttc_cli_test SOURCES ttc_cli_test.cpp LIBS saccade_cli_commands)
saccade_add_test(e2e_calibrate_cli_test SOURCES calibrate_cli_test.cpp calibrate_event_cli_test.cpp LIBS saccade_cli_commands)
saccade_add_test(e2e_event_rgb_calibration_test SOURCES event_rgb_calibration_test.cpp LIBS saccade_cli_commands)
# A simulator run end to end: left out of the sanitizer pass (scripts/test), where it would take minutes.
if(SACCADE_TESTS)
  set_tests_properties(e2e_event_rgb_calibration_test PROPERTIES LABELS slow)
endif()
# A recording beyond 4 GiB / 300 M events, generated and deleted by the test (about a minute).
saccade_add_test(e2e_scale_test SOURCES scale_test.cpp LIBS saccade_engine)
if(SACCADE_TESTS)
  target_compile_definitions(e2e_scale_test PRIVATE SACCADE_CLI_PATH="$<TARGET_FILE:saccade-cli>")
  add_dependencies(e2e_scale_test saccade-cli)
  set_tests_properties(e2e_scale_test PROPERTIES LABELS slow)
endif()
saccade_add_test(e2e_detect_cli_test SOURCES detect_cli_test.cpp LIBS saccade_cli_commands)
saccade_add_test(e2e_annot_cli_test SOURCES annot_cli_test.cpp LIBS saccade_cli_commands)
# OpenEB's standalone RAW decoders (../shared/peers/) read what Saccade writes;
# the test compiles them into its scratch folder in the build tree.
saccade_add_test(e2e_peer_decoder_test SOURCES peer_decoder_test.cpp LIBS saccade_engine)
