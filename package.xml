<?xml version="1.0"?>
<package format="2">
  <name>lifelong_nav</name>
  <version>0.1.0</version>
  <description>
    Topological path planning for a mobile service robot with a deep Q-network, beta-decay transfer
    learning when the building changes, and a Bullet TurtleBot3 Burger simulator.
  </description>
  <maintainer email="maintainers@users.noreply.example">lifelong_nav maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <!-- The exported libraries' public headers and links (catkin_package DEPENDS): downstream builds need them. -->
  <depend>eigen</depend>
  <depend>bullet</depend>
  <depend>yaml-cpp</depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>roslib</depend>
  <depend>diagnostic_updater</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>clang</test_depend>
</package>
