# plant/: the truth model of the spacecraft (orbit + attitude of a gyrostat with panels and CMGs). A
# library with no DDS and no ports, on top of astro/; only the plant node and the plant's tests see it.
add_library(satsim_plant src/spacecraft_plant.cc)
target_include_directories(satsim_plant PUBLIC include)
target_link_libraries(satsim_plant PUBLIC satsim_astro)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(plant_test SOURCES test/spacecraft_plant_test.cc LIBS satsim_plant)
endif()
