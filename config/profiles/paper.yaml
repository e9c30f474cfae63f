# Recipe `paper`: the paper's algorithm and hyper-parameters (docs/profiles.md; §IV-A5/6, §V-A, Tables 2-4).
# A recipe is a mapping of the training options of `train --help` (docs/profiles.md, "Options"), applied in the
# order written after those of its `base`; a value is a number, or a map-size formula
# {of: QUANTITY, times: K, divide: K, min: A, max: B} (quantities: states, goals, paper_hidden, paper_episodes,
# relabelled_episode, episodes). Options not named keep their defaults (include/lifelong_nav/dqn_config.h).
name: paper
hidden: {of: paper_hidden}      # Table 4: house 48, hospital 128, maze 190; ceil(1.5 n) on other maps
episodes: {of: paper_episodes}  # 2200 / 12000 / 56000; 2200 (|S| / 15)^1.64 on other maps
gamma: 0.95
lr: 0.001
batch: 32
replay: 50000                   # not given in the paper
learning-starts: 32
updates-per-step: 1
epsilon-init: 1.0
epsilon-min: 0.1
eval-every: 100                 # our measurement schedule: evaluations change nothing that is learned
