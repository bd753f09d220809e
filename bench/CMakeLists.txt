add_subdirectory(plans)
add_subdirectory(sim)
add_subdirectory(worker)
add_subdirectory(coordinator)
