# The ground station: paper 002's planner (docs/ground.md). Libraries without DDS; the ground node and
# the satsim-ground commands are thin.
add_library(satsim_ground src/sun_arcs.cc src/allowed_orbits.cc src/burn_effects.cc src/planner.cc
            src/telecommand_plan.cc src/plan_file.cc src/site.cc)
target_include_directories(satsim_ground PUBLIC include)
target_link_libraries(satsim_ground PUBLIC satsim_astro satsim_link Eigen3::Eigen spdlog::spdlog
  PRIVATE nlohmann_json::nlohmann_json)

if(SATSIM_BUILD_TESTS)
  satsim_add_test(ground_test SOURCES test/sun_arcs_test.cc test/burn_effects_test.cc test/planner_test.cc test/plan_file_test.cc test/site_test.cc LIBS satsim_ground
                  satsim_fsw)   # (planner_test checks the plan against the on-board validation: a test of both)
endif()
