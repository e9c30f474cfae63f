# make reproduce, transfer part 2 (docs/transfer.md): two hospital changes of our design and a five-step lifelong
# sequence. tools/reproduce/transfer_hospital.py turns the results into docs/results/transfer/hospital.* and
# lifelong.*; it reads the configurations and chains below (names and, in this order, options).
#  - changes: hospital -> hospital_blocked (main corridor blocked) and hospital -> hospital_wing (a new wing):
#    every configuration, source agents trained on the hospital (paper profile, seed s).
#  - life1..life5: hospital -> lifelong/hospital_1 -> ... -> hospital_5. At each change a TL chain transfers from
#    its own previous model; a retraining chain (variant none) trains from scratch.
# Every transfer run: 12000 episodes (the paper's hospital training length), eps and beta over 7000 (the house
# experiment's 1300 / 2200 of the source's training length), testing every 100 episodes.
stages:
  source:
    tool: train
    name: "hospital_paper_s{seed}"
    grid: {seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
    fixed: {map: hospital, profile: paper}
  changes:
    tool: transfer
    name: "{map}_{config}_s{seed}"
    grid:
      map: [hospital_blocked, hospital_wing]
      config:
        - {name: none, variant: none, epsilon-episodes: 7000}
        - {name: no-beta, variant: no-beta, epsilon-episodes: 7000}
        - {name: constant-beta, variant: constant-beta, epsilon-episodes: 7000}
        - {name: beta-decay, variant: beta-decay, epsilon-episodes: 7000}
        - {name: beta-decay+warm+eps, variant: beta-decay, epsilon-episodes: 7000, warm-start: true,
           epsilon-from-beta: true}
        # A target network (the fast profile's period): the paper's DQN has none.
        - {name: none+target, variant: none, epsilon-episodes: 7000, target-period: 250}
        - {name: beta-decay+target, variant: beta-decay, epsilon-episodes: 7000, target-period: 250}
        - {name: beta-decay+warm+eps+target, variant: beta-decay, epsilon-episodes: 7000, warm-start: true,
           epsilon-from-beta: true, target-period: 250}
        # beta0 from the source's testing success on the target (beyond the paper).
        - {name: beta-decay+warm+eps+succ+target, variant: beta-decay, epsilon-episodes: 7000, warm-start: true,
           epsilon-from-beta: true, beta0-from: source-success, target-period: 250}
        # The target agent on our fast DQN profile (its own eps schedule; stops when optimal).
        - {name: "fast:none", variant: none, profile: fast}
        - {name: "fast:beta-decay", variant: beta-decay, profile: fast}
        - {name: "fast:beta-decay+warm", variant: beta-decay, profile: fast, warm-start: true}
      seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    fixed: {source-map: hospital, source-model: {from: source}, episodes: 12000, eval-every: 100}
  life1:
    tool: transfer
    name: "life1_{chain}_s{seed}"
    grid: &chains
      chain:
        - {name: retrain (none), variant: none, epsilon-episodes: 7000}
        - {name: TL beta-decay, variant: beta-decay, epsilon-episodes: 7000}
        - {name: retrain (none+target), variant: none, epsilon-episodes: 7000, target-period: 250}
        - {name: TL beta-decay+warm+eps+target, variant: beta-decay, epsilon-episodes: 7000, warm-start: true,
           epsilon-from-beta: true, target-period: 250}
        - {name: TL beta-decay+warm+eps+succ+target, variant: beta-decay, epsilon-episodes: 7000, warm-start: true,
           epsilon-from-beta: true, beta0-from: source-success, target-period: 250}
        - {name: retrain (fast), variant: none, profile: fast}
        - {name: TL fast beta-decay, variant: beta-decay, profile: fast}
        - {name: TL fast beta-decay+warm, variant: beta-decay, profile: fast, warm-start: true}
      seed: [0, 1, 2, 3, 4]
    fixed: {source-map: hospital, source-model: {from: source}, map: lifelong/hospital_1_blocked, episodes: 12000,
            eval-every: 100}
  life2:
    tool: transfer
    name: "life2_{chain}_s{seed}"
    grid: *chains
    fixed: {source-map: lifelong/hospital_1_blocked, source-model: {from: life1}, map: lifelong/hospital_2_wing,
            episodes: 12000, eval-every: 100}
  life3:
    tool: transfer
    name: "life3_{chain}_s{seed}"
    grid: *chains
    fixed: {source-map: lifelong/hospital_2_wing, source-model: {from: life2},
            map: lifelong/hospital_3_imaging_closed, episodes: 12000, eval-every: 100}
  life4:
    tool: transfer
    name: "life4_{chain}_s{seed}"
    grid: *chains
    fixed: {source-map: lifelong/hospital_3_imaging_closed, source-model: {from: life3},
            map: lifelong/hospital_4_reopened, episodes: 12000, eval-every: 100}
  life5:
    tool: transfer
    name: "life5_{chain}_s{seed}"
    grid: *chains
    fixed: {source-map: lifelong/hospital_4_reopened, source-model: {from: life4},
            map: lifelong/hospital_5_vaccination, episodes: 12000, eval-every: 100}
