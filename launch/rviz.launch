<!-- rviz with the package's view (config/lifelong_nav.rviz): walls and obstacles (map), the topological map with
     the active route (dqn_planner/topo_markers), the path being driven, the TurtleBot3 Burger and its scan. A goal
     set with the "2D Nav Goal" tool sends the robot to the nearest destination. Start it beside stack.launch. -->
<launch>
  <arg name="config" default="$(find lifelong_nav)/config/lifelong_nav.rviz" doc="rviz configuration file"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="screen"/>
</launch>
