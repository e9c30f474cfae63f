# make reproduce, DQN part: every configuration of the paper's Tables 1, 3, 4 and Figures 6-9, 12 (paper profile,
# several seeds), the paper profile with safe exploration, our fast profile and its ablation. Run by the sweep
# runner (docs/sweeps.md); tools/reproduce/report.py turns DIR/runs/ into docs/results/. The run names are the
# ones report.py reads. The longest runs (the maze) come first, so two workers finish together.
stages:
  # Table 4 / Figs 7, 8, 12: the paper profile on the three maps, evaluated every 1/28 of training. Whether a
  # seed reaches the paper's testing success is partly luck (docs/results/README.md): 21 seeds on the hospital,
  # 10 on the maze.
  paper_maze:
    tool: train
    name: "paper_maze_s{seed}"
    grid: {seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
    fixed: {map: maze, profile: paper, eval-every: 2000}
  # The paper profile's only failure is a destination that exploration never reaches: the same runs with random
  # actions that skip moves already seen to end in U (ours, --explore-safe 1).
  safe_paper_maze:
    tool: train
    name: "safe_paper_maze_s{seed}"
    grid: {seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
    fixed: {map: maze, profile: paper, explore-safe: 1}
  # Ablation of the fast profile (docs/dqn.md): one ingredient changed at a time (the profile itself is fast_*).
  abl:
    tool: train
    name: "abl_{map}_{variant}_s{seed}"
    grid:
      map: [maze, hospital]
      variant:
        - {name: noher, her: 0}
        - {name: noexplore, explore-safe: 0}
        - {name: target, target-period: 250}
        - {name: double, target-period: 250, double-dqn: 1}
        - {name: denseadam, sparse-adam: 0}
        - {name: lr001, lr: 0.001}
        - {name: b32, batch: 32}
      seed: [0, 1, 2]
    fixed: {profile: fast}
  paper_hospital:
    tool: train
    name: "paper_hospital_s{seed}"
    grid: {seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]}
    fixed: {map: hospital, profile: paper, eval-every: 500}
  safe_paper_hospital:
    tool: train
    name: "safe_paper_hospital_s{seed}"
    grid: {seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]}
    fixed: {map: hospital, profile: paper, explore-safe: 1}
  # Fig. 9: hospital with three eps-decay exponents around eq. 5's 0.9998.
  f9:
    tool: train
    name: "f9_e{epsilon-decay}_s{seed}"
    grid: {epsilon-decay: [0.9995, 0.9998, 0.9999], seed: [0, 1, 2]}
    fixed: {map: hospital, eval-every: 500}
  # Our fast profile, seeds 0-4 (stops at the first evaluation with every pair optimal).
  fast:
    tool: train
    name: "fast_{map}_s{seed}"
    grid: {map: [maze, hospital, house], seed: [0, 1, 2, 3, 4]}
    fixed: {profile: fast}
  # Table 3 / Fig. 6: hidden sizes on the house, 2500 episodes.
  t3:
    tool: train
    name: "t3_h{hidden}_s{seed}"
    grid: {hidden: [24, 48, 96], seed: [0, 1, 2, 3, 4]}
    fixed: {map: house, episodes: 2500, eval-every: 100}
  # Table 1: single-goal networks (n = |S|), house D1 and D8, 500 episodes, batch 32/16 x eps 1-0.1 / 0.1-0.001.
  t1:
    tool: train
    name: "t1_{fixed-goal}_b{batch}_{epsilon}_s{seed}"
    grid:
      fixed-goal: [D1, D8]
      batch: [32, 16]
      epsilon:
        - {name: e1, epsilon-init: 1.0, epsilon-min: 0.1}
        - {name: e01, epsilon-init: 0.1, epsilon-min: 0.001}
      seed: [0, 1, 2, 3, 4]
    fixed: {map: house, episodes: 500}
  paper_house:
    tool: train
    name: "paper_house_s{seed}"
    grid: {seed: [0, 1, 2]}
    fixed: {map: house, profile: paper, eval-every: 100}
  safe_paper_house:
    tool: train
    name: "safe_paper_house_s{seed}"
    grid: {seed: [0, 1, 2]}
    fixed: {map: house, profile: paper, explore-safe: 1}
