# An out-of-tree robot-link plugin, built against the installed seamtrack SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/seamtrack/is/installed
#   cmake --build build
#   SEAMTRACK_PLUGIN_PATH=$PWD/build seamtrack plugins
cmake_minimum_required(VERSION 3.22)
project(example-replay-robot VERSION 1.0.0 LANGUAGES CXX)

find_package(seamtrack 0.1 REQUIRED)

seamtrack_add_plugin(example-replay-robot SOURCES replay_robot.cpp)
