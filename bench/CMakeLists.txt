add_executable(sphero-bench bench_integrator.cpp)
target_link_libraries(sphero-bench PRIVATE sphero_physics)
