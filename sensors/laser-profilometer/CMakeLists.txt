# The laser profilometer (issue 6; design: docs/profilometer.md): the head over CAN (head/), the
# GenICam camera through Aravis (camera/), and the plugin that composes them with the GPIO trigger.
add_subdirectory(head)
add_subdirectory(camera)
