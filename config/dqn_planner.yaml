# dqn_planner defaults (private parameters, read once at start; docs/ros_api.md).
# map: ""                        # required: the topological map file (docs/map_format.md); set by the launch file
model: ""                        # trained model file; empty or missing: train `profile` at start-up
model_out: ""                    # where the start-up training writes its model; empty: <train_dir>/<map>_<profile>_s<seed>.model
profile: fast                    # profile of the start-up training (docs/profiles.md)
seed: 0                          # seed of the start-up training
train_dir: ""                    # models and logs of train goals; empty: $ROS_HOME/lifelong_nav (~/.ros/lifelong_nav)
maps_dir: ""                     # a train goal's map name is looked up here; empty: this package's maps/
extra_map_dirs: []               # further folders whose map files a train goal may name (the transfer manager's)
served_record: ""                # what is served, for a restart of the same launch; empty: <train_dir>/served.yaml
global_frame: map                # frame of the robot pose looked up in tf2
base_frame: base_footprint       # robot frame
node_tolerance: 0.3              # m, the robot is at a node within this distance of its pose
footprint_radius: 0.105          # m, the base's circumscribed radius (TurtleBot3 Burger; Waffle 0.26, docs/real_robot.md)
clearance_margin: 0.05           # m, added to footprint_radius: a straight drive onto the graph (or to a pose goal) keeps this far from what the lidar and `map` show
scan_max_age: 1.0                # s, an older scan is not used to check a straight drive (the robot off the graph is then refused)
tf_max_age: 1.0                  # s, the robot's transform older than this is a WARN on /diagnostics
follower_status_topic: path_follower/status   # the path follower's ~status (lifelong_nav/FollowerStatus)
follower_timeout: 5.0            # s (of both sim and wall time), no follower status for a new path within this -> goal aborted
train_feedback_every: 50         # episodes between train feedback messages
train_nice: 10                   # nice value of the training thread (0-19), so that driving keeps its CPU
train_memory_limit_mb: 2000.0    # MB, the most a train goal's memory estimate may be (also at most MemAvailable); docs/ros_api.md
timer_rate: 10.0                 # Hz (wall time): follower watchdog, current node, train progress
marker_scale: 1.0                # size factor of ~topo_markers
on_blocked: relearn              # a navigate goal's corridor found blocked: relearn (learn the map without it by transfer
                                 # and go on by the detour) or abort (the goal ends "blocked between A and B"); docs/lifelong.md
update_map_service: /transfer_manager/update_map   # where a relearn sends the map without the blocked corridors
