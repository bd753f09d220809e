# Where skills and plans are played: fields (an in-process sim::World, or a Soccer Server over
# UDP with a trainer), the in-process connection, and the skill arena with its randomized
# trials -> mural_arena. Uses the agents and the simulator; the agent tests and `mural bench
# skills` link it without the worker.
mural_cc_library(NAME arena
  SRCS in_process_connection.cc field.cc skill_arena.cc soccer_server.cc realtime_bench.cc
  PUBLIC_DEPS mural::agent mural::sim absl::status absl::statusor
  DEPS mural::base absl::strings absl::time Threads::Threads
)
