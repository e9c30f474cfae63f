# transfer_manager defaults (private parameters, read once at start; docs/ros_api.md).
# maps_dir, map_dir, history_dir are set by stack.launch.
planner: /dqn_planner            # namespace of the planner whose train action runs the transfer
# The transfer that docs/transfer.md found best on the fast DQN the planner serves: beta-decay with a warm start
# (fewer episodes than retraining at all eight changes measured).
profile: fast
variant: beta-decay
options: ["warm-start=1"]        # further transfer/training options, "name=value" (docs/transfer.md)
episodes: 0                      # 0: the profile's cap for the map (the fast profile stops at 100 % optimal)
seed: 0
max_yaml_bytes: 1048576          # bytes, largest yaml_text accepted
train_timeout: 3600.0            # s (ROS time) to wait for the transfer before cancelling it
