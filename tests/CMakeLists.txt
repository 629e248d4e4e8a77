# In one process (`satsim run --inprocess`), in every build: with and without DDS (SATSIM_WITH_DDS).
add_executable(inprocess_test integration/harness.cc inprocess/inprocess_test.cc)
target_include_directories(inprocess_test PRIVATE integration)
target_link_libraries(inprocess_test PRIVATE yaml-cpp nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(inprocess_test PRIVATE SATSIM_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}"
  SATSIM_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin" SATSIM_WITH_DDS=$<IF:$<BOOL:${SATSIM_WITH_DDS}>,1,0>)
set_target_properties(inprocess_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(inprocess_test satsim)
gtest_discover_tests(inprocess_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

if(SATSIM_WITH_DDS)
  add_subdirectory(interop)
  # Integration tests: real processes over DDS, started through the launcher.
  add_executable(integration_test integration/harness.cc integration/tumble_test.cc integration/failure_test.cc
    integration/bridge_test.cc
    integration/safe_mode_reference_test.cc
    integration/cmg_reference_test.cc
    integration/recorder_test.cc
    integration/ground_cli_test.cc
    integration/maintenance_test.cc
    integration/trust_test.cc
    integration/wiring_test.cc
    integration/security_test.cc
    integration/interop_test.cc
    integration/fleet_test.cc
    integration/constellation_test.cc
    integration/ground_link_test.cc
    integration/console_test.cc
    integration/multihost_test.cc)
  target_link_libraries(integration_test PRIVATE satsim_dds satsim_recording satsim_idl satsim_link satsim_astro Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  # (GroundLink.*: the ground system's XTCE decoder of link_test)
  find_package(tinyxml2 REQUIRED)
  target_link_libraries(integration_test PRIVATE tinyxml2::tinyxml2)
  target_include_directories(integration_test PRIVATE ${CMAKE_SOURCE_DIR}/link/test)
  target_compile_definitions(integration_test PRIVATE
    SATSIM_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}" SATSIM_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(integration_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(integration_test satsim satsim-plant satsim-devices satsim-fsw satsim-ground satsim-ground-link satsim-fake-magnetometer satsim-record satsim-replay satsim-export satsim-console
    satsim-cyclone-observer satsim-cyclone-magnetometer)
  # Each test runs several processes: serial, so that two cores are not oversubscribed.
  gtest_discover_tests(integration_test DISCOVERY_TIMEOUT 60
    PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)

  # Containers (docs/docker.md): the images are built once, by a fixture, before the docker tests.
  add_executable(docker_test integration/harness.cc integration/docker_test.cc)
  target_link_libraries(docker_test PRIVATE yaml-cpp nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(docker_test PRIVATE
    SATSIM_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}" SATSIM_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(docker_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(docker_test satsim satsim-plant satsim-devices satsim-fsw satsim-ground satsim-record)
  add_test(NAME docker_images COMMAND ${CMAKE_SOURCE_DIR}/docker/build-images.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(docker_images PROPERTIES FIXTURES_SETUP docker_images RUN_SERIAL TRUE TIMEOUT 1200)
  gtest_discover_tests(docker_test DISCOVERY_TIMEOUT 60
    PROPERTIES RUN_SERIAL TRUE TIMEOUT 900 FIXTURES_REQUIRED docker_images)

  # The fuzz targets, about 20 s each (scripts/fuzz.sh; built by scripts/test.sh into build-fuzz/ with clang).
  add_test(NAME fuzz_short COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh 10)   # 10 s a target in the suite; longer runs: scripts/fuzz.sh 600
  set_tests_properties(fuzz_short PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)


endif()

# The layering rule (docs/layering.md) on the source tree, and on a fixture tree with two breaches, which
# it must refuse (so that the check can fail).
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layering_fixture/fsw/src/breach.cc
  "#include \"satsim/plant/spacecraft_plant.h\"   // the truth model, in the FSW\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layering_fixture/astro/src/breach.cc
  "#include <fastdds/dds/domain/DomainParticipant.hpp>   // the middleware, in a library\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layering_fixture/services/runtime/include/satsim/runtime/node.h
  "#include <fastdds/dds/topic/TopicDataType.hpp>   // the middleware, in the node API\n")
add_test(NAME layering_refuses_a_breach
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_BINARY_DIR}/layering_fixture -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.cmake)
set_tests_properties(layering_refuses_a_breach PROPERTIES
  PASS_REGULAR_EXPRESSION "3 include\\(s\\) break the layering rule.*astro/src/breach.cc: #include fastdds/dds/domain/DomainParticipant.hpp.*fsw/src/breach.cc: #include satsim/plant/spacecraft_plant.h \\(fsw/ may include only.*services/runtime/include/satsim/runtime/node.h: #include fastdds/dds/topic/TopicDataType.hpp \\(the node API")
