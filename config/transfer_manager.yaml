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
# Added after `options` for a change with a label (the planner's "blocked A-B" and "reopened A-B": one corridor
# less or more than the served map) onto a map of change_options_min_states states or more. Fine-tuning the served
# network at a quarter of fast's learning rate learned a corridor cut out of a 107-state braided maze to 100 %
# optimal in 3317-3959 episodes (seeds 0-2), where fast's rate needed 9202 to over 13800; on the 19-state
# house_loop it left 2 of 5 seeds short of 100 % within the 1000-episode cap (docs/bench_blocked.md).
change_options: [lr=0.0005]
change_options_min_states: 100
episodes: 0                      # 0: the profile's cap for the map (the fast profile stops at 100 % optimal)
seed: 0
max_yaml_bytes: 1048576          # bytes, largest yaml_text accepted
train_timeout: 3600.0            # s (wall time) to wait for the transfer before cancelling it
