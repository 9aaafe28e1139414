# The calibration history: every calibration recorded in one SQLite file, and the drift between
# them. A static library for the seamtrack program (calibrate records, history lists); not part of
# the SDK.
find_package(SQLite3 REQUIRED)  # libsqlite3-dev
add_library(seamtrack-history STATIC src/history.cpp)
add_library(seamtrack::history ALIAS seamtrack-history)
target_include_directories(seamtrack-history PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-history
  PUBLIC seamtrack::sdk
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
set_target_properties(seamtrack-history PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(history_tests tests/history_test.cpp)
  # The tests also use the SQLite C API directly, to damage files the way a user could.
  target_link_libraries(history_tests PRIVATE seamtrack-history SQLite::SQLite3 GTest::gtest_main)
  gtest_discover_tests(history_tests DISCOVERY_TIMEOUT 60)
endif()
