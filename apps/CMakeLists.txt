add_subdirectory(seamtrack)
