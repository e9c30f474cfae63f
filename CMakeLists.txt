cmake_minimum_required(VERSION 3.16)
project(lifelong_nav CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp rospy actionlib actionlib_msgs message_generation
  geometry_msgs nav_msgs sensor_msgs std_msgs std_srvs visualization_msgs rosgraph_msgs
  tf2 tf2_ros roslib diagnostic_updater)
find_package(Eigen3 REQUIRED)
find_package(Bullet REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_python_setup()

add_message_files(FILES FollowerStatus.msg BlockedEdge.msg BlockedEdges.msg)
add_service_files(FILES Plan.srv UpdateMap.srv ResetPose.srv AddObstacle.srv RemoveObstacle.srv Reopen.srv)
add_action_files(FILES Navigate.action Train.action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs nav_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES lifelong_nav_core lifelong_nav_dqn lifelong_nav_transfer lifelong_nav_sim
  CATKIN_DEPENDS roscpp rospy actionlib actionlib_msgs geometry_msgs nav_msgs sensor_msgs std_msgs
                 std_srvs visualization_msgs rosgraph_msgs tf2 tf2_ros roslib diagnostic_updater message_runtime
  DEPENDS EIGEN3 BULLET)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()

# Unit tests (gtest, no roscore), registered with catkin (catkin_make run_tests) and built by the `tests` target;
# every binary lands in ${LN_GTEST_DIR}, where tools/run_tests.py (make test) finds them too.
set(LN_GTEST_DIR ${PROJECT_BINARY_DIR}/gtest)
function(ln_add_gtest name)
  if(NOT CATKIN_ENABLE_TESTING)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBRARIES" ${ARGN})
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${LN_GTEST_DIR})  # read by catkin_add_gtest for the target and its command
  catkin_add_gtest(lifelong_nav_${name} ${T_SOURCES})
  target_link_libraries(lifelong_nav_${name} ${T_LIBRARIES} GTest::gtest_main pthread)
  target_compile_definitions(lifelong_nav_${name} PRIVATE LN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# Installed executables (tools, nodes) and the exported libraries (catkin_package above).
function(ln_install_targets)
  install(TARGETS ${ARGN}
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

# One file per area, so the parts can grow independently. LN_AREAS lets a developer configure a subset; an area
# includes the areas it needs itself (ln_area), so any subset configures.
#   core:     ROS-free maps, MDP, evaluation, validate_map
#   dqn:      ROS-free DQN trainer, train/evaluate tools, bench (needs core)
#   transfer: beta-decay transfer learning core + transfer tool (needs dqn)
#   sim:      ROS-free Bullet world + tb3_sim_node / path_follower_node (needs core)
#   apps:     plan_route, the planner node, the rostests of the stack (needs transfer and sim)
#   python:   the Python binding of the core, lifelong_nav._core, and the Python tests (needs transfer and sim)
#   fuzz:     libFuzzer targets of the map, world and model loaders (clang-14; skipped with a warning without it)
set(LN_AREAS core dqn transfer sim apps python fuzz CACHE STRING "Areas to build (cmake/<area>.cmake)")
macro(ln_area area)
  get_property(_ln_done GLOBAL PROPERTY LN_AREA_${area})
  if(NOT _ln_done)
    set_property(GLOBAL PROPERTY LN_AREA_${area} TRUE)
    include(${PROJECT_SOURCE_DIR}/cmake/${area}.cmake)
  endif()
endmacro()
foreach(area ${LN_AREAS})
  ln_area(${area})
endforeach()

# What every area shares in the install space: headers, launch files, parameters, maps, data, the robot model,
# and the Python entry points (the Python package itself is installed by catkin_python_setup, setup.py).
install(DIRECTORY include/lifelong_nav/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config maps data urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
file(GLOB LN_SCRIPTS ${PROJECT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${LN_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
