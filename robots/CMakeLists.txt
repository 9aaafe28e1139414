add_subdirectory(simulated-robot)
