# Runs the real `mural` binary as a user would and checks exit codes and output.
mural_cc_test(NAME cli_plan_commands_test SRCS plan_commands_test.cc DEPS mural::plans LABELS system)
target_compile_definitions(cli_plan_commands_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_plan_commands_test mural)
mural_cc_test(NAME cli_agent_commands_test SRCS agent_commands_test.cc DEPS GTest::gmock LABELS system)
target_compile_definitions(cli_agent_commands_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_agent_commands_test mural)
