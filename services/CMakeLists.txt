# services/: everything that runs. The runtime (ports, buses, host, scenario), the nodes that wrap the
# libraries, and the executables.
set(SATSIM_PROFILE_SRC ${CMAKE_CURRENT_SOURCE_DIR}/runtime/dds/satsim_profiles.xml)
set(SATSIM_PROFILE_INSTALLED ${CMAKE_BINARY_DIR}/share/satsim/satsim_profiles.xml)
configure_file(${SATSIM_PROFILE_SRC} ${SATSIM_PROFILE_INSTALLED} COPYONLY)

# The node API and the in-process runner: no middleware (SATSIM_WITH_DDS=OFF builds it alone).
add_library(satsim_runtime
  runtime/src/log.cc
  runtime/src/files.cc
  runtime/src/csv_line.cc
  runtime/src/config.cc
  runtime/src/scenario.cc
  runtime/src/pacing.cc
  runtime/src/run_id.cc
  runtime/src/topic_table.cc
  runtime/src/message_types.cc
  runtime/src/raw_sample.cc
  runtime/src/node.cc
  runtime/src/inprocess_bus.cc
  runtime/src/fiber.cc
  runtime/src/host.cc
  runtime/src/host_startup.cc
  runtime/src/host_clock.cc
  runtime/src/host_control.cc)
target_include_directories(satsim_runtime PUBLIC runtime/include)
target_link_libraries(satsim_runtime PUBLIC satsim_idl satsim_astro spdlog::spdlog yaml-cpp nlohmann_json::nlohmann_json
  Eigen3::Eigen Threads::Threads fastcdr)

# DDS Security's files (docs/security.md): certificates, keys, signed documents, the identity folders. No DDS.
add_library(satsim_security security/src/pki.cc security/src/documents.cc security/src/identity.cc security/src/init.cc)
target_include_directories(satsim_security PUBLIC security/include)
target_link_libraries(satsim_security PUBLIC satsim_runtime OpenSSL::Crypto yaml-cpp)
if(SATSIM_BUILD_TESTS)
  satsim_add_test(security_test SOURCES security/test/security_test.cc LIBS satsim_security)
endif()

# The DDS adapter: the bus behind the same interface, the type support, the recording tap.
if(SATSIM_WITH_DDS)
  add_library(satsim_dds runtime/src/dds_bus.cc runtime/src/dds_types.cc runtime/src/raw_type.cc)
  target_link_libraries(satsim_dds PUBLIC satsim_runtime satsim_security fastrtps fastcdr)
  target_compile_definitions(satsim_dds PRIVATE
    SATSIM_INSTALLED_PROFILE="${SATSIM_PROFILE_INSTALLED}" SATSIM_SOURCE_PROFILE="${SATSIM_PROFILE_SRC}")
endif()

# The recorder: recording file library (SQLite) and satsim-record.
set(SATSIM_IDL_TEXT ${CMAKE_BINARY_DIR}/generated/satsim_idl_text.h)
add_custom_command(OUTPUT ${SATSIM_IDL_TEXT}
  COMMAND ${CMAKE_COMMAND} -DIDL=${CMAKE_SOURCE_DIR}/idl/satsim.idl -DOUT=${SATSIM_IDL_TEXT}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/recorder/embed_idl.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/satsim.idl ${CMAKE_CURRENT_SOURCE_DIR}/recorder/embed_idl.cmake)
