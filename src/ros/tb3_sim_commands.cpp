/// @file tb3_sim_commands.cpp
/// What tb3_sim_node is told from outside (tb3_sim_ros.h): cmd_vel, which feeds the watchdog and lockstep (waiting
/// for the cmd_vel publishers at real-time factor 0, docs/sim.md "Time"), and the services ~reset_pose,
/// ~add_obstacle, ~remove_obstacle and ~suspend_tf.
#include "tb3_sim_ros.h"

#include <ros/callback_queue.h>

namespace lifelong_nav
{
void Tb3SimRos::onCmdVel(const ros::MessageEvent<const geometry_msgs::Twist>& event)
{
  const geometry_msgs::Twist::ConstPtr& msg = event.getMessage();
  // Lockstep: this controller has answered up to now.
  lockstep_controllers_.commanded(event.getPublisherName(), world_->timeNanoseconds());
  try
  {
    const sim::CommandResult r = world_->setCommand(msg->linear.x, msg->angular.z);
    if (r == sim::CommandResult::Rejected)
    {
      ++dropped_commands_;
      counters_dirty_ = true;
      ROS_WARN_THROTTLE(1.0, "tb3_sim_node: dropped a non-finite cmd_vel (v=%g, w=%g); %u dropped so far",
                        msg->linear.x, msg->angular.z, dropped_commands_);
      return;
    }
    if (r == sim::CommandResult::Clamped)
    {
      ++clamped_commands_;
      counters_dirty_ = true;
      ROS_WARN_THROTTLE(5.0, "tb3_sim_node: clamped cmd_vel (v=%g, w=%g) to |v|<=%g, |w|<=%g; %u clamped so far",
                        msg->linear.x, msg->angular.z, world_->config().robot.drive.max_linear_speed,
                        world_->config().robot.drive.max_angular_speed, clamped_commands_);
    }
    last_cmd_ns_ = world_->timeNanoseconds();
    if (msg->linear.x != 0.0 || msg->angular.z != 0.0)
      commander_ = event.getPublisherName();
    else
      commander_.clear();
  }
  catch (const std::exception& e)
  {
    ROS_ERROR_THROTTLE(1.0, "tb3_sim_node: cmd_vel ignored: %s", e.what());
  }
}

void Tb3SimRos::waitForControllers(int64_t step_ns, ros::CallbackQueue* queue)
{
  // Lockstep (real_time_factor 0; the rules are sim::Lockstep's, sim/pacing.h): a controller that stays quiet for
  // ~lockstep_timeout of wall time (idle, or gone) is not waited for until it commands again.
  const int publishers = static_cast<int>(cmd_sub_.getNumPublishers());
  if (lockstep_controllers_.newcomers(publishers))
  {
    // A publisher connected but has not commanded yet (a controller starting, or reconnecting to a restarted
    // simulator): give it lockstep_timeout of wall time to send its first command before running without it.
    publishClock(simNow());
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_);
    while (ros::ok() && static_cast<int>(lockstep_controllers_.controllers()) < publishers &&
           ros::WallTime::now() < until)
      queue->callAvailable(ros::WallDuration(0.0002));
  }
  auto next = [&] { return world_->timeNanoseconds() + step_ns; };
  if (!lockstep_controllers_.lagging(next()))
    return;
  publishClock(simNow());  // the controllers must see the time they are due at, whatever the /clock cap skipped
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_);
  while (ros::ok() && lockstep_controllers_.lagging(next()) && ros::WallTime::now() < deadline)
    queue->callAvailable(ros::WallDuration(0.0002));
  for (const std::string& who : lockstep_controllers_.giveUp(next()))
  {
    ROS_INFO("tb3_sim_node: lockstep: %s sent no cmd_vel for %g s (wall); not waiting for it until it commands "
             "again", who.c_str(), lockstep_timeout_);
    if (who == commander_)
    {
      // Its last command would otherwise drive the robot on, unwatched, until the cmd_vel watchdog while the clock
      // runs without it (a controller starved on a loaded machine, or killed): stop until it commands again.
      stopCommanded();
      ROS_INFO("tb3_sim_node: lockstep: stopped the robot, whose last command came from %s", who.c_str());
    }
  }
}

bool Tb3SimRos::onSuspendTf(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res)
{
  // Fault injection for the nodes downstream: without odom -> base_footprint they must stop and recover.
  tf_suspended_ = req.data;
  res.success = true;
  res.message = tf_suspended_ ? "tf odom -> base_footprint suspended" : "tf odom -> base_footprint published again";
  ROS_WARN("tb3_sim_node: %s", res.message.c_str());
  return true;
}

bool Tb3SimRos::onResetPose(ResetPose::Request& req, ResetPose::Response& res)
{
  try
  {
    world_->resetRobot({req.x, req.y, req.yaw});
    last_cmd_ns_ = -1;
    res.success = true;
    res.message =
        "robot at (" + std::to_string(req.x) + ", " + std::to_string(req.y) + ", " + std::to_string(req.yaw) + ")";
  }
  catch (const std::exception& e)
  {
    res.success = false;
    res.message = e.what();
    ROS_WARN("tb3_sim_node: reset_pose refused: %s", e.what());
  }
  return true;
}

bool Tb3SimRos::onAddObstacle(AddObstacle::Request& req, AddObstacle::Response& res)
{
  try
  {
    sim::BoxSpec box;
    box.name = req.name;
    box.x = req.x;
    box.y = req.y;
    box.size_x = req.size_x;
    box.size_y = req.size_y;
    box.yaw = req.yaw;
    const bool replaced = world_->addObstacle(box);
    publishOccupancy();
    res.success = true;
    res.message = std::string(replaced ? "replaced" : "added") + " obstacle '" + req.name + "'";
    ROS_INFO("tb3_sim_node: %s", res.message.c_str());
  }
  catch (const std::exception& e)
  {
    res.success = false;
    res.message = e.what();
    ROS_WARN("tb3_sim_node: add_obstacle refused: %s", e.what());
  }
  return true;
}

bool Tb3SimRos::onRemoveObstacle(RemoveObstacle::Request& req, RemoveObstacle::Response& res)
{
  try
  {
    res.success = world_->removeObstacle(req.name);
    if (res.success)
      publishOccupancy();
    res.message = res.success ? "removed obstacle '" + req.name + "'" : "no obstacle named '" + req.name + "'";
  }
  catch (const std::exception& e)
  {
    res.success = false;
    res.message = e.what();
  }
  return true;
}

void Tb3SimRos::stopCommanded()
{
  world_->stop();
  last_cmd_ns_ = -1;
  commander_.clear();
}
}  // namespace lifelong_nav
