<!-- Simulator + path follower: publish a nav_msgs/Path on /path_follower/path and the robot drives it. -->
<launch>
  <arg name="world" default="$(find lifelong_nav)/maps/house_world.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="path_topic" default="path_follower/path"/>
  <include file="$(find lifelong_nav)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
  <include file="$(find lifelong_nav)/launch/path_follower.launch">
    <arg name="command_when_idle" value="$(eval float(arg('real_time_factor')) == 0)"/>
    <arg name="path_topic" value="$(arg path_topic)"/>
  </include>
</launch>
