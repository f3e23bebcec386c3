# Compiler flags shared by every target of the project.
# -fno-math-errno lets std::round/fmin/fmax/sqrt inline (they are library calls otherwise);
# -fno-trapping-math (we never unmask FP exceptions) lets the masked pair law if-convert and
# vectorise; -ffp-contract=off keeps vector and scalar paths bit-identical (no FMA contraction).
# -ffast-math is never used: it would turn the non-finite checks into no-ops.
add_library(sphero_flags INTERFACE)
target_compile_options(sphero_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -fno-math-errno -fno-trapping-math -ffp-contract=off)
if(SPHERO_WERROR)
  target_compile_options(sphero_flags INTERFACE -Werror)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(sphero_flags INTERFACE -O3)
endif()
if(SPHERO_NATIVE)
  target_compile_options(sphero_flags INTERFACE -march=native)
endif()
if(SPHERO_SANITIZE)
  target_compile_options(sphero_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(sphero_flags INTERFACE -fsanitize=address,undefined)
endif()
