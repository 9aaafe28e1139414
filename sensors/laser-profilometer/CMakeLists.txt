# The laser profilometer (issue 6; design: docs/profilometer.md): the head over CAN (head/), the
# GenICam camera through Aravis (camera/), and the plugin that composes them with the GPIO trigger.
add_subdirectory(head)
add_subdirectory(camera)

# The plugin: camera, head and trigger composed from the manifest; on the virtual cell, the fake
# camera, the simulated head and the simulated trigger line.
seamtrack_add_plugin(laser-profilometer SOURCES laser_profilometer.cpp)
target_link_libraries(laser-profilometer PRIVATE laser-profilometer-camera laser-head-client
                      laser-head-emulator seamtrack::can seamtrack::gpio line-extraction
                      seamtrack-virtual)
