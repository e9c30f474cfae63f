<!-- The path follower: ~path (nav_msgs/Path, map frame) in, cmd_vel and ~status (FollowerStatus) out. -->
<launch>
  <arg name="path_topic" default="path_follower/path" doc="where paths come from (e.g. /dqn_planner/path)"/>
  <arg name="command_when_idle" default="false" doc="a zero cmd_vel every cycle while idle (for a lockstep simulator)"/>
  <node pkg="lifelong_nav" type="path_follower_node" name="path_follower" output="screen" respawn="true">
    <rosparam command="load" file="$(find lifelong_nav)/config/path_follower.yaml"/>
    <param name="command_when_idle" value="$(arg command_when_idle)"/>
    <remap from="~path" to="$(arg path_topic)"/>
  </node>
</launch>
