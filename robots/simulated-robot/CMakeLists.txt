seamtrack_add_plugin(simulated-robot SOURCES simulated_robot.cpp)
