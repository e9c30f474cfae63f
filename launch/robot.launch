<!-- The stack on a real TurtleBot3 (docs/real_robot.md): the path follower, the DQN planner, the transfer manager and
     robot_state_publisher. No simulator and no /clock (wall time). It expects from the robot (turtlebot3_bringup)
     odom -> base_footprint on tf, the lidar's LaserScan and a base listening on cmd_vel, and from localisation outside
     it (amcl, slam_toolbox) map -> odom: nothing here publishes that transform. -->
<launch>
  <arg name="map" default="$(find lifelong_nav)/maps/house.yaml" doc="topological map file (docs/map_format.md) of the building, in the localisation's map frame"/>
  <arg name="model" default="" doc="trained model for the map; empty or missing: the planner trains one at start-up"/>
  <arg name="tb3_model" default="$(optenv TURTLEBOT3_MODEL burger)" doc="burger, waffle or waffle_pi: the follower's limits and footprint"/>
  <arg name="urdf" default="$(find lifelong_nav)/urdf/turtlebot3_burger.urdf" doc="robot description for robot_state_publisher (base_footprint -> base_link, base_scan)"/>
  <arg name="robot_state_publisher" default="true" doc="false when the robot's bringup already runs one"/>
  <arg name="scan_topic" default="scan" doc="the lidar's sensor_msgs/LaserScan"/>
  <arg name="cmd_vel_topic" default="cmd_vel" doc="where the base takes geometry_msgs/Twist"/>
  <arg name="state_dir" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/lifelong_nav')"
       doc="where the planner keeps trained models and the transfer manager its maps and lifelong record"/>

  <param name="/use_sim_time" value="false"/>

  <node pkg="lifelong_nav" type="path_follower_node" name="path_follower" output="screen" respawn="true">
    <rosparam command="load" file="$(find lifelong_nav)/config/path_follower.yaml"/>
    <rosparam if="$(eval arg('tb3_model') != 'burger')" command="load"
              file="$(find lifelong_nav)/config/path_follower_waffle.yaml"/>
    <remap from="~path" to="/dqn_planner/path"/>
    <remap from="scan" to="$(arg scan_topic)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel_topic)"/>
  </node>
  <include file="$(find lifelong_nav)/launch/planner.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="train_dir" value="$(arg state_dir)"/>
    <arg name="extra_map_dirs" value="[$(arg state_dir)/maps]"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="footprint_radius" value="$(eval 0.105 if arg('tb3_model') == 'burger' else 0.26)"/>
  </include>
  <node pkg="lifelong_nav" type="transfer_manager" name="transfer_manager" output="screen" respawn="true">
    <rosparam command="load" file="$(find lifelong_nav)/config/transfer_manager.yaml"/>
    <param name="maps_dir" value="$(find lifelong_nav)/maps"/>
    <param name="map_dir" value="$(arg state_dir)/maps"/>
    <param name="history_dir" value="$(arg state_dir)/history"/>
  </node>
  <group if="$(arg robot_state_publisher)">
    <param name="robot_description" textfile="$(arg urdf)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  </group>
</launch>
