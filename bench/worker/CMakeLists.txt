add_executable(trial_bench trial_bench.cc)
target_link_libraries(trial_bench PRIVATE mural::worker mural::plans benchmark::benchmark)
mural_apply_warnings(trial_bench)
