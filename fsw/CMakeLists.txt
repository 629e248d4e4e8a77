# fsw/: flight-software algorithms, estimators and modes. No DDS, no ports.
# The on-board models (clock, Sun ephemeris, shadow) are the published algorithms of astro/, linked as a
# library: the FSW computes with them from its own sensor data; plant/ (the truth model) it cannot see.
add_library(satsim_fsw src/field_monitor.cc src/attitude_math.cc src/magnetic_control.cc src/safe_mode.cc
            src/cmg_steering.cc src/slew_guidance.cc src/cmg_slew_controller.cc src/telecommands.cc src/orbit_executive.cc)
target_include_directories(satsim_fsw PUBLIC include)
find_package(ZLIB REQUIRED)
target_link_libraries(satsim_fsw PUBLIC Eigen3::Eigen satsim_astro satsim_link)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(fsw_test SOURCES test/field_monitor_test.cc test/attitude_math_test.cc test/magnetic_control_test.cc test/safe_mode_test.cc test/cmg_steering_test.cc test/slew_guidance_test.cc test/cmg_slew_controller_test.cc test/telecommands_test.cc test/orbit_executive_test.cc
                  LIBS satsim_fsw ZLIB::ZLIB)
endif()
