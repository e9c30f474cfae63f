# DQN trainer (ROS-free): network, Adam, replay, agent + training loop, profiles, model files;
# the train/evaluate tools, their tests and the trainer benchmark.
#
# Build flags: the trainer's speed is the point of this library, so its own sources are compiled with -O3 and,
# unless LN_DQN_NATIVE=OFF, -march=native (AVX-512 kernels where the CPU has it, src/core/mlp.cpp and adam.cpp).
# Results are deterministic for a given seed and build. The network's products are fixed FMA sequences, the same
# on any CPU with FMA; Adam's AVX-512 path refines hardware estimates of sqrt and 1/x, so an AVX-512 build and
# an AVX2 build round Adam differently. -ffp-contract=off keeps the compiler from fusing anything the source did
# not; -fno-math-errno lets sqrt vectorise; no -ffast-math. The library itself uses no Eigen (the benchmark's
# dense reference does); -Bsymbolic keeps the library's native-flag inline code from being interposed.
ln_area(core)
option(LN_DQN_NATIVE "Compile the DQN trainer with -march=native" ON)

add_library(lifelong_nav_dqn
  src/core/mlp.cpp
  src/core/adam.cpp
  src/core/replay_buffer.cpp
  src/core/dqn.cpp
  src/core/profiles.cpp
  src/core/model_file.cpp
  src/core/planner.cpp
  src/core/training_log.cpp
  src/core/training.cpp
  src/core/training_memory.cpp)
target_link_libraries(lifelong_nav_dqn PUBLIC lifelong_nav_core)
target_include_directories(lifelong_nav_dqn PUBLIC include)
set(LN_DQN_FLAGS -O3 -ffp-contract=off -fno-math-errno -DEIGEN_NO_DEBUG -Wno-maybe-uninitialized)  # GCC 12 false positives in AVX-512 intrinsics
if(LN_DQN_NATIVE)
  list(APPEND LN_DQN_FLAGS -march=native)
endif()
target_compile_options(lifelong_nav_dqn PRIVATE ${LN_DQN_FLAGS})
target_link_options(lifelong_nav_dqn PRIVATE -Wl,-Bsymbolic)
set_target_properties(lifelong_nav_dqn PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Command-line tools (after catkin_package: they land in devel/lib/lifelong_nav, so `rosrun lifelong_nav train`).
add_library(lifelong_nav_cli STATIC src/tools/cli_common.cpp)
target_link_libraries(lifelong_nav_cli PUBLIC lifelong_nav_dqn)
add_executable(lifelong_nav_train src/tools/train.cpp)
set_target_properties(lifelong_nav_train PROPERTIES OUTPUT_NAME train)
target_link_libraries(lifelong_nav_train lifelong_nav_cli)
add_executable(lifelong_nav_evaluate src/tools/evaluate.cpp)
set_target_properties(lifelong_nav_evaluate PROPERTIES OUTPUT_NAME evaluate)
target_link_libraries(lifelong_nav_evaluate lifelong_nav_cli)

ln_add_gtest(mlp_test SOURCES test/mlp_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(adam_test SOURCES test/adam_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(replay_buffer_test SOURCES test/replay_buffer_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(dqn_test SOURCES test/dqn_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(model_file_test SOURCES test/model_file_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(training_memory_test SOURCES test/training_memory_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(cli_test SOURCES test/cli_test.cpp LIBRARIES lifelong_nav_dqn)
if(TARGET lifelong_nav_cli_test)
  add_dependencies(lifelong_nav_cli_test lifelong_nav_train lifelong_nav_evaluate)
  target_compile_definitions(lifelong_nav_cli_test PRIVATE LN_TRAIN_BIN="$<TARGET_FILE:lifelong_nav_train>"
                                                    LN_EVALUATE_BIN="$<TARGET_FILE:lifelong_nav_evaluate>")
endif()

# Trainer benchmark: bench/run_bench.sh runs it and writes docs/bench.md.
add_executable(lifelong_nav_dqn_bench bench/dqn_bench.cpp)
set_target_properties(lifelong_nav_dqn_bench PROPERTIES OUTPUT_NAME dqn_bench)
target_include_directories(lifelong_nav_dqn_bench SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIRS})
target_compile_options(lifelong_nav_dqn_bench PRIVATE ${LN_DQN_FLAGS})
target_link_libraries(lifelong_nav_dqn_bench lifelong_nav_dqn)
set_target_properties(lifelong_nav_dqn_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

ln_install_targets(lifelong_nav_dqn lifelong_nav_train lifelong_nav_evaluate)
