# Hardware I/O that sensor plugins share: CAN (SocketCAN, slcan, pcap capture) and the GPIO trigger
# line (libgpiod 1.6, simulated). Each part is a static, position-independent library of its own.
add_subdirectory(can)
add_subdirectory(gpio)
