# Against the real Soccer Server (rcssserver, found through MURAL_RCSSSERVER or PATH; every
# test skips, saying so, when there is none). Label `rcss`: `ctest -L rcss` before every
# change to agent/, arena/, sim/ or worker/. Its trials run on the server's wall clock
# (50 ms per look-around cycle, 100 ms per real-time cycle) and mostly wait.
mural_cc_test(NAME rcss_test SRCS rcss_test.cc DEPS mural::arena mural::agent absl::strings
  LABELS rcss system)
target_compile_definitions(rcss_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(rcss_test mural mural-coordinator mural-worker)
