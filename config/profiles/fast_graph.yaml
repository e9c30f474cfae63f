# Recipe `fast_graph`: `fast` on graph maps (docs/dqn.md, "Graph maps"). `fast` picks it for a map with links;
# `--profile fast_graph` asks for it on any map. On braided 16 x 16 mazes (105-112 nodes, 33 cycles) `fast` alone
# stalled at 89-98 % optimal within 300 s; with these two parts seeds 0-2 reached 100 % in 678-1070 episodes.
name: fast_graph
base: fast
markov-rewards: 1       # loops make revisits common: the (s, g) input cannot see them, so the replay stores step rewards
break-loops: 1          # a training walk's greedy move known to lead back to where it was yields to the next best
# From 50 states: the metric return bound. On house_loop (19 states) it slowed learning two- to threefold
# (300-600 episodes without it, 660-940 with it); on maps from grid_to_topomap of 107 and 128 states it is what
# reaches 100 % (docs/dqn.md, "Graph maps"). 50 lies between the sizes measured, it is not fitted.
large-maps: {states: 50, recipe: fast_graph_large}
