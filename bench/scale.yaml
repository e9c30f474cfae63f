# make bench, how training cost grows with the map (docs/bench_scale.md): episodes, env steps and wall time to
# 100 % optimal paths against |S|, seeds 0-2. bench/run_scale_bench.sh converts the Moving AI grids of
# data/movingai into maps/ under its working folder (maze_to_topomap --destinations 40; the 96-state one with 15)
# and runs this sweep there on one worker, so every wall time is one core's with no other run beside it.
# bench/scale_report.py reads the runs by their stage and the `states` of their JSON.
stages:
  # The fast profile as shipped; on the two large mazes (200 states or more) it turns on its large-map options
  # (docs/dqn.md, "Large maps"). The 1097-state runs can take up to the profile's cap there of 30 000 episodes.
  fast:
    tool: train
    name: "fast_{map}_s{seed}"
    grid:
      map:
        - {name: house, map: house}
        - {name: hospital, map: hospital}
        - {name: maze512-32-0, map: maps/maze512-32-0.yaml}
        - {name: maze, map: maze}
        - {name: maze512-16-0, map: maps/maze512-16-0.yaml}
        - {name: maze512-8-0, map: maps/maze512-8-0.yaml}
      seed: [0, 1, 2]
    fixed: {profile: fast}
