# fsw/: flight-software algorithms, estimators and modes. No DDS, no ports.
add_library(satsim_fsw src/field_monitor.cc)
target_include_directories(satsim_fsw PUBLIC include)
target_link_libraries(satsim_fsw PUBLIC Eigen3::Eigen)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(fsw_test SOURCES test/field_monitor_test.cc LIBS satsim_fsw)
endif()
