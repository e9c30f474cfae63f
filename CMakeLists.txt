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
  tf2 tf2_ros roslib)
find_package(Eigen3 REQUIRED)
find_package(Bullet REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)

catkin_python_setup()

add_message_files(FILES FollowerStatus.msg)
add_service_files(FILES Plan.srv UpdateMap.srv ResetPose.srv AddObstacle.srv RemoveObstacle.srv)
add_action_files(FILES Navigate.action Train.action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs nav_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES lifelong_nav_core lifelong_nav_dqn lifelong_nav_transfer lifelong_nav_sim
  CATKIN_DEPENDS roscpp rospy actionlib actionlib_msgs geometry_msgs nav_msgs sensor_msgs std_msgs
                 std_srvs visualization_msgs rosgraph_msgs tf2 tf2_ros roslib message_runtime
  DEPENDS EIGEN3 BULLET)

# Unit tests (gtest, no roscore): every test binary lands in ${LN_GTEST_DIR}; tools/run_tests.py runs them all.
set(LN_GTEST_DIR ${CMAKE_BINARY_DIR}/gtest)
function(ln_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(lifelong_nav_${name} ${T_SOURCES})
  target_link_libraries(lifelong_nav_${name} ${T_LIBRARIES} GTest::gtest GTest::gtest_main pthread)
  target_compile_definitions(lifelong_nav_${name} PRIVATE LN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(lifelong_nav_${name} PROPERTIES OUTPUT_NAME ${name} RUNTIME_OUTPUT_DIRECTORY ${LN_GTEST_DIR})
endfunction()

# One file per area, so the parts can grow independently. LN_AREAS lets a developer configure a subset.
#   core:     ROS-free maps, MDP, evaluation, validate_map
#   dqn:      ROS-free DQN trainer, train/evaluate tools, bench
#   transfer: beta-decay transfer learning core + transfer tool
#   sim:      ROS-free Bullet world + tb3_sim_node / path_follower_node
#   apps:     route planning from a trained model (plan_route) and the demo
#   python:   the Python binding of the core, lifelong_nav._core (needs core, dqn, transfer and sim)
#   fuzz:     libFuzzer targets of the map, world and model loaders (clang-14; skipped with a warning without it)
set(LN_AREAS core dqn transfer sim apps python fuzz CACHE STRING "Areas to build (cmake/<area>.cmake)")
foreach(area ${LN_AREAS})
  include(cmake/${area}.cmake)
endforeach()
