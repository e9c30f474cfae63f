// path_follower_node: drives the robot along a nav_msgs/Path (see path_follower_ros.h, docs/sim.md).
#include <ros/ros.h>

#include "path_follower_ros.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "path_follower_node");
  lifelong_nav::PathFollowerRos follower(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!follower.init())
    return 1;
  ros::spin();
  return 0;
}
