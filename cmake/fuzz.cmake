# libFuzzer targets for the three file loaders (map, world, model), test/fuzz/*.cpp. They are built with Debian's
# clang-14 (libFuzzer + AddressSanitizer + UndefinedBehaviorSanitizer) beside the GCC build, from the same sources,
# into ${PROJECT_BINARY_DIR}/fuzz. make test runs each for a few seconds and every kept regression input
# (test/python/test_fuzz.py); make bench runs them longer (bench/run_fuzz.sh).
find_program(LN_FUZZ_CXX NAMES clang++-14)
if(NOT LN_FUZZ_CXX)
  message(WARNING "clang++-14 not found: the fuzz targets are not built (apt package clang-14, libclang-rt-14-dev)")
  return()
endif()

set(LN_FUZZ_DIR ${PROJECT_BINARY_DIR}/fuzz)
set(LN_FUZZ_FLAGS -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                  -fno-omit-frame-pointer -I${PROJECT_SOURCE_DIR}/include)
set(LN_FUZZ_CORE src/core/file_io.cpp src/core/text.cpp src/core/yaml_rules.cpp src/core/topo_map.cpp
    src/core/topo_map_queries.cpp)
file(GLOB LN_FUZZ_HEADERS ${PROJECT_SOURCE_DIR}/include/lifelong_nav/*.h ${PROJECT_SOURCE_DIR}/include/lifelong_nav/sim/*.h
     ${PROJECT_SOURCE_DIR}/src/sim/*.h)

# ln_add_fuzzer(name SOURCES ... LIBS ...): one clang++ command compiling the target and the loader sources.
function(ln_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  set(sources)
  foreach(s ${F_SOURCES})
    list(APPEND sources ${PROJECT_SOURCE_DIR}/${s})
  endforeach()
  add_custom_command(
    OUTPUT ${LN_FUZZ_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${LN_FUZZ_DIR}
    COMMAND ${LN_FUZZ_CXX} ${LN_FUZZ_FLAGS} ${sources} ${F_LIBS} -o ${LN_FUZZ_DIR}/${name}
    DEPENDS ${sources} ${LN_FUZZ_HEADERS}
    COMMENT "Building fuzz target ${name} with clang-14 (libFuzzer, ASan, UBSan)"
    VERBATIM)
  add_custom_target(lifelong_nav_${name} ALL DEPENDS ${LN_FUZZ_DIR}/${name})
endfunction()

ln_add_fuzzer(fuzz_map SOURCES test/fuzz/fuzz_map.cpp ${LN_FUZZ_CORE} LIBS -lyaml-cpp)
ln_add_fuzzer(fuzz_world
  SOURCES test/fuzz/fuzz_world.cpp src/sim/world_file.cpp src/sim/world.cpp src/sim/world_lidar.cpp
  src/sim/diff_drive.cpp ${LN_FUZZ_CORE}
  LIBS -I${BULLET_INCLUDE_DIRS} ${BULLET_LIBRARIES} -lyaml-cpp)
# The network in its Eigen-only form (LN_DQN_KERNELS=0: no intrinsics), as the model loader builds one.
ln_add_fuzzer(fuzz_model
  SOURCES test/fuzz/fuzz_model.cpp src/core/model_file.cpp src/core/mlp.cpp src/core/kernels.cpp ${LN_FUZZ_CORE}
  LIBS -I${EIGEN3_INCLUDE_DIRS} -DLN_DQN_KERNELS=0 -lyaml-cpp)
