add_subdirectory(plans)
add_subdirectory(sim)
