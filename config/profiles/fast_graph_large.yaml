# Recipe `fast_graph_large`: `fast_graph` on graph maps of 50 states or more (docs/dqn.md, "Graph maps"). On maps
# from grid_to_topomap (a 107-state braided maze, willow's 128 states and 62 cycles) `fast_graph` stalled at
# 60-98 % optimal routes; these four parts reach 100 %.
name: fast_graph_large
base: fast_graph
return-bound: 1         # a move's target is at least the return its episode got to the move's goal, by route length
bound-shortcuts: 1      # ... along the shortest way through the episode's later moves
lr-decay-episodes: 300  # near-ties between routes are small Q differences; a fixed step size keeps them moving
keep-best: 1            # the run ends with the network of its best evaluation where a later one was worse
