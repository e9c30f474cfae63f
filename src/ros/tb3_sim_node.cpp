// tb3_sim_node: the Bullet TurtleBot3 Burger simulator (see tb3_sim_ros.h, docs/sim.md).
#include <ros/ros.h>

#include "ros_params.h"
#include "tb3_sim_ros.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "tb3_sim_node");
  lifelong_nav::Tb3SimRos sim(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!sim.init())
    return lifelong_nav::exitAfterFailedStart(ros::NodeHandle("~"), "tb3_sim");
  lifelong_nav::startedAfterBackoff();
  sim.run();
  return 0;
}
