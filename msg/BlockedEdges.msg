# What is blocked now (latched dqn_planner/blocked_edges; docs/lifelong.md, "Blocked corridors").
std_msgs/Header header
string base_map       # the map the blocked corridors are cut from (the served map before the first blockage)
lifelong_nav/BlockedEdge[] edges
