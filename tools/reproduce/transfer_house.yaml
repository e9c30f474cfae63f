# make reproduce, transfer part 1: paper Tables 5-7 and Fig. 16 on house -> house_obstacle (docs/transfer.md).
# For every seed s: a source agent trained on the house (paper profile, seed s), then one transfer run per
# configuration onto house_obstacle with seed s. tools/reproduce/transfer_house.py turns the results into
# docs/results/transfer/house_obstacle.{md,json} and its figures; it reads the configurations below (their
# names and, in this order, their options).
stages:
  source:
    tool: train
    name: "house_paper_s{seed}"
    grid:
      seed: &seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
    fixed: {map: house, profile: paper}
  transfer:
    tool: transfer
    name: "{config}_s{seed}"
    grid:
      config:
        # The paper: eps and beta both decay by eq. 5 over 1300 episodes ("e = 0.9984 for 1300 episodes").
        - {name: none, variant: none, epsilon-episodes: 1300}
        - {name: no-beta, variant: no-beta, epsilon-episodes: 1300}
        - {name: constant-beta, variant: constant-beta, epsilon-episodes: 1300}
        - {name: beta-decay, variant: beta-decay, epsilon-episodes: 1300}
        # Sensitivity: eps and beta decaying over the whole run instead of 1300 episodes.
        - {name: none@2500, variant: none}
        - {name: no-beta@2500, variant: no-beta}
        - {name: constant-beta@2500, variant: constant-beta}
        - {name: beta-decay@2500, variant: beta-decay}
        # Beyond the paper (ours), same DQN profile and schedule.
        - {name: beta-decay+warm, variant: beta-decay, epsilon-episodes: 1300, warm-start: true}
        - {name: beta-decay+eps, variant: beta-decay, epsilon-episodes: 1300, epsilon-from-beta: true}
        - {name: beta-decay+warm+eps, variant: beta-decay, epsilon-episodes: 1300, warm-start: true,
           epsilon-from-beta: true}
        - {name: beta-decay+warm+eps+succ, variant: beta-decay, epsilon-episodes: 1300, warm-start: true,
           epsilon-from-beta: true, beta0-from: source-success}
        - {name: beta-decay+warm+eps+succ+target, variant: beta-decay, epsilon-episodes: 1300, warm-start: true,
           epsilon-from-beta: true, beta0-from: source-success, target-period: 250}
        - {name: "fast:none", variant: none, profile: fast}
        - {name: "fast:beta-decay", variant: beta-decay, profile: fast}
        - {name: "fast:beta-decay+warm", variant: beta-decay, profile: fast, warm-start: true}
        - {name: "fast:beta-decay+warm+eps", variant: beta-decay, profile: fast, warm-start: true,
           epsilon-from-beta: true}
      seed: *seeds
    fixed: {source-map: house, source-model: {from: source}, map: house_obstacle, episodes: 2500, eval-every: 100}
