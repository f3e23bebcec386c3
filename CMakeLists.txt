cmake_minimum_required(VERSION 3.18)
project(sphero VERSION 0.1.0 DESCRIPTION "Sheared 2D spherocylinder suspensions" LANGUAGES C CXX)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHERO_NATIVE "Tune for the host instruction set (-march=native); results are bit-reproducible only within one build" OFF)
option(SPHERO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHERO_WERROR "Treat warnings as errors" OFF)

include(SpheroDependencies)
include(SpheroFlags)
include(SpheroProvenance)

enable_testing()

add_subdirectory(src)
add_subdirectory(bench)
add_subdirectory(tests)
add_subdirectory(analysis)
