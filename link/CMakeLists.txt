# link/: the formats of the ground-to-space link that both ends speak (today the telecommand frame and its
# CRC-32). No DDS; fsw/ (which checks frames) and groundstation/ (which builds them) link it.
find_package(ZLIB REQUIRED)
add_library(satsim_link src/telecommand_frame.cc)
target_include_directories(satsim_link PUBLIC include)
target_link_libraries(satsim_link PRIVATE ZLIB::ZLIB)
target_sources(satsim_link PRIVATE src/telecommand_dictionary.cc)
if(SATSIM_BUILD_TESTS)
  satsim_add_test(link_test SOURCES test/telecommand_dictionary_test.cc LIBS satsim_link)
endif()
