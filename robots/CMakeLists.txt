add_subdirectory(simulated-robot)
add_subdirectory(yaskawa)
