// dqn_planner_node: serves a trained DQN planner over a topological map (see dqn_planner_ros.h, docs/ros_api.md).
#include <ros/ros.h>

#include <csignal>

#include "ros_params.h"
#include "dqn_planner_ros.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "dqn_planner");
  // Under a file-size limit a write fails with EFBIG (the model's temporary is then removed and the job reports it)
  // instead of the signal killing the node mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  lifelong_nav::DqnPlannerRos planner(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!planner.init())
    return lifelong_nav::exitAfterFailedStart(ros::NodeHandle("~"), "dqn_planner");
  lifelong_nav::startedAfterBackoff();
  ros::spin();
  return 0;
}
