# The synthetic observation table both calibration optimisers are tested on (tests only).
if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_library(calibration-test-table STATIC synthetic_plate.cpp)
  target_include_directories(calibration-test-table PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(calibration-test-table PUBLIC seamtrack::sdk seamtrack-virtual)
endif()
