# Detector and optimiser plugins: one add_subdirectory() per folder (see README.md).
add_subdirectory(profile-features)
add_subdirectory(cone-plate)
add_subdirectory(lap-seam)
add_subdirectory(v-groove)
add_subdirectory(calibration-testing)
add_subdirectory(calibration-powell)
add_subdirectory(calibration-lm)
add_subdirectory(multilayer-fill)
