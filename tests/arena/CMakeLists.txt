# The arena: both fields against one suite (in-process and a real `mural sim serve` over
# UDP), the in-process connection beside the UDP one, and the skill arena's trials.
foreach(suite field in_process_connection skill_arena soccer_server)
  mural_cc_test(NAME arena_${suite}_test SRCS ${suite}_test.cc DEPS mural::arena LABELS sim system)
  target_compile_definitions(arena_${suite}_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
  add_dependencies(arena_${suite}_test mural)
endforeach()
# Players and trials on a real-time `mural sim serve` (no --synch): Appendix C's
# synchronization, missed cycles, a trial with a thread per player (so under the sanitizers
# too). Serial: its subject is the server's clock, which other tests' load would shift.
mural_cc_test(NAME arena_realtime_test SRCS realtime_test.cc DEPS mural::arena mural::worker
  LABELS sim system concurrency SERIAL)
target_compile_definitions(arena_realtime_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(arena_realtime_test mural)
