# tb3_sim_node defaults (private parameters, read once at start). docs/world_format.md, docs/ros_api.md.
# world: ""                      # path of the world file (YAML, docs/world_format.md); set by the launch file
# map: ""                        # when world is empty: a topological map whose `world:` names the world
real_time_factor: 1.0            # sim s per wall s; 0 = as fast as the controllers allow (lockstep below)
lockstep: true                   # at real_time_factor 0: never run more than lockstep_period of sim time past the last
                                 # cmd_vel of any publisher that commands the robot (false: as fast as possible)
lockstep_period: 0.06            # s (sim); at least the slowest controller's period (path_follower: 0.05 s)
lockstep_timeout: 0.5            # s (wall); a controller quiet this long is not waited for until it commands again
physics_rate: 200.0              # Hz (sim time), Bullet step = 1/physics_rate
scan_rate: 5.0                   # Hz (sim time), 360-beam lidar
odom_rate: 50.0                  # Hz (sim time), odom topic and tf odom -> base_footprint
cmd_vel_timeout: 0.5             # s (sim time) without cmd_vel before the robot is stopped
clock_max_wall_rate: 1000.0      # Hz (wall time) cap on /clock messages, used only when real_time_factor * physics_rate exceeds it or real_time_factor is 0; 0 = no cap
publish_map_to_odom: true        # static identity map -> odom (ground-truth odometry, REP 105)
publish_body_frames: true        # static base_footprint -> base_link, base_scan (false when robot_state_publisher runs the URDF)
map_resolution: 0.05             # m per cell of the latched `map` occupancy grid of walls and obstacles
odom_frame: odom
base_frame: base_footprint
scan_frame: base_scan
lidar_yaw: 0.0                   # rad, the scanner turned on the base (a whole number of beams); tf's base_scan agrees
# "Real robot" localisation (docs/real_robot.md): with any of these three not 0, odometry drifts from the truth,
# map -> odom is published on /tf every localisation_period (post-dated by as much, as amcl does) instead of the
# static identity, and ~ground_truth (nav_msgs/Odometry, map frame) carries the true pose.
odom_drift: 0.0                  # m of odometry error per m travelled (seeded direction)
odom_yaw_drift: 0.0              # rad of heading error per m travelled
odom_slip: 0.0                   # m, an odometry jump in a seeded direction every odom_slip_period
odom_slip_period: 10.0           # s (sim)
localisation_period: 0.5         # s (sim) between corrections of map -> odom
# TurtleBot3 Burger
wheel_radius: 0.033              # m
wheel_separation: 0.160          # m
max_linear_speed: 0.22           # m/s, |v| bound (larger commands are clamped)
max_angular_speed: 2.84          # rad/s, |w| bound
max_linear_acceleration: 2.5     # m/s^2
max_angular_acceleration: 3.2    # rad/s^2
robot_radius: 0.105              # m, collision cylinder
wheel_noise: 0.0                 # relative std-dev of executed wheel speeds (slip); 0 = ideal
scan_noise_stddev: 0.0           # m, Gaussian lidar range noise
scan_range_min: 0.12             # m
scan_range_max: 3.5              # m
scan_beams: 360
seed: 0                          # seeds wheel and lidar noise
