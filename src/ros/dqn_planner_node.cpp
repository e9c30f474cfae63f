// dqn_planner_node: serves a trained DQN planner over a topological map (see dqn_planner_ros.h, docs/ros_api.md).
#include <ros/ros.h>

#include "dqn_planner_ros.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "dqn_planner");
  lifelong_nav::DqnPlannerRos planner(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!planner.init())
    return 1;
  ros::spin();
  return 0;
}
