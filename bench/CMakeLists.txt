# Benchmarks: programs that print figures (never timed assertions in tests).
add_executable(satsim-bench-lockstep lockstep_bench.cc)
target_link_libraries(satsim-bench-lockstep PRIVATE satsim_runtime CLI11::CLI11)
add_executable(satsim-bench-plant propagator_bench.cc)
target_link_libraries(satsim-bench-plant PRIVATE satsim_plant CLI11::CLI11)
add_executable(satsim-safe-mode-study safe_mode_study.cc)
target_link_libraries(satsim-safe-mode-study PRIVATE satsim_nodes CLI11::CLI11)
add_executable(satsim-cmg-study cmg_study.cc)
target_link_libraries(satsim-cmg-study PRIVATE satsim_nodes CLI11::CLI11)
