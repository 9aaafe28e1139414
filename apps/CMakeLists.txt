add_subdirectory(seamtrack)
add_subdirectory(yrc-sim)
