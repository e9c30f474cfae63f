# path_follower_node defaults (private parameters, read once at start).
global_frame: map                # frame assumed for a path with an empty frame_id
base_frame: base_footprint       # robot frame looked up in tf2
odom_frame: odom                 # scans are kept here and carried forward by odometry, so a localisation jump of
                                 # map -> odom does not move them (empty: the path's frame)
control_rate: 20.0               # Hz (ROS time, i.e. sim time under /use_sim_time)
transform_tolerance: 0.5         # s, older robot transforms are not trusted (0 = any age)
# Limits (TurtleBot3 Burger; a Waffle / Waffle Pi: docs/real_robot.md). Checked together at start: values the
# follower cannot hold (a stop distance shorter than footprint + braking + one control period) are a FATAL.
max_linear_speed: 0.22           # m/s (Burger limit 0.22, Waffle 0.26)
max_angular_speed: 2.0           # rad/s (Burger limit 2.84, Waffle 1.82)
max_linear_acceleration: 1.0     # m/s^2
max_angular_acceleration: 3.0    # rad/s^2
waypoint_tolerance: 0.10         # m, an intermediate pose counts as passed within this
goal_tolerance: 0.05             # m, the last pose counts as reached within this
yaw_tolerance: 0.1               # rad, a path whose last two poses share a position ends turned to the last one's
                                 # orientation within this (the planner's final yaw, docs/ros_api.md)
heading_gain: 2.5                # 1/s, w = gain * heading error
linear_gain: 1.0                 # 1/s, v <= gain * distance when slowing for a corner or the goal
rotate_in_place_angle: 0.6       # rad, turn on the spot when the heading error is larger
corner_angle: 0.3                # rad, slow down for poses where the path turns more than this
blocked_timeout: 10.0            # s without progress -> stop and report BLOCKED
progress_epsilon: 0.05           # m, the distance remaining must shrink by this to count as progress
max_control_gap: 1.0             # s; a longer gap between control steps (the clock jumped: a restarted simulator
                                 # continues the old one's clock) counts only this long towards blocked_timeout
footprint_radius: 0.105          # m, circumscribed radius of the base (Burger 0.105, Waffle 0.22)
obstacle_stop_distance: 0.24     # m from the base's origin (0.135 m beyond the Burger's footprint): no forward motion
                                 # while the scan sees something closer within obstacle_cone of the heading (0 = off,
                                 # and the lidar is not read); then BLOCKED. Between scans the last one is carried
                                 # forward by odometry (docs/ros_api.md). The scan is placed by tf (base_scan).
obstacle_cone: 0.6               # rad, half-angle of that cone
scan_timeout: 0.5                # s (ROS time); with no scan this recent the robot is held still and ~status says why
path_timeout: 0.0                # s; >0: a path is dropped (robot stopped) when no message (the same path again is a
                                 # heartbeat) came on ~path for this long. 0: off; the path's publisher is then watched
                                 # through its subscription to ~status, which drops when its process dies
command_when_idle: false         # publish a zero cmd_vel every cycle while idle (set with a lockstep simulator, so that
                                 # sim time waits for this loop even between paths; leave off on a shared robot)
