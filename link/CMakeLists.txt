# link/: the formats of the ground-to-space link that both ends speak: the telecommand frame and its CRC-32,
# the telecommand dictionary, CCSDS Space Packets with PUS-C (ccsds.h, pus.h) and the loopback UDP endpoint of
# the CCSDS ground link (loopback_udp.h). No DDS; fsw/ (which checks frames) and groundstation/ (which builds
# them, and the CCSDS ground link) link it.
find_package(ZLIB REQUIRED)
add_library(satsim_link src/telecommand_frame.cc)
target_include_directories(satsim_link PUBLIC include)
target_link_libraries(satsim_link PRIVATE ZLIB::ZLIB)
target_sources(satsim_link PRIVATE src/telecommand_dictionary.cc src/ccsds.cc src/pus.cc src/loopback_udp.cc src/xtce.cc src/cosmos.cc)
if(SATSIM_BUILD_TESTS)
  find_package(tinyxml2 REQUIRED)
  satsim_add_test(link_test SOURCES test/telecommand_dictionary_test.cc test/ccsds_pus_test.cc test/xtce_test.cc test/cosmos_test.cc
    LIBS satsim_link tinyxml2::tinyxml2)
endif()
