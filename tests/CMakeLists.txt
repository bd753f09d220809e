# GoogleTest suites mirroring the source tree, plus fuzz targets (MURAL_FUZZ).
add_subdirectory(base)
add_subdirectory(plans)
add_subdirectory(agent)
add_subdirectory(arena)
add_subdirectory(experiment)
add_subdirectory(worker)
add_subdirectory(coordinator)
add_subdirectory(cluster)
add_subdirectory(cli)
add_subdirectory(deploy)
add_subdirectory(layering)
add_subdirectory(sim)
add_subdirectory(rcss)
if(MURAL_FUZZ)
  add_subdirectory(fuzz)
endif()

# What the sanitizer builds (presets asan and tsan) build and run: the tests labelled
# `concurrency` (threads, processes, gRPC) and the binaries the system tests start.
# (Every mural_cc_test with LABELS ... concurrency adds itself to MURAL_CONCURRENCY_TESTS.)
get_property(concurrency_tests GLOBAL PROPERTY MURAL_CONCURRENCY_TESTS)
add_custom_target(sanitized DEPENDS ${concurrency_tests} mural mural-coordinator mural-worker)
