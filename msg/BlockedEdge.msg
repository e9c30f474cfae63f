# A corridor the robot found blocked (docs/lifelong.md, "Blocked corridors"); listed in dqn_planner/blocked_edges.
uint8 RELEARNING=0    # the planner is learning the map without it (a transfer through transfer_manager/update_map)
uint8 CUT=1           # the served map and model are the map without it
uint8 NO_DETOUR=2     # taking it out would cut nodes off (a tree edge): kept in the map, goals across it abort
uint8 FAILED=3        # the relearn failed (see message); goals across it abort until it is reopened
string from_node      # the node the robot drove from
string to_node        # the node it was driving to
time stamp            # when the path follower reported BLOCKED
geometry_msgs/Pose2D pose     # the robot's pose then, in the map frame (NaN: not known)
float64 obstacle_range        # m from the base to the nearest scan return ahead, as the follower last read it (NaN: not known)
uint8 state
string message
