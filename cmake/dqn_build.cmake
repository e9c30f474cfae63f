# How the DQN library is compiled (docs/dqn.md, "Build flags"); included by cmake/dqn.cmake and by the standalone
# build in cmake/dqn_standalone/ (make bench builds it per instruction set, make build once with the kernels off).
#
#   LN_DQN_MARCH    -march for the library and the bench, empty (default) for the compiler's baseline — x86-64 on
#                   x86, what a binary package gets and safe to copy to any machine of the architecture.
#                   "x86-64-v3" (AVX2 + FMA), "native" (this CPU only: the binary can die with an illegal
#                   instruction elsewhere). The Makefile's own build opts in to native.
#   LN_DQN_NATIVE   ON is LN_DQN_MARCH=native (the older switch; default OFF).
#   LN_DQN_KERNELS  ON (default): compile the hand-written AVX-512 kernels (src/core/nn_kernels_avx512.cpp) when the
#                   target has AVX-512. OFF: no x86 intrinsics at all, every product and Adam run in Eigen.
#
# Always -O3, -ffp-contract=off (the compiler fuses nothing the source does not, so a seeded run is a function of
# the build), -fno-math-errno (vectorised sqrt); no -ffast-math. -Bsymbolic keeps the library's own instances of
# Eigen's templates, compiled with these flags, from being interposed by another object's.
option(LN_DQN_NATIVE "Compile the DQN trainer for this CPU (-march=native); same as LN_DQN_MARCH=native" OFF)
set(LN_DQN_MARCH "" CACHE STRING "-march for the DQN trainer (empty: compiler default; x86-64-v3; native)")
option(LN_DQN_KERNELS "Hand-written AVX-512 kernels where the target has AVX-512 (OFF: Eigen only)" ON)

set(LN_DQN_EFFECTIVE_MARCH "${LN_DQN_MARCH}")
if(LN_DQN_NATIVE)
  if(LN_DQN_MARCH AND NOT LN_DQN_MARCH STREQUAL "native")
    message(FATAL_ERROR "LN_DQN_NATIVE=ON contradicts LN_DQN_MARCH=${LN_DQN_MARCH}")
  endif()
  set(LN_DQN_EFFECTIVE_MARCH native)
endif()

set(LN_DQN_FLAGS -O3 -ffp-contract=off -fno-math-errno -DEIGEN_NO_DEBUG
    -Wno-maybe-uninitialized)  # GCC 12 false positives in AVX-512 intrinsics
if(LN_DQN_EFFECTIVE_MARCH)
  list(APPEND LN_DQN_FLAGS -march=${LN_DQN_EFFECTIVE_MARCH})
  set(LN_DQN_MARCH_NAME ${LN_DQN_EFFECTIVE_MARCH})
else()
  set(LN_DQN_MARCH_NAME default)
endif()
if(LN_DQN_KERNELS)
  set(LN_DQN_KERNELS_01 1)
else()
  set(LN_DQN_KERNELS_01 0)
endif()

# The network, Adam and the kernel switch (kernels.h); the AVX-512 file only with the kernels on.
get_filename_component(LN_DQN_ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(LN_DQN_NN_SOURCES ${LN_DQN_ROOT}/src/core/mlp.cpp ${LN_DQN_ROOT}/src/core/adam.cpp
    ${LN_DQN_ROOT}/src/core/kernels.cpp)
if(LN_DQN_KERNELS)
  list(APPEND LN_DQN_NN_SOURCES ${LN_DQN_ROOT}/src/core/nn_kernels_avx512.cpp)
endif()
# The trainer's parts (docs/dqn.md, "The trainer's parts"); every exploration rule is its own
# src/core/exploration_<name>.cpp, picked up here without a list to edit.
file(GLOB LN_DQN_EXPLORATION_RULES CONFIGURE_DEPENDS ${LN_DQN_ROOT}/src/core/exploration_*.cpp)
list(SORT LN_DQN_EXPLORATION_RULES)
set(LN_DQN_TRAINER_SOURCES ${LN_DQN_ROOT}/src/core/replay_sampler.cpp ${LN_DQN_ROOT}/src/core/target_rule.cpp
    ${LN_DQN_ROOT}/src/core/return_bound.cpp ${LN_DQN_ROOT}/src/core/exploration.cpp ${LN_DQN_EXPLORATION_RULES}
    ${LN_DQN_ROOT}/src/core/episode_rules.cpp)
set(LN_DQN_SOURCES ${LN_DQN_NN_SOURCES} ${LN_DQN_ROOT}/src/core/replay_buffer.cpp ${LN_DQN_TRAINER_SOURCES}
    ${LN_DQN_ROOT}/src/core/dqn.cpp ${LN_DQN_ROOT}/src/core/profiles.cpp ${LN_DQN_ROOT}/src/core/model_file.cpp
    ${LN_DQN_ROOT}/src/core/planner.cpp ${LN_DQN_ROOT}/src/core/training_log.cpp ${LN_DQN_ROOT}/src/core/training.cpp
    ${LN_DQN_ROOT}/src/core/training_memory.cpp)

# ln_dqn_compile(TARGET): the DQN flags and definitions on a target's own sources.
function(ln_dqn_compile target)
  target_compile_options(${target} PRIVATE ${LN_DQN_FLAGS})
  target_compile_definitions(${target} PRIVATE LN_DQN_KERNELS=${LN_DQN_KERNELS_01} LN_DQN_MARCH="${LN_DQN_MARCH_NAME}")
  target_include_directories(${target} SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIRS})
endfunction()

message(STATUS "lifelong_nav DQN: -march=${LN_DQN_MARCH_NAME}, LN_DQN_KERNELS=${LN_DQN_KERNELS}")
