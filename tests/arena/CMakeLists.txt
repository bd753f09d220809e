# The arena: both fields against one suite (in-process and a real `mural sim serve` over
# UDP), the in-process connection beside the UDP one, and the skill arena's trials.
foreach(suite field in_process_connection skill_arena soccer_server)
  mural_cc_test(NAME arena_${suite}_test SRCS ${suite}_test.cc DEPS mural::arena LABELS sim system)
  target_compile_definitions(arena_${suite}_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
  add_dependencies(arena_${suite}_test mural)
endforeach()
