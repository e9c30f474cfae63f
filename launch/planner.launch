<!-- The DQN planner alone: serves dqn_planner/navigate, dqn_planner/train, dqn_planner/plan (docs/ros_api.md).
     Navigate goals drive through a path follower listening on /dqn_planner/path (see stack.launch). -->
<launch>
  <arg name="map" default="$(find lifelong_nav)/maps/house.yaml" doc="topological map file (docs/map_format.md)"/>
  <arg name="model" default="" doc="trained model; empty or missing: train the fast profile at start-up"/>
  <arg name="model_out" default="" doc="where the start-up training writes its model (default under ~train_dir)"/>
  <arg name="train_dir" default="" doc="trained models and logs (default $ROS_HOME/lifelong_nav)"/>
  <arg name="extra_map_dirs" default="[]" doc="YAML list of further folders a train goal may name map files in"/>
  <arg name="scan_topic" default="scan" doc="the lidar's sensor_msgs/LaserScan (the follower's): checks a straight drive onto the graph"/>
  <arg name="footprint_radius" default="0.105" doc="m, the base's circumscribed radius (Burger 0.105, Waffle 0.26)"/>
  <node pkg="lifelong_nav" type="dqn_planner_node" name="dqn_planner" output="screen" respawn="true"
        respawn_delay="1">
    <rosparam command="load" file="$(find lifelong_nav)/config/dqn_planner.yaml"/>
    <!-- respawned: a node that cannot start waits 1, 2, 4 ... 60 s before it exits (docs/ros_api.md, Backoff) -->
    <param name="respawn_backoff" value="true"/>
    <param name="map" value="$(arg map)"/>
    <param name="model" value="$(arg model)"/>
    <param name="model_out" value="$(arg model_out)"/>
    <param name="maps_dir" value="$(find lifelong_nav)/maps"/>
    <param name="train_dir" value="$(arg train_dir)"/>
    <rosparam param="extra_map_dirs" subst_value="true">$(arg extra_map_dirs)</rosparam>
    <param name="footprint_radius" value="$(arg footprint_radius)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
