/// @file tb3_sim_ros.h
/// ROS wrapper of the Bullet world (docs/world_format.md): steps lifelong_nav::sim::World at ~physics_rate, paces
/// it at ~real_time_factor against the wall clock (0 = as fast as possible), and publishes /clock,
/// odom, tf (odom → base_footprint, static map → odom and base_footprint → base_scan), scan and
/// ~collisions. Subscribes cmd_vel (with a watchdog); services ~reset_pose, ~add_obstacle, ~remove_obstacle.
#pragma once

#include <geometry_msgs/Twist.h>
#include <lifelong_nav/AddObstacle.h>
#include <lifelong_nav/RemoveObstacle.h>
#include <lifelong_nav/ResetPose.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/sim/pacing.h"
#include "lifelong_nav/sim/world.h"

namespace lifelong_nav
{
class Tb3SimRos
{
public:
  /// `nh` for the public topics (cmd_vel, odom, scan), `pnh` for parameters, ~collisions and services.
  Tb3SimRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);

  /// Read the parameters once and build the world. Logs the reason and returns false on any error.
  bool init();
  /// Step, publish and pace until shutdown. Callbacks run on this thread between steps.
  void run();

private:
  void onCmdVel(const ros::MessageEvent<const geometry_msgs::Twist>& event);
  void waitForControllers(int64_t step_ns, ros::CallbackQueue* queue);
  /// Stop the robot and forget the command that was moving it (the watchdog, a quiet controller in lockstep).
  void stopCommanded();
  bool onResetPose(ResetPose::Request& req, ResetPose::Response& res);
  bool onAddObstacle(AddObstacle::Request& req, AddObstacle::Response& res);
  bool onRemoveObstacle(RemoveObstacle::Request& req, RemoveObstacle::Response& res);
  bool onSuspendTf(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);

  // init()'s steps, in order; each names what it refuses with ROS_FATAL and returns false.
  bool readWorldPath();
  bool readPacing();
  bool readRobot(sim::WorldConfig& config, int& seed);
  bool readLidarMount(int beams_total);
  bool makeWorld(const sim::WorldConfig& config);
  void advertise();
  struct Schedule;
  Schedule makeSchedule() const;
  void publishDue(Schedule& due, int64_t t, const ros::WallTime& wall);  ///< what is due after a step at t
  void publishStatic();
  void publishClock(const ros::Time& now);
  void publishOdom(const ros::Time& now);
  void publishScan(const ros::Time& now);
  void publishCounters();
  void publishJointStates(const ros::Time& now, double dt);
  void publishOccupancy();
  ros::Time simNow() const;
  /// The stamp of sim time `sim_ns`: itself on /clock, or the wall time now when /use_sim_time is false.
  ros::Time stampOf(int64_t sim_ns) const;

  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<sim::World> world_;

  // Parameters (see config/tb3_sim.yaml for units and defaults).
  std::string world_path_;
  double real_time_factor_ = 1.0;
  double physics_rate_ = 200.0;
  double scan_rate_ = 5.0;
  double odom_rate_ = 50.0;
  double cmd_vel_timeout_ = 0.5;
  double clock_max_wall_rate_ = 1000.0;
  bool publish_map_to_odom_ = true;
  bool publish_body_frames_ = true;  ///< base_footprint -> base_link / base_scan (off when robot_state_publisher runs)
  double map_resolution_ = 0.05;     ///< m per cell of the `map` occupancy grid
  int64_t clock_offset_ns_ = 0;      ///< sim time of a previous simulator this one continues (~clock_resume)
  bool tf_suspended_ = false;        ///< ~suspend_tf: odom -> base_footprint not broadcast (fault injection)
  bool wall_stamps_ = false;         ///< /use_sim_time false: stamps are wall time, no /clock
  bool lockstep_ = true;             ///< at real_time_factor 0, wait for the cmd_vel publishers
  double lockstep_period_ = 0.06;    ///< s (sim), how far ahead of a controller's last command time may run
  double lockstep_timeout_ = 0.5;    ///< s (wall), after which a quiet controller is not waited for
  sim::Lockstep lockstep_controllers_;  ///< the cmd_vel publishers lockstep waits for (sim/pacing.h)
  std::string commander_;  ///< cmd_vel publisher whose command is moving the robot (empty: none, or stopped)
  std::string map_frame_, odom_frame_, base_frame_, scan_frame_;

  ros::Publisher clock_pub_, odom_pub_, scan_pub_, collisions_pub_, dropped_pub_, clamped_pub_, joints_pub_, map_pub_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer reset_srv_, add_srv_, remove_srv_, suspend_tf_srv_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;

  int64_t last_cmd_ns_ = -1;  ///< sim time of the last accepted command, -1 = none since the last stop
  uint32_t dropped_commands_ = 0;
  uint32_t clamped_commands_ = 0;
  bool counters_dirty_ = true;
  uint32_t published_contacts_ = 0;
  bool contacts_published_ = false;
  std::vector<float> ranges_;
  double lidar_yaw_ = 0.0;  ///< rad, base_scan turned about z on the base (~lidar_yaw, a whole number of beams)
  int lidar_shift_ = 0;     ///< that turn in beams: published beam i is the forward-facing scanner's beam i + shift

  // "Real robot" localisation (docs/real_robot.md): odometry drifts from the truth and map -> odom is published on
  // /tf in steps, as amcl corrects it, instead of the static identity. On when ~odom_drift, ~odom_yaw_drift or
  // ~odom_slip is not 0.
  bool drifting() const
  {
    return odom_drift_ != 0.0 || odom_yaw_drift_ != 0.0 || odom_slip_ != 0.0;
  }
  void publishLocalisation(const ros::Time& now);
  double odom_drift_ = 0.0;           ///< m of odometry error per m travelled, in a seeded direction
  double odom_yaw_drift_ = 0.0;       ///< rad of odometry heading error per m travelled
  double odom_slip_ = 0.0;            ///< m, an odometry jump in a seeded direction every odom_slip_period
  double odom_slip_period_ = 10.0;    ///< s (sim)
  double localisation_period_ = 0.5;  ///< s (sim) between map -> odom corrections
  sim::Pose2D odom_error_;            ///< the odom frame's pose in the world: odom pose = error ∘ true pose
  sim::Pose2D last_true_;             ///< true pose at the last odometry update
  double drift_direction_ = 0.0;      ///< rad
  uint64_t slip_state_ = 0;           ///< seeded generator of the slip directions
  ros::Publisher truth_pub_;
  double wheel_left_ = 0.0, wheel_right_ = 0.0;  ///< rad, integrated wheel angles for joint_states
};
}  // namespace lifelong_nav
