# Integration, end-to-end and plugin-boundary tests.
add_subdirectory(fixtures/plugins)
