# seamtrack-gpio: the trigger line (docs/profilometer.md). The libgpiod 1.6 backend is always built
# and linked, so that API misuse breaks the build on machines without GPIO; the simulated line
# serves the virtual cell and the tests.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBGPIODCXX REQUIRED IMPORTED_TARGET libgpiodcxx)

add_library(seamtrack-gpio STATIC
  src/gpiod_trigger.cpp
  src/simulated_trigger.cpp
  src/trigger.cpp)
add_library(seamtrack::gpio ALIAS seamtrack-gpio)
target_include_directories(seamtrack-gpio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-gpio PUBLIC seamtrack::sdk PRIVATE PkgConfig::LIBGPIODCXX)
set_target_properties(seamtrack-gpio PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  # The TriggerLine contract against the simulated line (on the system clock and on a simulated
  # one), and the parts of the libgpiod backend that need no chip.
  add_executable(gpio_tests tests/trigger_contract.cpp tests/simulated_trigger_test.cpp
                            tests/gpiod_trigger_test.cpp)
  target_include_directories(gpio_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(gpio_tests PRIVATE seamtrack-gpio GTest::gtest_main)
  gtest_discover_tests(gpio_tests DISCOVERY_TIMEOUT 60)

  # The same contract against a real chip with an output wired to an input. Without one (no
  # /dev/gpiochipN, or SEAMTRACK_GPIO_CHIP/_OUT/_IN unset) it exits 77, which ctest shows as skipped.
  add_executable(gpio_hardware_tests tests/trigger_contract.cpp tests/gpiod_hardware_main.cpp)
  target_link_libraries(gpio_hardware_tests PRIVATE seamtrack-gpio GTest::gtest)
  add_test(NAME gpio.hardware_contract COMMAND gpio_hardware_tests)
  set_tests_properties(gpio.hardware_contract PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()
