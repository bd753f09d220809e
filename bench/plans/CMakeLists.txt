add_executable(plans_bench plans_bench.cc)
target_link_libraries(plans_bench PRIVATE mural::plans benchmark::benchmark)
mural_apply_warnings(plans_bench)
