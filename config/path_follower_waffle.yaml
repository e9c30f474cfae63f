# path_follower_node on a TurtleBot3 Waffle / Waffle Pi: loaded over config/path_follower.yaml by robot.launch
# (tb3_model:=waffle). Limits from the robot's specification (docs/real_robot.md).
max_linear_speed: 0.26           # m/s (Waffle limit 0.26)
max_angular_speed: 1.8           # rad/s (Waffle limit 1.82)
footprint_radius: 0.26           # m, circumscribed radius about base_footprint of the Waffle's footprint
                                 # (x from -0.205 to 0.077 m, y +-0.155 m: hypot(0.205, 0.155) = 0.257)
obstacle_stop_distance: 0.35     # m from the base's origin; the least the follower accepts here is
                                 # 0.26 + 0.26^2 / (2 * 1.0) + 0.26 / 20 = 0.307 m
