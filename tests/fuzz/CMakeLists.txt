# libFuzzer targets (preset `asan`, clang). scripts/run-fuzzers runs each for a bounded time.
function(mural_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  mural_apply_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

mural_fuzzer(plan_parser_fuzzer mural::plans)
mural_fuzzer(protocol_parser_fuzzer mural::protocol)
add_custom_target(fuzzers DEPENDS plan_parser_fuzzer protocol_parser_fuzzer)
