# GoogleTest suites mirroring the source tree, plus fuzz targets (MURAL_FUZZ).
add_subdirectory(plans)
add_subdirectory(agent)
add_subdirectory(experiment)
add_subdirectory(cli)
add_subdirectory(sim)
if(MURAL_FUZZ)
  add_subdirectory(fuzz)
endif()
