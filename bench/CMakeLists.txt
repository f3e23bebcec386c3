add_executable(sphero-bench bench_integrator.cpp)
target_link_libraries(sphero-bench PRIVATE sphero_physics)

add_executable(sphero-schedsim sched_sim.cpp)
target_link_libraries(sphero-schedsim PRIVATE sphero_sweep)

# The benchmark's modes run and print their rows (what they print is timed, so nothing else is
# checked here): a short warm-up of one small case each.
add_test(NAME SpheroBench.SampleModePrintsAnAnalysedSample
  COMMAND sphero-bench --sample --N 256 --warmup 200 --case 4:0.905)
set_tests_properties(SpheroBench.SampleModePrintsAnAnalysedSample PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "\n +4 +0\\.905 +256 +[0-9]+\\.[0-9]+ +[0-9]+ +[0-9.]+")
