# Runs the real `mural` binary as a user would and checks exit codes and output.
mural_cc_test(NAME cli_plan_commands_test SRCS plan_commands_test.cc DEPS mural::plans LABELS system)
target_compile_definitions(cli_plan_commands_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_plan_commands_test mural)
mural_cc_test(NAME cli_agent_commands_test SRCS agent_commands_test.cc DEPS GTest::gmock LABELS system)
target_compile_definitions(cli_agent_commands_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_agent_commands_test mural)
mural_cc_test(NAME cli_run_command_test SRCS run_command_test.cc LABELS system)
target_compile_definitions(cli_run_command_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_run_command_test mural)
mural_cc_test(NAME cli_flags_test SRCS flags_test.cc DEPS absl::strings LABELS system)
target_compile_definitions(cli_flags_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(cli_flags_test mural)
# The progress renderer and a local run's Job, in process (a ManualClock, no terminal).
mural_cc_test(NAME cli_progress_test SRCS progress_test.cc DEPS mural::cli_commands)
mural_cc_test(NAME cli_local_job_test SRCS local_job_test.cc DEPS mural::cli_commands)
# `mural run`'s progress on stderr: bars on a pseudo-terminal (UTF-8 and ASCII), plain lines
# on a pipe, with NO_COLOR and with TERM=dumb; stdout and the files unchanged.
add_test(NAME cli_run_progress_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_progress_test.py $<TARGET_FILE:mural>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_run_progress_test PROPERTIES LABELS "system" TIMEOUT 600)
