# Layers, each a library; the arrows point one way:
#   sphero_physics (core, geometry, forces, dynamics, measure, stats, run): no MPI, HDF5 or PETSc
#   sphero_sweep   (sweep definition, task keys, scheduling policy)  -> physics
#   sphero_io      (checkpoint, text configurations, HDF5 results, sweep archive; MPI-IO)  -> physics
#   sphero_app     (PETSc options, the task program's logic)         -> io, sweep, physics
file(GLOB SPHERO_PHYSICS_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/forces/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/measure/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/stats/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp)
add_library(sphero_physics STATIC ${SPHERO_PHYSICS_SOURCES})
target_include_directories(sphero_physics PUBLIC
  ${PROJECT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(sphero_physics PUBLIC sphero_flags Eigen3::Eigen)
add_dependencies(sphero_physics sphero_git_version)
# GCC's basic-block vectoriser turns complex products (a b - c d, a d + c b) into fused
# multiply-add/subtract instructions even with -ffp-contract=off (GCC 12). The contact-location
# sums (exp(i m vartheta) of points and stretches) are complex products inlined into several
# callers, whose bits must not depend on which caller the vectoriser fused: that file is built
# without it (objdump shows no fused instruction in it then).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/measure/contact_location.cpp
    PROPERTIES COMPILE_OPTIONS -fno-tree-slp-vectorize)
endif()

# No MPI, HDF5 or PETSc either: the sweep driver wraps it in MPI.
file(GLOB SPHERO_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sweep/*.cpp)
add_library(sphero_sweep STATIC ${SPHERO_SWEEP_SOURCES})
target_link_libraries(sphero_sweep PUBLIC sphero_physics)

file(GLOB SPHERO_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(sphero_io STATIC ${SPHERO_IO_SOURCES})
target_link_libraries(sphero_io PUBLIC sphero_physics sphero_hdf5)

file(GLOB SPHERO_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_library(sphero_app STATIC ${SPHERO_APP_SOURCES})
target_link_libraries(sphero_app PUBLIC sphero_io sphero_sweep PkgConfig::PETSC MPI::MPI_CXX)

add_executable(sphero-run programs/sphero_run.cpp)
target_link_libraries(sphero-run PRIVATE sphero_app)
add_executable(sphero-sweep programs/sphero_sweep.cpp)
target_link_libraries(sphero-sweep PRIVATE sphero_app)
add_executable(sphero-archive programs/sphero_archive.cpp)
target_link_libraries(sphero-archive PRIVATE sphero_app)
