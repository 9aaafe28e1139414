# seamtrack-can: CAN frames, the channel contract, and (issue 6) the SocketCAN and slcan backends and
# the pcap capture.
add_library(seamtrack-can INTERFACE)
add_library(seamtrack::can ALIAS seamtrack-can)
target_include_directories(seamtrack-can INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-can INTERFACE seamtrack::sdk)
