add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE mural::sim benchmark::benchmark)
mural_apply_warnings(sim_bench)
