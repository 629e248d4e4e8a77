# plant/: dynamics and environment models. A library with no DDS and no ports.
add_library(satsim_plant
  src/epoch.cc
  src/ode.cc
  src/kepler.cc
  src/dipole_field.cc
  src/ephemeris.cc
  src/gravity.cc
  src/orbit_propagator.cc
  src/environment_models.cc
  src/spacecraft_plant.cc
  src/igrf.cc)
target_include_directories(satsim_plant PUBLIC include)
target_compile_definitions(satsim_plant PRIVATE SATSIM_PLANT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(satsim_plant PUBLIC Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(plant_test
    SOURCES test/epoch_test.cc test/kepler_test.cc test/dipole_field_test.cc
            test/ephemeris_test.cc test/orbit_propagator_test.cc test/frames_test.cc test/environment_models_test.cc test/spacecraft_plant_test.cc test/igrf_test.cc
    LIBS satsim_plant)
endif()
