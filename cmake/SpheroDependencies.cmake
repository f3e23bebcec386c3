# Every dependency comes from Debian packages; scripts/setup-debian.sh installs them.

find_package(MPI REQUIRED COMPONENTS C CXX)

# Parallel HDF5: Debian installs the Open MPI build under its own prefix.
set(HDF5_PREFER_PARALLEL TRUE)
if(NOT HDF5_ROOT AND EXISTS /usr/lib/x86_64-linux-gnu/hdf5/openmpi)
  set(HDF5_ROOT /usr/lib/x86_64-linux-gnu/hdf5/openmpi)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR
    "Found HDF5 at '${HDF5_INCLUDE_DIRS}', but it is a serial build. The sweep archive needs "
    "parallel HDF5: install Debian's libhdf5-openmpi-dev (scripts/setup-debian.sh does) or point "
    "HDF5_ROOT at a parallel build.")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)

find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# The analysis scripts need numpy/scipy/h5py/matplotlib, which Debian installs for /usr/bin/python3;
# another python3 earlier on PATH usually lacks them.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter)

add_library(sphero_hdf5 INTERFACE)
target_include_directories(sphero_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sphero_hdf5 INTERFACE ${HDF5_LIBRARIES} MPI::MPI_C)
# The C API of MPI only: the deprecated C++ bindings that mpi.h would pull into C++ code need
# the MPI C++ library at link time.
target_compile_definitions(sphero_hdf5 INTERFACE ${HDF5_DEFINITIONS} OMPI_SKIP_MPICXX=1
  MPICH_SKIP_MPICXX=1)
