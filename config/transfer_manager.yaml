# transfer_manager defaults (private parameters, read once at start; docs/ros_api.md).
# maps_dir, map_dir, history_dir are set by stack.launch.
planner: /dqn_planner            # namespace of the planner whose train action runs the transfer
# The transfer that docs/results/transfer/fast_profile.md found most even on the fast DQN the planner serves: plain
# beta-decay (every seed 100 % optimal on the three changes measured, at most 1.7x the episodes of retraining; warm
# start was quicker on the house and slower on both hospital changes). variant: none retrains from scratch, which on
# the fast DQN was the quickest on both hospital changes.
profile: fast
variant: beta-decay
options: []                      # further transfer/training options, "name=value" (docs/transfer.md)
episodes: 0                      # 0: the profile's cap for the map (the fast profile stops at 100 % optimal)
seed: 0
max_yaml_bytes: 1048576          # bytes, largest yaml_text accepted
train_timeout: 3600.0            # s (ROS time) to wait for the transfer before cancelling it
