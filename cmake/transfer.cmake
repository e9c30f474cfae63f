# beta-decay transfer learning (ROS-free): state matching, beta schedule, EEE step choice, the transfer run on top
# of the DQN trainer (lifelong_nav_dqn), the `transfer` tool and their tests.
add_library(lifelong_nav_transfer
  src/core/beta_schedule.cpp
  src/core/transfer.cpp
  src/core/transfer_trainer.cpp)
target_link_libraries(lifelong_nav_transfer PUBLIC lifelong_nav_dqn)
set_target_properties(lifelong_nav_transfer PROPERTIES POSITION_INDEPENDENT_CODE ON)

# After catkin_package: lands in devel/lib/lifelong_nav, so `rosrun lifelong_nav transfer`.
add_executable(transfer src/tools/transfer.cpp)
target_link_libraries(transfer lifelong_nav_transfer lifelong_nav_cli)

ln_add_gtest(transfer_test SOURCES test/transfer_test.cpp LIBRARIES lifelong_nav_transfer)
ln_add_gtest(transfer_trainer_test SOURCES test/transfer_trainer_test.cpp LIBRARIES lifelong_nav_transfer)
add_dependencies(transfer_trainer_test transfer train)
target_compile_definitions(transfer_trainer_test PRIVATE LN_TRANSFER_BIN="$<TARGET_FILE:transfer>"
                                                         LN_TRAIN_BIN="$<TARGET_FILE:train>")
