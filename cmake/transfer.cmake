# beta-decay transfer learning: state matching, beta schedule, EEE step choice (ROS-free core), transfer tool, tests.
add_library(lifelong_nav_transfer
  src/core/beta_schedule.cpp
  src/core/transfer.cpp)
target_link_libraries(lifelong_nav_transfer PUBLIC lifelong_nav_core)

ln_add_gtest(transfer_test SOURCES test/transfer_test.cpp LIBRARIES lifelong_nav_transfer)
