# DQN trainer (ROS-free): network, Adam, replay, agent + training loop, profiles, model files;
# the train/evaluate tools, their tests and the trainer benchmark.
#
# Build flags and options (LN_DQN_MARCH, LN_DQN_NATIVE, LN_DQN_KERNELS) live in cmake/dqn_build.cmake, shared with
# the standalone build of cmake/dqn_standalone/. The default is the compiler's baseline (safe to copy to another
# machine); the Makefile's own build opts in to -march=native. Results are deterministic for a given seed and build.
ln_area(core)
include(${CMAKE_CURRENT_LIST_DIR}/dqn_build.cmake)

add_library(lifelong_nav_dqn ${LN_DQN_SOURCES})
target_link_libraries(lifelong_nav_dqn PUBLIC lifelong_nav_core)
target_include_directories(lifelong_nav_dqn PUBLIC include)
ln_dqn_compile(lifelong_nav_dqn)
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
# They check that LN_DQN_KERNELS=OFF compiled no kernel into the library.
target_compile_definitions(lifelong_nav_mlp_test PRIVATE LN_DQN_KERNELS=${LN_DQN_KERNELS_01})
target_compile_definitions(lifelong_nav_adam_test PRIVATE LN_DQN_KERNELS=${LN_DQN_KERNELS_01})
ln_add_gtest(replay_buffer_test SOURCES test/replay_buffer_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(dqn_test SOURCES test/dqn_test.cpp LIBRARIES lifelong_nav_dqn)
# The trainer's parts, each with its own test (docs/dqn.md, "The trainer's parts").
foreach(part replay_sampler target_rule exploration episode_rules recipes)
  ln_add_gtest(${part}_test SOURCES test/${part}_test.cpp LIBRARIES lifelong_nav_dqn)
endforeach()
ln_add_gtest(model_file_test SOURCES test/model_file_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(training_memory_test SOURCES test/training_memory_test.cpp LIBRARIES lifelong_nav_dqn)
ln_add_gtest(cli_test SOURCES test/cli_test.cpp LIBRARIES lifelong_nav_dqn)
if(TARGET lifelong_nav_cli_test)
  add_dependencies(lifelong_nav_cli_test lifelong_nav_train lifelong_nav_evaluate)
  target_compile_definitions(lifelong_nav_cli_test PRIVATE LN_TRAIN_BIN="$<TARGET_FILE:lifelong_nav_train>"
                                                    LN_EVALUATE_BIN="$<TARGET_FILE:lifelong_nav_evaluate>")
endif()

# Trainer benchmark: bench/run_bench.sh builds it once per instruction set through cmake/dqn_standalone and runs
# each; this copy is the one of the current build.
add_executable(lifelong_nav_dqn_bench bench/dqn_bench.cpp)
set_target_properties(lifelong_nav_dqn_bench PROPERTIES OUTPUT_NAME dqn_bench)
ln_dqn_compile(lifelong_nav_dqn_bench)
target_link_libraries(lifelong_nav_dqn_bench lifelong_nav_dqn)
set_target_properties(lifelong_nav_dqn_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# Scale diagnostics (docs/dqn.md, "Scale"): per-distance decision accuracy, Q gaps and flips at every evaluation.
add_executable(lifelong_nav_scale_diag bench/scale_diag.cpp)
set_target_properties(lifelong_nav_scale_diag PROPERTIES OUTPUT_NAME scale_diag
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
ln_dqn_compile(lifelong_nav_scale_diag)
target_include_directories(lifelong_nav_scale_diag PRIVATE src/tools)
target_link_libraries(lifelong_nav_scale_diag lifelong_nav_cli)

ln_install_targets(lifelong_nav_dqn lifelong_nav_train lifelong_nav_evaluate)

# The Eigen-only build, tested by make test: this package configured again with only the core and the DQN areas,
# the compiler's baseline target and LN_DQN_KERNELS=OFF (no x86 intrinsics compiled: what an ARM build or a binary
# package runs); its mlp_test and adam_test land in the gtest directory as *_eigen_only, so tools/run_tests.py runs
# them with the others. Static libraries, so that the devel space's library on LD_LIBRARY_PATH cannot stand in for
# the Eigen-only one. About half a minute of compilation the first time, then a no-op.
option(LN_DQN_EIGEN_ONLY_TESTS "Build the network tests once more with LN_DQN_KERNELS=OFF (make test runs them)" ON)
if(LN_DQN_EIGEN_ONLY_TESTS)
  include(ExternalProject)
  set(LN_EIGEN_ONLY_DIR ${PROJECT_BINARY_DIR}/dqn_eigen_only)
  ExternalProject_Add(lifelong_nav_dqn_eigen_only
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${LN_EIGEN_ONLY_DIR}
    LIST_SEPARATOR |
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=${PYTHON_EXECUTABLE}
               -DCATKIN_DEVEL_PREFIX=${LN_EIGEN_ONLY_DIR}/devel -DLN_AREAS=core|dqn -DLN_DQN_MARCH=
               -DLN_DQN_NATIVE=OFF -DLN_DQN_KERNELS=OFF -DLN_DQN_EIGEN_ONLY_TESTS=OFF -DBUILD_SHARED_LIBS=OFF
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${LN_EIGEN_ONLY_DIR} --target lifelong_nav_mlp_test lifelong_nav_adam_test
    INSTALL_COMMAND ${CMAKE_COMMAND} -E make_directory ${LN_GTEST_DIR}
            COMMAND ${CMAKE_COMMAND} -E copy ${LN_EIGEN_ONLY_DIR}/gtest/lifelong_nav_mlp_test ${LN_GTEST_DIR}/mlp_test_eigen_only
            COMMAND ${CMAKE_COMMAND} -E copy ${LN_EIGEN_ONLY_DIR}/gtest/lifelong_nav_adam_test ${LN_GTEST_DIR}/adam_test_eigen_only
    BUILD_ALWAYS ON
    LOG_CONFIGURE ON LOG_BUILD ON LOG_INSTALL ON LOG_OUTPUT_ON_FAILURE ON)
endif()
