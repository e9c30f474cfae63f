# Recipe `fast_large`: `fast` on maps of 200 states or more (docs/dqn.md, "Large maps"; each part and what it buys
# there is in its ablation table). `fast` picks it by map size; `--profile fast_large` asks for it on any map.
name: fast_large
base: fast
markov-rewards: 1       # the replay stores the step reward where the episode paid the revisit penalty
dead-end-samples: 8     # 8 of the 64 samples of every batch are moves seen to reach U
return-bound: 1         # a move's target is at least the return its episode got to the move's goal
bound-shortcuts: 1      # ... along the fewest steps through the episode's later moves
explore-unreached: 1    # an episode towards a goal no move has reached explores throughout
break-loops: 1          # a training walk's greedy move known to lead back yields to the next best
hidden: 256             # instead of 1.5 n
gamma: 0.98
lr-decay-episodes: 1000
episodes: {of: episodes, min: 30000}  # room for harder mazes; epsilon keeps fast's schedule
