add_executable(sphero-bench bench_integrator.cpp)
target_link_libraries(sphero-bench PRIVATE sphero_physics)

add_executable(sphero-schedsim sched_sim.cpp)
target_link_libraries(sphero-schedsim PRIVATE sphero_sweep)
