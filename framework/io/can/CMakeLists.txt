# seamtrack-can: CAN frames and the channel contract (can.hpp), the SocketCAN record codec and the
# kernel's filter rules, the CAN_RAW opener and the fd channel, slcan (Lawicel ASCII) over a serial
# port or pty, and the pcap capture. Static and position independent: sensor plugins link it in.
add_library(seamtrack-can STATIC
  src/can_codec.cpp
  src/socketcan.cpp
  src/slcan.cpp
  src/can_pcap.cpp
  src/fd_wait.cpp)
add_library(seamtrack::can ALIAS seamtrack-can)
target_include_directories(seamtrack-can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-can PUBLIC seamtrack::sdk)
set_target_properties(seamtrack-can PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(can_tests
    tests/can_codec_test.cpp
    tests/socketcan_test.cpp
    tests/slcan_test.cpp
    tests/can_pcap_test.cpp
    tests/can_fuzz_test.cpp)
  target_link_libraries(can_tests PRIVATE seamtrack-can GTest::gtest_main)
  # python3-can is packaged for Debian's own interpreter: prefer /usr/bin/python3 to any other.
  find_program(SEAMTRACK_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT SEAMTRACK_SYSTEM_PYTHON3)
    set(SEAMTRACK_SYSTEM_PYTHON3 python3)
  endif()
  target_compile_definitions(can_tests PRIVATE
    SEAMTRACK_CAN_PYTHON3="${SEAMTRACK_SYSTEM_PYTHON3}"
    SEAMTRACK_CAN_SLCAN_PEER="${CMAKE_CURRENT_SOURCE_DIR}/tests/slcan_python_peer.py")
  gtest_discover_tests(can_tests DISCOVERY_TIMEOUT 60)

  # Each public header compiles on its own (built with can_tests).
  file(GLOB can_headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include
       ${CMAKE_CURRENT_SOURCE_DIR}/include/seamtrack/io/*.hpp)
  set(can_header_sources)
  foreach(header ${can_headers})
    string(MAKE_C_IDENTIFIER ${header} stem)
    set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${stem}.cpp)
    file(WRITE ${source} "#include \"${header}\"\n#include \"${header}\"  // include guard\n")
    list(APPEND can_header_sources ${source})
  endforeach()
  add_library(can_headers_compile_alone OBJECT ${can_header_sources})
  target_link_libraries(can_headers_compile_alone PRIVATE seamtrack-can)
  add_dependencies(can_tests can_headers_compile_alone)
endif()
