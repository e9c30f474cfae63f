# ROS-free core library: file I/O (bounded reads, atomic writes), the text and YAML value rules, maps, MDP,
# evaluation. The simulator's world loader uses the same file I/O and YAML rules (cmake/sim.cmake).
add_library(lifelong_nav_core
  src/core/file_io.cpp
  src/core/text.cpp
  src/core/yaml_rules.cpp
  src/core/topo_map.cpp
  src/core/topo_map_queries.cpp
  src/core/mdp.cpp
  src/core/evaluation.cpp
  src/core/route.cpp
  src/core/free_space.cpp
  src/core/package_paths.cpp
  src/core/respawn_backoff.cpp
  src/core/map_edit.cpp
  src/core/blockages.cpp)
target_include_directories(lifelong_nav_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(lifelong_nav_core PUBLIC yaml-cpp)
# Where the package's maps/ and data/ are: the source tree (devel space) and the install space (package_paths.h).
target_compile_definitions(lifelong_nav_core PRIVATE
  LN_PACKAGE_DIRS="${PROJECT_SOURCE_DIR}:${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}")

add_executable(lifelong_nav_validate_map src/tools/validate_map.cpp)
set_target_properties(lifelong_nav_validate_map PROPERTIES OUTPUT_NAME validate_map)
target_link_libraries(lifelong_nav_validate_map lifelong_nav_core)

ln_add_gtest(file_io_test SOURCES test/file_io_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(topo_map_test SOURCES test/topo_map_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(mdp_test SOURCES test/mdp_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(evaluation_test SOURCES test/evaluation_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(free_space_test SOURCES test/free_space_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(respawn_backoff_test SOURCES test/respawn_backoff_test.cpp LIBRARIES lifelong_nav_core)
ln_add_gtest(map_edit_test SOURCES test/map_edit_test.cpp test/blockages_test.cpp LIBRARIES lifelong_nav_core)

ln_install_targets(lifelong_nav_core lifelong_nav_validate_map)
