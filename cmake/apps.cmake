# Route planning from a trained model and demo helpers (filled in by the demo work).
# plan_route: the route a trained model (or the BFS oracle) takes, as node names and metric poses (ROS-free).
# After catkin_package: it lands in devel/lib/lifelong_nav, so `rosrun lifelong_nav plan_route`.
ln_area(transfer)
ln_area(sim)
add_executable(lifelong_nav_plan_route src/tools/plan_route.cpp)
set_target_properties(lifelong_nav_plan_route PROPERTIES OUTPUT_NAME plan_route)
target_link_libraries(lifelong_nav_plan_route lifelong_nav_cli)

# dqn_planner_node: the planner service of lifelong_nav_transfer behind actions, a service and topics (src/ros).
add_executable(lifelong_nav_dqn_planner_node src/ros/dqn_planner_ros.cpp src/ros/planner_train.cpp
  src/ros/planner_markers.cpp src/ros/planner_blocked.cpp src/ros/planner_goals.cpp src/ros/planner_diagnostics.cpp
  src/ros/dqn_planner_node.cpp)
set_target_properties(lifelong_nav_dqn_planner_node PROPERTIES OUTPUT_NAME dqn_planner_node)
target_include_directories(lifelong_nav_dqn_planner_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
# lifelong_nav_sim: the lidar's reading rules (sim::scanPoints), the follower's own, for the drive onto the graph.
target_link_libraries(lifelong_nav_dqn_planner_node lifelong_nav_transfer lifelong_nav_sim ${catkin_LIBRARIES} pthread)
add_dependencies(lifelong_nav_dqn_planner_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

# Planner round trips against a running stack (bench/run_planner_bench.sh; docs/bench_planner.md).
add_executable(lifelong_nav_planner_bench bench/planner_bench.cpp)
set_target_properties(lifelong_nav_planner_bench PROPERTIES OUTPUT_NAME planner_bench
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
target_include_directories(lifelong_nav_planner_bench SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(lifelong_nav_planner_bench lifelong_nav_core ${catkin_LIBRARIES} pthread)
add_dependencies(lifelong_nav_planner_bench ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

ln_install_targets(lifelong_nav_plan_route lifelong_nav_dqn_planner_node)

# The rostests (test/*.test): each starts its own master on a free port (catkin_make run_tests, make test).
if(CATKIN_ENABLE_TESTING)
  file(GLOB LN_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/test/*.test)
  foreach(t ${LN_ROSTESTS})
    add_rostest(${t} DEPENDENCIES lifelong_nav_tb3_sim_node lifelong_nav_path_follower_node
                lifelong_nav_dqn_planner_node lifelong_nav_plan_route lifelong_nav_train)
  endforeach()
endif()
