<?xml version="1.0"?>
<!-- A TurtleBot3 Burger for rviz and robot_state_publisher: the frames the simulator uses (base_footprint,
     base_link 10 mm above it, base_scan at the lidar's mounting pose of sim::LidarConfig) and the two wheel joints
     tb3_sim_node publishes on joint_states. Plain shapes with the Burger's dimensions (metres). -->
<robot name="turtlebot3_burger">
  <material name="dark"><color rgba="0.25 0.25 0.25 1.0"/></material>
  <material name="light"><color rgba="0.75 0.75 0.75 1.0"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 1.0"/></material>

  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.010" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <!-- Three stacked plates on four posts, about 138 x 178 mm, 192 mm high with the lidar. -->
    <visual>
      <origin xyz="-0.032 0 0.070" rpy="0 0 0"/>
      <geometry><box size="0.138 0.140 0.120"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.032 0 0.135" rpy="0 0 0"/>
      <geometry><box size="0.140 0.140 0.006"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.086" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.172"/></geometry>
    </collision>
    <inertial>
      <origin xyz="-0.032 0 0.070" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0021" iyz="0" izz="0.0020"/>
    </inertial>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.080 0.023" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_left_link">
    <visual>
      <geometry><cylinder radius="0.033" length="0.018"/></geometry>
      <material name="light"/>
    </visual>
    <visual>
      <!-- A spoke, so that the turning wheel can be seen. -->
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.030 0.006 0.020"/></geometry>
      <material name="dark"/>
    </visual>
    <inertial>
      <mass value="0.028"/>
      <inertia ixx="1.1e-05" ixy="0" ixz="0" iyy="1.1e-05" iyz="0" izz="2.1e-05"/>
    </inertial>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.080 0.023" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <visual>
      <geometry><cylinder radius="0.033" length="0.018"/></geometry>
      <material name="light"/>
    </visual>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.030 0.006 0.020"/></geometry>
      <material name="dark"/>
    </visual>
    <inertial>
      <mass value="0.028"/>
      <inertia ixx="1.1e-05" ixy="0" ixz="0" iyy="1.1e-05" iyz="0" izz="2.1e-05"/>
    </inertial>
  </link>

  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.081 0 -0.004" rpy="0 0 0"/>
  </joint>
  <link name="caster_back_link">
    <visual>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_scan"/>
    <origin xyz="-0.032 0 0.172" rpy="0 0 0"/>
  </joint>
  <link name="base_scan">
    <visual>
      <origin xyz="0 0 -0.0065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.031"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
</robot>