add_library(satsim_recording recorder/recording.cc recorder/idl_schema.cc ${SATSIM_IDL_TEXT})
target_include_directories(satsim_recording PUBLIC recorder ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(satsim_recording PUBLIC SQLite::SQLite3)
add_library(satsim_nodes
  nodes/src/registry.cc
  nodes/src/ccsds_link_node.cc
  nodes/src/plant_node.cc
  nodes/src/magnetometer_node.cc
  nodes/src/fsw_monitor_node.cc
  nodes/src/device_node.cc
  nodes/src/gnss_node.cc
  nodes/src/attitude_sensor_node.cc
  nodes/src/magnetorquer_node.cc
  nodes/src/cmg_node.cc
  nodes/src/solar_array_drive_node.cc
  nodes/src/thruster_node.cc
  nodes/src/magnetometer_bridge_node.cc
  nodes/src/gnss_nmea_bridge_node.cc
  nodes/src/safe_mode_node.cc
  nodes/src/safe_mode_evaluator_node.cc
  nodes/src/cmg_slew_node.cc
  nodes/src/cmg_slew_evaluator_node.cc
  nodes/src/replay_node.cc nodes/src/observer_node.cc
  nodes/src/maintenance_setup.cc
  nodes/src/orbit_fsw_node.cc
  nodes/src/ground_station_node.cc
  nodes/src/maintenance_evaluator_node.cc
  nodes/src/contact_evaluator_node.cc
  nodes/src/security_roles.cc)
target_include_directories(satsim_nodes PUBLIC nodes/include)
target_link_libraries(satsim_nodes PUBLIC satsim_runtime satsim_security satsim_plant satsim_devices satsim_fsw satsim_ground satsim_recording)

add_executable(satsim-export apps/export_main.cc)
target_link_libraries(satsim-export PRIVATE satsim_recording CLI11::CLI11)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(recording_test SOURCES recorder/test/idl_schema_test.cc recorder/test/crafted_recording_test.cc
                  LIBS satsim_recording satsim_runtime)
endif()

# The live console (docs/console.md): the Foxglove WebSocket protocol and the console's own page, on one
# loopback port (civetweb). The library has no DDS; satsim-console (below) feeds it from a run or a recording.
# (Debian 12's civetweb CMake config names the civetweb server program, another package: the library directly.)
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
add_library(satsim_civetweb INTERFACE)
target_include_directories(satsim_civetweb INTERFACE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(satsim_civetweb INTERFACE ${CIVETWEB_LIBRARY} ${CMAKE_DL_LIBS})
file(GLOB SATSIM_WEB_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/console/web/*)
set(SATSIM_WEB_HEADER ${CMAKE_BINARY_DIR}/generated/satsim_web_files.h)
string(REPLACE ";" "|" SATSIM_WEB_FILE_LIST "${SATSIM_WEB_FILES}")
add_custom_command(OUTPUT ${SATSIM_WEB_HEADER}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${SATSIM_WEB_FILE_LIST}" -DOUT=${SATSIM_WEB_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/console/embed_web.cmake
  DEPENDS ${SATSIM_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/console/embed_web.cmake VERBATIM)
add_library(satsim_console console/src/foxglove.cc console/src/hub.cc console/src/figures.cc console/src/web_server.cc
  ${SATSIM_WEB_HEADER})
target_include_directories(satsim_console PUBLIC console/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(satsim_console PUBLIC satsim_recording satsim_fsw satsim_astro satsim_civetweb spdlog::spdlog
  nlohmann_json::nlohmann_json)
if(SATSIM_BUILD_TESTS)
  satsim_add_test(console_test SOURCES console/test/foxglove_test.cc console/test/hub_test.cc LIBS satsim_console satsim_runtime)
endif()

add_executable(satsim-fake-magnetometer apps/fake_magnetometer_main.cc)
target_link_libraries(satsim-fake-magnetometer PRIVATE satsim_devices CLI11::CLI11)

# The launcher; without DDS it runs scenarios in one process only (`satsim run --inprocess`).
add_executable(satsim apps/satsim_main.cc apps/launcher/supervisor.cc apps/launcher/verdict.cc
  apps/launcher/docker_mode.cc apps/launcher/reaper.cc apps/launcher/recording_commands.cc
  apps/launcher/security_setup.cc)
target_include_directories(satsim PRIVATE apps)
target_link_libraries(satsim PRIVATE satsim_nodes satsim_recording CLI11::CLI11)
if(SATSIM_WITH_DDS)
  target_link_libraries(satsim PRIVATE satsim_dds)   # (the shared-memory check before a run)
endif()
target_compile_definitions(satsim PRIVATE SATSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SATSIM_WITH_DDS=$<IF:$<BOOL:${SATSIM_WITH_DDS}>,1,0>)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(runtime_test
    SOURCES runtime/test/scenario_test.cc runtime/test/fleet_test.cc runtime/test/host_test.cc runtime/test/topic_table_test.cc runtime/test/raw_sample_test.cc runtime/test/csv_line_test.cc
    runtime/test/fiber_test.cc
    LIBS satsim_nodes)
  satsim_add_test(nodes_test SOURCES nodes/test/plant_node_test.cc nodes/test/device_nodes_test.cc nodes/test/ports_test.cc
    nodes/test/kind_nodes_test.cc nodes/test/security_roles_test.cc
    LIBS satsim_nodes)
  # (the bridge's unit under test is the fake magnetometer program)
  target_compile_definitions(nodes_test PRIVATE SATSIM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(nodes_test satsim-fake-magnetometer)
endif()

if(SATSIM_WITH_DDS)
  foreach(exe satsim-plant satsim-devices satsim-fsw satsim-ground satsim-ground-link)
    add_executable(${exe} apps/node_process_main.cc)
    target_compile_definitions(${exe} PRIVATE SATSIM_EXECUTABLE="${exe}")
    target_link_libraries(${exe} PRIVATE satsim_nodes satsim_dds CLI11::CLI11)
  endforeach()
  # satsim-ground: also the planner's commands (apps/ground_main.cc).
  target_sources(satsim-ground PRIVATE apps/ground_main.cc)
  target_compile_definitions(satsim-ground PRIVATE SATSIM_NODE_MAIN=NodeProcessMain
    SATSIM_GROUND_PLOTS="${CMAKE_SOURCE_DIR}/groundstation/plots")

  add_executable(satsim-record apps/record_main.cc)
  target_link_libraries(satsim-record PRIVATE satsim_nodes satsim_dds satsim_recording CLI11::CLI11)

  add_executable(satsim-console apps/console_main.cc)
  target_link_libraries(satsim-console PRIVATE satsim_console satsim_nodes satsim_dds satsim_ground CLI11::CLI11)
  target_compile_definitions(satsim-console PRIVATE SATSIM_CHARTJS="/usr/share/javascript/chart.js/chart.min.js")

  add_executable(satsim-replay apps/replay_main.cc)
  target_link_libraries(satsim-replay PRIVATE satsim_dds satsim_recording CLI11::CLI11)

  if(SATSIM_BUILD_TESTS)
    satsim_add_test(dds_test SOURCES runtime/test/dds_profile_test.cc runtime/test/dds_security_test.cc runtime/test/dds_frames_test.cc
      LIBS satsim_dds)
  endif()
endif()
