<!-- The whole stack (docs/ros_api.md): the Bullet simulator, the path follower, the DQN planner and the transfer
     manager. Send dqn_planner/navigate goals; call transfer_manager/update_map when the building changes. -->
<launch>
  <arg name="map" default="$(find lifelong_nav)/maps/house.yaml" doc="topological map file (docs/map_format.md)"/>
  <arg name="world" default="" doc="simulator world file (docs/world_format.md); empty: the map's own `world:`"/>
  <arg name="model" default="" doc="trained model for the map; empty or missing: the planner trains one at start-up"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second (0: as fast as possible)"/>
  <arg name="state_dir" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/lifelong_nav')"
       doc="where the planner keeps trained models and the transfer manager its maps and lifelong record"/>

  <include file="$(find lifelong_nav)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="publish_body_frames" value="false"/>
    <arg name="respawn" value="true"/>
  </include>
  <include file="$(find lifelong_nav)/launch/path_follower.launch">
    <arg name="command_when_idle" value="$(eval float(arg('real_time_factor')) == 0)"/>
    <arg name="path_topic" value="/dqn_planner/path"/>
  </include>
  <include file="$(find lifelong_nav)/launch/planner.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="train_dir" value="$(arg state_dir)"/>
    <arg name="extra_map_dirs" value="[$(arg state_dir)/maps]"/>
  </include>
  <node pkg="lifelong_nav" type="transfer_manager" name="transfer_manager" output="screen" respawn="true">
    <rosparam command="load" file="$(find lifelong_nav)/config/transfer_manager.yaml"/>
    <param name="respawn_backoff" value="true"/>
    <param name="maps_dir" value="$(find lifelong_nav)/maps"/>
    <param name="map_dir" value="$(arg state_dir)/maps"/>
    <param name="history_dir" value="$(arg state_dir)/history"/>
  </node>
  <!-- The TurtleBot3 Burger model for rviz: base_footprint -> base_link -> wheels, base_scan. -->
  <param name="robot_description" textfile="$(find lifelong_nav)/urdf/turtlebot3_burger.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
</launch>
