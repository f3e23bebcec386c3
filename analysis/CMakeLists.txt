# The analysis package's pytest suite, one ctest per test file, labelled "unit" and "analysis"
# (`ctest -L analysis` runs exactly these), with the Python that has numpy, scipy, h5py and
# matplotlib (cmake/SpheroDependencies.cmake prefers Debian's /usr/bin/python3).
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "analysis: no Python 3 interpreter found; the analysis tests are not registered")
  return()
endif()

execute_process(
  COMMAND ${Python3_EXECUTABLE} -c "import numpy, scipy, h5py, matplotlib, pytest"
  RESULT_VARIABLE _sphero_py_ok OUTPUT_QUIET ERROR_QUIET)
if(NOT _sphero_py_ok EQUAL 0)
  message(WARNING
    "analysis: ${Python3_EXECUTABLE} lacks numpy, scipy, h5py, matplotlib or pytest; the "
    "analysis tests are not registered (Debian: python3-numpy python3-scipy python3-h5py "
    "python3-matplotlib python3-pytest)")
  return()
endif()

# Under the sanitizers the real sweep's MPI and PETSc keep allocations to the exit, which
# LeakSanitizer reports as it does for the app tests (tests/CMakeLists.txt).
set(_sphero_asan "")
if(SPHERO_SANITIZE)
  set(_sphero_asan ";ASAN_OPTIONS=detect_leaks=0")
endif()
file(GLOB _sphero_py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
foreach(_t ${_sphero_py_tests})
  get_filename_component(_name ${_t} NAME_WE)
  add_test(NAME analysis_${_name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${_t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # The executables for the tests that run a real sweep (test_real_sweep.py).
  set_tests_properties(analysis_${_name} PROPERTIES LABELS "unit;analysis" TIMEOUT 300
                       ENVIRONMENT "MPLBACKEND=Agg;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mpl;\
SPHERO_SWEEP_EXE=$<TARGET_FILE:sphero-sweep>;SPHERO_ARCHIVE_EXE=$<TARGET_FILE:sphero-archive>;\
MPIEXEC=${MPIEXEC_EXECUTABLE}${_sphero_asan}")
endforeach()
