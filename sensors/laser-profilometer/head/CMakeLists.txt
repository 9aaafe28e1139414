# The laser head over CAN (docs/profilometer.md, "The head's CAN protocol"; README.md here): the
# CiA 301 codec and the object dictionary (pure functions), the simulated firmware, and the host
# client. Static, position-independent libraries, so that the plugin and the tests link them.
add_library(laser-head-canopen STATIC canopen.cpp head_objects.cpp)
target_include_directories(laser-head-canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(laser-head-canopen PUBLIC seamtrack::can seamtrack::sdk)
set_target_properties(laser-head-canopen PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

# The head's firmware, simulated: NMT, SDO server, heartbeats, thermal model, interlock, faults.
add_library(laser-head-emulator STATIC head_emulator.cpp)
target_include_directories(laser-head-emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(laser-head-emulator PUBLIC laser-head-canopen Threads::Threads)
set_target_properties(laser-head-emulator PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

# The host side: boot, configure, laser by SDO, heartbeats both ways, status and EMCY watched.
add_library(laser-head-client STATIC head_client.cpp)
target_include_directories(laser-head-client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(laser-head-client PUBLIC laser-head-canopen Threads::Threads)
set_target_properties(laser-head-client PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
