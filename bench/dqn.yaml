# make bench, the long part (bench/run_bench.sh): wall time to 100 % test success per map and profile, and the
# train CLI's throughput. bench/run_bench.sh runs this sweep on one worker (--workers 1): every timing is taken
# with no other run of ours beside it. bench/bench_report.py reads the runs by these names.
stages:
  # The issue's own throughput check: env_steps / wall_s of paper-profile runs on the shipped maze. A measurement:
  # always run here, never taken from the cache.
  cli_paper_maze:
    tool: train
    name: "cli_paper_maze_s{seed}"
    cache: false
    grid: {seed: [0, 1, 2]}
    fixed: {map: maze, profile: paper, episodes: 14000}
  fast:
    tool: train
    name: "fast_{map}_s{seed}"
    grid: {map: [house, hospital, maze], seed: [0, 1, 2, 3, 4]}
    fixed: {profile: fast}
  paper_house:
    tool: train
    name: "paper_house_s{seed}"
    grid: {seed: [0, 1, 2]}
    fixed: {map: house, profile: paper, eval-every: 100}
  paper_hospital:
    tool: train
    name: "paper_hospital_s{seed}"
    grid: {seed: [0, 1, 2]}
    fixed: {map: hospital, profile: paper, eval-every: 500}
  paper_maze:
    tool: train
    name: "paper_maze_s{seed}"
    grid: {seed: [0, 1, 2]}
    fixed: {map: maze, profile: paper, eval-every: 2000}
