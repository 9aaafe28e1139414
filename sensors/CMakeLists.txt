# Sensor plugins: one add_subdirectory() per folder; see README.md.
add_subdirectory(line-extraction)
add_subdirectory(simulated-profilometer)
add_subdirectory(laser-profilometer)
