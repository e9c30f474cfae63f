# make bench, how training cost grows with the map (docs/bench_scale.md): episodes, env steps and wall time to
# 100 % optimal paths against |S|, seeds 0-2. bench/run_scale_bench.sh converts the Moving AI grids of
# data/movingai into maps/ under its working folder (maze_to_topomap --destinations 40; the 96-state one with 15)
# and runs this sweep there on one worker, so every wall time is one core's with no other run beside it.
# bench/scale_report.py reads the runs by their stage and the `states` of their JSON.
stages:
  # The fast profile as shipped: the paper's three maps and the 96-state maze512-32-0.
  fast:
    tool: train
    name: "fast_{map}_s{seed}"
    grid:
      map:
        - {name: house, map: house}
        - {name: hospital, map: hospital}
        - {name: maze512-32-0, map: maps/maze512-32-0.yaml}
        - {name: maze, map: maze}
      seed: [0, 1, 2]
    fixed: {profile: fast}
  # The options that solve the 333-state maze (docs/dqn.md, "Scale"); the 1097-state one with the same options,
  # ε over 2500 episodes and the fast profile's episode cap (about an hour each on this machine).
  large:
    tool: train
    name: "large_{map}_s{seed}"
    grid:
      map:
        - {name: maze512-16-0, map: maps/maze512-16-0.yaml, epsilon-episodes: 1400, lr-decay-episodes: 1000,
           episodes: 12000}
        - {name: maze512-8-0, map: maps/maze512-8-0.yaml, epsilon-episodes: 2500, lr-decay-episodes: 2000,
           episodes: 15000}
      seed: [0, 1, 2]
    fixed: {profile: fast, markov-rewards: 1, dead-end-samples: 8, hidden: 256, gamma: 0.98}
