# Recipe `fast_graph`: `fast` on graph maps (docs/dqn.md, "Graph maps"). `fast` picks it for a map with links;
# `--profile fast_graph` asks for it on any map. On braided 16 x 16 mazes (105-112 nodes, 33 cycles) `fast` alone
# stalled at 89-98 % optimal within 300 s; with these two parts seeds 0-2 reached 100 % in 678-1070 episodes.
name: fast_graph
base: fast
markov-rewards: 1       # loops make revisits common: the (s, g) input cannot see them, so the replay stores step rewards
break-loops: 1          # a training walk's greedy move known to lead back to where it was yields to the next best
