include(GoogleTest)

# One executable per test source, mirroring src/. Physics tests link the physics layer only
# (no MPI, HDF5 or PETSc). Label "unit" is the default suite; "validation" holds long physics runs.
function(sphero_add_tests dir lib label)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${_srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_compile_definitions(${name} PRIVATE
      SPHERO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      SPHERO_RUN_EXE="$<TARGET_FILE:sphero-run>"
      SPHERO_SWEEP_EXE="$<TARGET_FILE:sphero-sweep>"
      SPHERO_MPIEXEC="${MPIEXEC_EXECUTABLE}"
      SPHERO_PYTHON="${Python3_EXECUTABLE}")
    set(_env "")
    if(SPHERO_SANITIZE AND dir STREQUAL "app")
      # Open MPI keeps allocations of its own (and of plugins it unloads) to the exit, which
      # LeakSanitizer reports from frames it cannot name; leaks stay checked everywhere else.
      set(_env ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)
    endif()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} ${_env} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

sphero_add_tests(physics sphero_physics unit)
sphero_add_tests(sweep sphero_sweep unit)
sphero_add_tests(io sphero_io unit)
sphero_add_tests(app sphero_app unit)
sphero_add_tests(validation sphero_app validation)

# The build-time code version of the provenance (cmake/WriteGitVersion.cmake).
find_package(Git QUIET)
add_test(NAME Provenance.GitVersionHeaderFollowsTheSourceTree
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}
    -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_git_version.cmake)
set_tests_properties(Provenance.GitVersionHeaderFollowsTheSourceTree PROPERTIES LABELS unit)

# The jobs/ scripts on a real one-node SLURM that the test installs (apt-get, when missing) and
# starts on loopback; it is skipped (exit 77) where that cannot be done. It takes minutes, so it
# is labelled "validation" as well as "slurm": the default suite (ctest -LE validation) leaves it
# out, `ctest -L slurm` runs it alone (.ci/run does, after the default suite).
add_test(NAME slurm_jobs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_jobs.sh)
set_tests_properties(slurm_jobs PROPERTIES
  LABELS "slurm;validation"
  SKIP_RETURN_CODE 77
  TIMEOUT 900
  ENVIRONMENT "SPHERO_SWEEP=$<TARGET_FILE:sphero-sweep>;SPHERO_ARCHIVE_TOOL=$<TARGET_FILE:sphero-archive>;SPHERO_RUN_PROGRAM=$<TARGET_FILE:sphero-run>;SPHERO_MPIEXEC=${MPIEXEC_EXECUTABLE};SPHERO_PYTHON=${Python3_EXECUTABLE}")
