# Path follower progress, published on ~status.
uint8 IDLE=0
uint8 FOLLOWING=1
uint8 ARRIVED=2
uint8 BLOCKED=3
std_msgs/Header header
time path_stamp           # header.stamp of the path this status is about (tells a new path's status from an old one's)
uint8 state
uint32 target_index       # index of the pose being driven to
uint32 num_poses
float64 distance_remaining  # m along the path
string message
string stop_reason         # why the robot is held still (FOLLOWING, BLOCKED) or was stopped (IDLE); empty while it drives:
                          # "no scan for 0.62 s on /scan", "obstacle 0.21 m ahead", "waiting for tf: ...",
                          # "the path's publisher /dqn_planner is gone (...)" (docs/ros_api.md, path_follower_node)
float64 scan_age          # s since the newest usable scan's stamp (since start before the first); NaN: no safety stop
float64 obstacle_range    # m from the base to the nearest scan return in the cone ahead (inf: none; NaN: not read)
