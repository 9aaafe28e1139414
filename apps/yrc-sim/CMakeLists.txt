# yrc-sim: the Yaskawa HSES controller emulator as a program (robots/yaskawa: yrc-emulator).
add_executable(yrc-sim main.cpp)
target_link_libraries(yrc-sim PRIVATE yrc-emulator CLI11::CLI11)
install(TARGETS yrc-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
