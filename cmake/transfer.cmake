# beta-decay transfer learning (ROS-free): state matching, beta schedule, EEE step choice, the transfer run on top
# of the DQN trainer (lifelong_nav_dqn), the `transfer` tool and their tests.
ln_area(dqn)
add_library(lifelong_nav_transfer
  src/core/beta_schedule.cpp
  src/core/transfer.cpp
  src/core/transfer_trainer.cpp
  src/core/planner_service.cpp
  src/core/goal_routes.cpp)
target_link_libraries(lifelong_nav_transfer PUBLIC lifelong_nav_dqn)
set_target_properties(lifelong_nav_transfer PROPERTIES POSITION_INDEPENDENT_CODE ON)

# After catkin_package: lands in devel/lib/lifelong_nav, so `rosrun lifelong_nav transfer`.
add_executable(lifelong_nav_transfer_tool src/tools/transfer.cpp)
set_target_properties(lifelong_nav_transfer_tool PROPERTIES OUTPUT_NAME transfer)
target_link_libraries(lifelong_nav_transfer_tool lifelong_nav_transfer lifelong_nav_cli)

ln_add_gtest(transfer_test SOURCES test/transfer_test.cpp LIBRARIES lifelong_nav_transfer)
ln_add_gtest(graph_map_test SOURCES test/graph_map_test.cpp LIBRARIES lifelong_nav_transfer)
ln_add_gtest(transfer_trainer_test SOURCES test/transfer_trainer_test.cpp LIBRARIES lifelong_nav_transfer)
if(TARGET lifelong_nav_transfer_trainer_test)
  add_dependencies(lifelong_nav_transfer_trainer_test lifelong_nav_transfer_tool lifelong_nav_train)
  target_compile_definitions(lifelong_nav_transfer_trainer_test PRIVATE LN_TRANSFER_BIN="$<TARGET_FILE:lifelong_nav_transfer_tool>"
                                                                   LN_TRAIN_BIN="$<TARGET_FILE:lifelong_nav_train>")
endif()
ln_add_gtest(planner_service_test SOURCES test/planner_service_test.cpp LIBRARIES lifelong_nav_transfer)

ln_install_targets(lifelong_nav_transfer lifelong_nav_transfer_tool)
