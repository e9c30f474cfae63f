# make reproduce, transfer part 3: transfer on our fast DQN, against its true baseline (docs/transfer.md).
# Every target agent trains with the `fast` profile exactly as `train` resolves it (its episode cap, its
# evaluation period, stop at the first evaluation with every pair optimal), so `none` is bit-identical to
# `train --profile fast` with the same seed. For every seed s: a source agent `train --profile fast --seed s` on the
# source map, then one transfer run per configuration with seed s. tools/reproduce/transfer_fast.py writes
# docs/results/transfer/fast_profile.{md,csv}; it reads the stages and configurations below, in this order.
stages:
  source_house:
    tool: train
    name: "fast_house_s{seed}"
    grid:
      seed: &seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    fixed: {map: house, profile: fast}
  source_hospital:
    tool: train
    name: "fast_hospital_s{seed}"
    grid:
      seed: *seeds
    fixed: {map: hospital, profile: fast}
  house_obstacle:
    tool: transfer
    name: "house_obstacle_{config}_s{seed}"
    grid:
      config: &configs
        - {name: none, variant: none}
        - {name: beta-decay, variant: beta-decay}
        - {name: beta-decay+warm, variant: beta-decay, warm-start: true}
        - {name: beta-decay+warm+eps, variant: beta-decay, warm-start: true, epsilon-from-beta: true}
        - {name: beta-decay+warm+eps+succ, variant: beta-decay, warm-start: true, epsilon-from-beta: true,
           beta0-from: source-success}
      seed: *seeds
    fixed: {source-map: house, source-model: {from: source_house}, map: house_obstacle, profile: fast}
  hospital_blocked:
    tool: transfer
    name: "hospital_blocked_{config}_s{seed}"
    grid: {config: *configs, seed: *seeds}
    fixed: {source-map: hospital, source-model: {from: source_hospital}, map: hospital_blocked, profile: fast}
  hospital_wing:
    tool: transfer
    name: "hospital_wing_{config}_s{seed}"
    grid: {config: *configs, seed: *seeds}
    fixed: {source-map: hospital, source-model: {from: source_hospital}, map: hospital_wing, profile: fast}
