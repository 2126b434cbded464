saccade_add_test(e2e_cli_test SOURCES cli_test.cpp LIBS saccade_cli_commands)
target_compile_definitions(e2e_cli_test PRIVATE SACCADE_CLI_PATH="$<TARGET_FILE:saccade-cli>")
add_dependencies(e2e_cli_test saccade-cli)
saccade_add_test(e2e_ttc_cli_test SOURCES ttc_cli_test.cpp LIBS saccade_cli_commands)
