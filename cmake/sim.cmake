# Bullet world, tb3_sim_node, path_follower_node, their tests and the simulator benchmark.
ln_area(core)

# ROS-free: the Bullet world, the drive model and the follower's control law. No catkin include dirs here,
# so an accidental ros/ include in src/sim fails to compile.
add_library(lifelong_nav_sim
  src/sim/world_file.cpp
  src/sim/diff_drive.cpp
  src/sim/world.cpp
  src/sim/world_lidar.cpp
  src/sim/follower_controller.cpp
  src/sim/occupancy.cpp
  src/sim/pacing.cpp)
target_include_directories(lifelong_nav_sim PUBLIC include)
target_include_directories(lifelong_nav_sim SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
# lifelong_nav_core: the world loader reads files and YAML values by the core's rules (file_io.h, yaml_rules.h).
target_link_libraries(lifelong_nav_sim PUBLIC lifelong_nav_core ${BULLET_LIBRARIES} yaml-cpp)
set_target_properties(lifelong_nav_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ROS nodes: classes in src/ros, thin mains.
add_executable(lifelong_nav_tb3_sim_node src/ros/tb3_sim_ros.cpp src/ros/tb3_sim_commands.cpp src/ros/tb3_sim_node.cpp)
set_target_properties(lifelong_nav_tb3_sim_node PROPERTIES OUTPUT_NAME tb3_sim_node)
target_include_directories(lifelong_nav_tb3_sim_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(lifelong_nav_tb3_sim_node lifelong_nav_sim lifelong_nav_core ${catkin_LIBRARIES})
add_dependencies(lifelong_nav_tb3_sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

add_executable(lifelong_nav_path_follower_node src/ros/path_follower_ros.cpp src/ros/path_follower_node.cpp)
set_target_properties(lifelong_nav_path_follower_node PROPERTIES OUTPUT_NAME path_follower_node)
target_include_directories(lifelong_nav_path_follower_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(lifelong_nav_path_follower_node lifelong_nav_sim ${catkin_LIBRARIES})
add_dependencies(lifelong_nav_path_follower_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

# Unit tests without roscore.
ln_add_gtest(world_test SOURCES test/world_test.cpp LIBRARIES lifelong_nav_sim)
ln_add_gtest(world_file_sim_test SOURCES test/world_file_sim_test.cpp LIBRARIES lifelong_nav_sim)
ln_add_gtest(follower_controller_test SOURCES test/follower_controller_test.cpp LIBRARIES lifelong_nav_sim)
ln_add_gtest(pacing_test SOURCES test/pacing_test.cpp LIBRARIES lifelong_nav_sim)
ln_add_gtest(sim_ros_free_test SOURCES test/sim_ros_free_test.cpp)

# Real-time factor benchmark (ROS-free); bench/run_sim_bench.sh runs it and writes docs/bench_sim.md.
add_executable(lifelong_nav_sim_bench bench/sim_bench.cpp)
set_target_properties(lifelong_nav_sim_bench PROPERTIES OUTPUT_NAME sim_bench)
target_link_libraries(lifelong_nav_sim_bench lifelong_nav_sim)
set_target_properties(lifelong_nav_sim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

ln_install_targets(lifelong_nav_sim lifelong_nav_tb3_sim_node lifelong_nav_path_follower_node)
