# Programs written with another vendor's DDS (Eclipse Cyclone DDS, Debian's cyclonedds-dev) from the same
# IDL, built with Cyclone's own idlc: they join satsim runs as external nodes (docs/hardware.md) in
# tests/integration/interop_test.cc. C, as a device team's driver would be.
find_package(CycloneDDS CONFIG REQUIRED)
idlc_generate(TARGET satsim_cyclone_idl FILES ${CMAKE_SOURCE_DIR}/idl/satsim.idl DEFAULT_EXTENSIBILITY final)
add_library(satsim_cyclone STATIC satsim_cyclone.c)
target_include_directories(satsim_cyclone PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(satsim_cyclone PUBLIC satsim_cyclone_idl CycloneDDS::ddsc)
foreach(prog observer magnetometer)
  add_executable(satsim-cyclone-${prog} cyclone_${prog}.c)
  target_link_libraries(satsim-cyclone-${prog} PRIVATE satsim_cyclone m)
  set_target_properties(satsim-cyclone-${prog} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
