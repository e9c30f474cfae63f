# transfer_manager defaults (private parameters, read once at start; docs/ros_api.md).
# maps_dir, map_dir, history_dir are set by stack.launch / robot.launch; alone they default to the package's maps/
# and $ROS_HOME/lifelong_nav/{maps,history} (the planner's default state folder).
planner: /dqn_planner            # namespace of the planner whose train action runs the transfer
# The transfer the manager runs at every change, on the fast DQN the planner serves: beta-decay with the source's
# weights as the start (warm start). Over five successive hospital changes (docs/transfer.md, "Lifelong") it kept
# up with retraining (2500 vs. 2480 episodes, every change at 100 %), where plain beta-decay needed 6140 and left
# one change short; on single changes it was quicker on the house and about even on the hospital
# (docs/results/transfer/fast_profile.md). variant: none retrains from scratch, as quick on the hospital changes.
profile: fast
variant: beta-decay
options: [warm-start=1]          # further transfer/training options, "name=value" (docs/transfer.md)
episodes: 0                      # 0: the profile's cap for the map (the fast profile stops at 100 % optimal)
seed: 0
max_yaml_bytes: 1048576          # bytes, largest yaml_text accepted
train_timeout: 3600.0            # s (wall time) to wait for the transfer before cancelling it
