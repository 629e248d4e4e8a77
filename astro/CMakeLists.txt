# astro/: the environment and astrodynamics models that the plant, the flight software and the ground
# station all compute with (epoch and time scales, frames and the quaternion convention, constants,
# ephemerides, gravity, the field models, shadow and density, Kepler, the orbit propagator and its ODE
# integrator). No DDS, no ports, no spacecraft truth: fsw/ and groundstation/ link this, never plant/.
add_library(satsim_astro
  src/epoch.cc
  src/ode.cc
  src/kepler.cc
  src/dipole_field.cc
  src/ephemeris.cc
  src/gravity.cc
  src/orbit_propagator.cc
  src/equinoctial.cc
  src/shadow.cc
  src/atmosphere.cc
  src/igrf.cc)
target_include_directories(satsim_astro PUBLIC include)
target_compile_definitions(satsim_astro PRIVATE SATSIM_ASTRO_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(satsim_astro PUBLIC Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(astro_test
    SOURCES test/epoch_test.cc test/kepler_test.cc test/dipole_field_test.cc test/ephemeris_test.cc
            test/orbit_propagator_test.cc test/frames_test.cc test/shadow_and_drag_test.cc test/igrf_test.cc
            test/ode_test.cc test/gravity_test.cc test/equinoctial_test.cc
    LIBS satsim_astro)
endif()
