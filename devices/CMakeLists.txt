# devices/: device models (what each real unit reports or does). No DDS, no ports.
add_library(satsim_devices src/magnetometer.cc)
target_include_directories(satsim_devices PUBLIC include)
target_link_libraries(satsim_devices PUBLIC Eigen3::Eigen)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(devices_test SOURCES test/magnetometer_test.cc LIBS satsim_devices)
endif()
