# Sensor plugins: one add_subdirectory() per folder (none yet; see README.md).
