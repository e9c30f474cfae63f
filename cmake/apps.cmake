# Route planning from a trained model and demo helpers (filled in by the demo work).
# plan_route: the route a trained model (or the BFS oracle) takes, as node names and metric poses (ROS-free).
# After catkin_package: it lands in devel/lib/lifelong_nav, so `rosrun lifelong_nav plan_route`.
add_executable(lifelong_nav_plan_route src/tools/plan_route.cpp)
set_target_properties(lifelong_nav_plan_route PROPERTIES OUTPUT_NAME plan_route)
target_link_libraries(lifelong_nav_plan_route lifelong_nav_cli)
