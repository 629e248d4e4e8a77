# devices/: device models (what each real unit reports or does). No DDS, no ports.
add_library(satsim_devices src/health.cc src/magnetometer.cc src/gnss.cc src/magnetorquer.cc src/cmg.cc
            src/solar_array_drive.cc src/thruster.cc src/serial_frame.cc src/serial_port.cc src/nmea.cc src/attitude_sensor.cc)
target_include_directories(satsim_devices PUBLIC include)
target_link_libraries(satsim_devices PUBLIC Eigen3::Eigen satsim_astro PRIVATE util)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(devices_test SOURCES test/magnetometer_test.cc test/gnss_test.cc test/actuators_test.cc
                  test/serial_frame_test.cc test/serial_port_test.cc test/nmea_test.cc LIBS satsim_devices)
endif()
