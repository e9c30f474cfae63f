# Bullet world, tb3_sim_node, path_follower_node (filled in by the simulator work).
add_library(lifelong_nav_sim INTERFACE)
