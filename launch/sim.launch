<!-- The Bullet TurtleBot3 Burger simulator alone: /clock, odom, scan, tf (map -> odom -> base_footprint -> base_scan). -->
<launch>
  <arg name="world" default="$(find lifelong_nav)/maps/house_world.yaml" doc="world file (docs/world_format.md); empty: the world that `map` names"/>
  <arg name="map" default="" doc="topological map whose `world:` is used when `world` is empty"/>
  <arg name="real_time_factor" default="1.0" doc="sim s per wall s; 0 = as fast as possible"/>
  <arg name="use_sim_time" default="true" doc="the simulator publishes /clock; nodes run on sim time"/>
  <arg name="publish_body_frames" default="true" doc="publish base_footprint -> base_link / base_scan (false when robot_state_publisher does)"/>
  <arg name="respawn" default="false" doc="restart the simulator when it dies (else the launch ends with it)"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="lifelong_nav" type="tb3_sim_node" name="tb3_sim" output="screen" respawn="$(arg respawn)"
        required="$(eval not arg('respawn'))">
    <rosparam command="load" file="$(find lifelong_nav)/config/tb3_sim.yaml"/>
    <param name="respawn_backoff" value="$(arg respawn)"/>
    <param name="world" value="$(arg world)"/>
    <param name="map" value="$(arg map)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="publish_body_frames" value="$(arg publish_body_frames)"/>
  </node>
</launch>
