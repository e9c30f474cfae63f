#include "tb3_sim_ros.h"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt32.h>

#include <cmath>

#include "lifelong_nav/sim/follower_controller.h"
#include "lifelong_nav/sim/occupancy.h"
#include "lifelong_nav/topo_map.h"
#include "ros_geometry.h"
#include "ros_params.h"
#include <thread>

namespace lifelong_nav
{
namespace
{
geometry_msgs::TransformStamped makeTransform(const std::string& parent, const std::string& child, double x, double y,
                                              double z, double yaw, const ros::Time& stamp)
{
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  t.transform.rotation = quaternionOfYaw(yaw);
  return t;
}

ros::Time fromNanoseconds(int64_t ns)
{
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

const char* kNode = "tb3_sim";

// A rate or duration parameter: strictly typed (ros_params.h), finite, > 0 (>= 0 when zero is allowed), bounded.
bool readRate(const ros::NodeHandle& pnh, const std::string& name, double& value, bool zero_ok, double max)
{
  return readNumber(pnh, name, value, kNode, 0.0, zero_ok, max);
}
}  // namespace

Tb3SimRos::Tb3SimRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh)
{}

bool Tb3SimRos::init()
{
  sim::WorldConfig config;
  int seed = 0;
  if (!readWorldPath() || !readPacing() || !readRobot(config, seed) || !readLidarMount(config.lidar.beams))
    return false;
  if (seed < 0)
  {
    ROS_FATAL("tb3_sim_node: ~seed must be >= 0, got %d", seed);
    return false;
  }
  config.seed = static_cast<uint64_t>(seed);
  if (!makeWorld(config))
    return false;
  advertise();
  ROS_INFO(
      "tb3_sim_node: world %s (%zu walls, %zu obstacles), physics %g Hz, scan %g Hz, odom %g Hz, "
      "real-time factor %g%s",
      world_path_.c_str(), world_->spec().walls.size(), world_->spec().obstacles.size(), physics_rate_, scan_rate_,
      odom_rate_, real_time_factor_,
      real_time_factor_ > 0.0 ? (wall_stamps_ ? " (wall-clock stamps, no /clock)" : "")
      : lockstep_ ? " (as fast as the cmd_vel publishers allow: lockstep)" : " (as fast as possible)");
  return true;
}

/// ~world, or the world the topological map names with `world:` (docs/map_format.md).
bool Tb3SimRos::readWorldPath()
{
  pnh_.getParam("world", world_path_);
  if (world_path_.empty())
  {
    // No world given: the one the topological map names with `world:` (docs/map_format.md).
    std::string map_path;
    pnh_.getParam("map", map_path);
    if (map_path.empty())
    {
      ROS_FATAL("tb3_sim_node: give ~world (a world file, docs/world_format.md) or ~map (a map that names one)");
      return false;
    }
    try
    {
      world_path_ = TopoMap::load(map_path).worldPath();
    }
    catch (const LifelongNavError& e)
    {
      ROS_FATAL("tb3_sim_node: %s", e.what());
      return false;
    }
    if (world_path_.empty())
    {
      ROS_FATAL("tb3_sim_node: map %s names no world (no `world:` key); give ~world", map_path.c_str());
      return false;
    }
  }
  return true;
}

/// The rates, lockstep, frames and clock parameters (docs/sim.md, "Time").
bool Tb3SimRos::readPacing()
{
  // Bounds keep every period at least a microsecond and every count finite (a 1e10 Hz step would be 0 ns).
  odom_frame_ = "odom";
  base_frame_ = "base_footprint";
  scan_frame_ = "base_scan";
  if (!readRate(pnh_, "real_time_factor", real_time_factor_, true, 1e4) ||
      !readRate(pnh_, "physics_rate", physics_rate_, false, 1e5) ||
      !readRate(pnh_, "scan_rate", scan_rate_, false, 1e4) || !readRate(pnh_, "odom_rate", odom_rate_, false, 1e4) ||
      !readRate(pnh_, "cmd_vel_timeout", cmd_vel_timeout_, false, 3600.0) ||
      !readRate(pnh_, "clock_max_wall_rate", clock_max_wall_rate_, true, 1e6) ||
      !readRate(pnh_, "map_resolution", map_resolution_, false, 10.0) ||
      !readRate(pnh_, "lockstep_period", lockstep_period_, false, 10.0) ||
      !readRate(pnh_, "lockstep_timeout", lockstep_timeout_, false, 60.0) ||
      !readParam(pnh_, "lockstep", lockstep_, kNode) ||
      !readParam(pnh_, "publish_map_to_odom", publish_map_to_odom_, kNode) ||
      !readParam(pnh_, "publish_body_frames", publish_body_frames_, kNode) ||
      !readParam(pnh_, "odom_frame", odom_frame_, kNode) || !readParam(pnh_, "base_frame", base_frame_, kNode) ||
      !readParam(pnh_, "scan_frame", scan_frame_, kNode))
    return false;
  lockstep_controllers_.setPeriod(std::llround(lockstep_period_ * 1e9));
  // Stamps follow /use_sim_time: sim time on /clock when it is true; wall time (no /clock) when it is false, which
  // only agrees with the physics at real-time factor 1.
  bool use_sim_time = false;
  ros::param::get("/use_sim_time", use_sim_time);
  wall_stamps_ = !use_sim_time;
  // A simulator restarted under running nodes (respawn) continues the clock where the last one left it
  // (~clock_resume, kept on the parameter server): time never jumps back under the nodes' tf buffers and timers.
  // It is kept twice a second of wall time with the pace of that moment, so the new clock starts past anything the
  // old one can have reached since: saved time + pace x wall time since the save (doubled), + 1 s.
  double resume = 0.0, resume_wall = 0.0, resume_pace = 0.0;
  if (!wall_stamps_ && pnh_.getParam("clock_resume", resume) && std::isfinite(resume) && resume > 0.0)
  {
    pnh_.getParam("clock_resume_wall", resume_wall);
    pnh_.getParam("clock_resume_pace", resume_pace);
    const double start = sim::resumeStart(resume, resume_wall, resume_pace, ros::WallTime::now().toSec());
    if (start > 0.0)
      clock_offset_ns_ = std::llround(start * 1e9);
    ROS_WARN("tb3_sim_node: continuing the clock of a previous simulator (%.3f s at its last save) at %.3f s; the "
             "robot respawns", resume, start);
  }
  if (wall_stamps_ && real_time_factor_ != 1.0)
  {
    ROS_FATAL("tb3_sim_node: /use_sim_time is false, so every stamp is wall time, which needs ~real_time_factor 1 "
              "(got %g); set /use_sim_time true (sim.launch use_sim_time:=true) to run at another factor",
              real_time_factor_);
    return false;
  }

  return true;
}

/// The robot's drive, lidar, noise and odometry faults (docs/real_robot.md), and the seed.
bool Tb3SimRos::readRobot(sim::WorldConfig& config, int& seed)
{
  auto& drive = config.robot.drive;
  if (!readParam(pnh_, "wheel_radius", drive.wheel_radius, kNode) ||
      !readParam(pnh_, "wheel_separation", drive.wheel_separation, kNode) ||
      !readParam(pnh_, "max_linear_speed", drive.max_linear_speed, kNode) ||
      !readParam(pnh_, "max_angular_speed", drive.max_angular_speed, kNode) ||
      !readParam(pnh_, "max_linear_acceleration", drive.max_linear_acceleration, kNode) ||
      !readParam(pnh_, "max_angular_acceleration", drive.max_angular_acceleration, kNode) ||
      !readParam(pnh_, "robot_radius", config.robot.radius, kNode) ||
      !readParam(pnh_, "wheel_noise", config.robot.wheel_noise, kNode) ||
      !readParam(pnh_, "scan_noise_stddev", config.lidar.noise_stddev, kNode) ||
      !readParam(pnh_, "scan_range_min", config.lidar.range_min, kNode) ||
      !readParam(pnh_, "scan_range_max", config.lidar.range_max, kNode) ||
      !readParam(pnh_, "scan_beams", config.lidar.beams, kNode) || !readParam(pnh_, "seed", seed, kNode) ||
      !readParam(pnh_, "lidar_yaw", lidar_yaw_, kNode) || !readParam(pnh_, "odom_drift", odom_drift_, kNode) ||
      !readParam(pnh_, "odom_yaw_drift", odom_yaw_drift_, kNode) || !readParam(pnh_, "odom_slip", odom_slip_, kNode) ||
      !readRate(pnh_, "odom_slip_period", odom_slip_period_, false, 1e6) ||
      !readRate(pnh_, "localisation_period", localisation_period_, false, 60.0))
    return false;
  if (!std::isfinite(odom_drift_) || !std::isfinite(odom_yaw_drift_) || !std::isfinite(odom_slip_) ||
      std::fabs(odom_drift_) > 1.0 || std::fabs(odom_yaw_drift_) > 1.0 || std::fabs(odom_slip_) > 10.0)
  {
    ROS_FATAL("tb3_sim_node: ~odom_drift and ~odom_yaw_drift must be finite and within +-1, ~odom_slip within +-10 m");
    return false;
  }
  // Seeded: the drift's direction and every slip's are the same run after run.
  slip_state_ = 0x9E3779B97F4A7C15ULL * (static_cast<uint64_t>(seed) + 1);
  drift_direction_ = 2.0 * M_PI * static_cast<double>((slip_state_ >> 11) % 1000003) / 1000003.0;
  return true;
}

/// ~lidar_yaw, which must be a whole number of the scanner's beams.
bool Tb3SimRos::readLidarMount(int beams_total)
{
  // A scanner mounted turned on the base: the world casts its beams from the base's heading, the published scan
  // starts lidar_yaw further round, and base_scan is turned by as much in tf. Only whole beams keep the two exact.
  if (beams_total > 0)
  {
    const double step = 2.0 * M_PI / beams_total;
    const double beams = std::isfinite(lidar_yaw_) ? lidar_yaw_ / step : 0.5;
    lidar_shift_ = static_cast<int>(std::llround(beams));
    if (!std::isfinite(lidar_yaw_) || std::fabs(beams - lidar_shift_) > 1e-6 || std::fabs(lidar_yaw_) > 2.0 * M_PI)
    {
      ROS_FATAL("tb3_sim_node: ~lidar_yaw %g rad must be a whole number of beams (%g rad each) within one turn",
                lidar_yaw_, step);
      return false;
    }
    if (lidar_shift_ != 0 && !publish_body_frames_)
      ROS_WARN("tb3_sim_node: ~lidar_yaw %g rad with ~publish_body_frames false: the URDF's base_scan joint must be "
               "turned by as much", lidar_yaw_);
  }
  return true;
}

bool Tb3SimRos::makeWorld(const sim::WorldConfig& config)
{
  try
  {
    const sim::WorldSpec spec = sim::loadWorldFile(world_path_);
    world_ = std::make_unique<sim::World>(spec, config);
  }
  catch (const LifelongNavError& e)
  {
    ROS_FATAL("tb3_sim_node: %s", e.what());
    return false;
  }
  map_frame_ = world_->spec().frame_id;
  if (scan_rate_ > physics_rate_ || odom_rate_ > physics_rate_)
    ROS_WARN("tb3_sim_node: ~scan_rate and ~odom_rate above ~physics_rate (%g Hz) are capped to it", physics_rate_);
  return true;
}

void Tb3SimRos::advertise()
{
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
  scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 5);
  if (drifting())
  {
    truth_pub_ = pnh_.advertise<nav_msgs::Odometry>("ground_truth", 10);
    last_true_ = world_->robot().pose;
  }
  collisions_pub_ = pnh_.advertise<std_msgs::UInt32>("collisions", 1, true);
  dropped_pub_ = pnh_.advertise<std_msgs::UInt32>("dropped_commands", 1, true);
  clamped_pub_ = pnh_.advertise<std_msgs::UInt32>("clamped_commands", 1, true);
  joints_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  cmd_sub_ = nh_.subscribe("cmd_vel", 10, &Tb3SimRos::onCmdVel, this, ros::TransportHints().tcpNoDelay());
  reset_srv_ = pnh_.advertiseService("reset_pose", &Tb3SimRos::onResetPose, this);
  suspend_tf_srv_ = pnh_.advertiseService("suspend_tf", &Tb3SimRos::onSuspendTf, this);
  add_srv_ = pnh_.advertiseService("add_obstacle", &Tb3SimRos::onAddObstacle, this);
  remove_srv_ = pnh_.advertiseService("remove_obstacle", &Tb3SimRos::onRemoveObstacle, this);
}

ros::Time Tb3SimRos::simNow() const
{
  return stampOf(world_->timeNanoseconds());
}

ros::Time Tb3SimRos::stampOf(int64_t sim_ns) const
{
  return wall_stamps_ ? ros::Time::now() : fromNanoseconds(clock_offset_ns_ + sim_ns);
}

void Tb3SimRos::publishStatic()
{
  const sim::LidarConfig& lidar = world_->config().lidar;
  std::vector<geometry_msgs::TransformStamped> transforms;
  if (publish_body_frames_)  // else robot_state_publisher publishes them from the URDF
  {
    transforms.push_back(makeTransform(base_frame_, scan_frame_, lidar.x, lidar.y, lidar.z, lidar_yaw_, simNow()));
    // TurtleBot3's base_link sits 10 mm above base_footprint.
    transforms.push_back(makeTransform(base_frame_, "base_link", 0.0, 0.0, 0.010, 0.0, simNow()));
  }
  if (publish_map_to_odom_ && !drifting())  // ground-truth odometry: the odom frame coincides with the world frame
    transforms.push_back(makeTransform(map_frame_, odom_frame_, 0.0, 0.0, 0.0, 0.0, simNow()));
  static_tf_.sendTransform(transforms);
}

void Tb3SimRos::publishClock(const ros::Time& now)
{
  if (wall_stamps_)
    return;  // wall time: nobody listens to /clock
  rosgraph_msgs::Clock msg;
  msg.clock = now;
  clock_pub_.publish(msg);
}

void Tb3SimRos::publishOdom(const ros::Time& now)
{
  sim::RobotState s = world_->robot();
  if (drifting())
  {
    // The truth, for tests (the world frame); then odometry as a real base's: off by an error that grows with the
    // distance travelled.
    nav_msgs::Odometry truth;
    truth.header.stamp = now;
    truth.header.frame_id = map_frame_;
    truth.child_frame_id = base_frame_;
    truth.pose.pose.position.x = s.pose.x;
    truth.pose.pose.position.y = s.pose.y;
    truth.pose.pose.orientation = quaternionOfYaw(s.pose.yaw);
    truth.twist.twist.linear.x = s.velocity.linear;
    truth.twist.twist.angular.z = s.velocity.angular;
    truth_pub_.publish(truth);
    const double d = std::hypot(s.pose.x - last_true_.x, s.pose.y - last_true_.y);
    last_true_ = s.pose;
    if (d < 1.0)  // not a teleport (~reset_pose)
    {
      odom_error_.x += odom_drift_ * d * std::cos(drift_direction_);
      odom_error_.y += odom_drift_ * d * std::sin(drift_direction_);
      odom_error_.yaw += odom_yaw_drift_ * d;
    }
    s.pose = sim::compose(odom_error_, s.pose);
  }
  nav_msgs::Odometry odom;
  odom.header.stamp = now;
  odom.header.frame_id = odom_frame_;
  odom.child_frame_id = base_frame_;
  odom.pose.pose.position.x = s.pose.x;
  odom.pose.pose.position.y = s.pose.y;
  odom.pose.pose.orientation = quaternionOfYaw(s.pose.yaw);
  odom.twist.twist.linear.x = s.velocity.linear;
  odom.twist.twist.angular.z = s.velocity.angular;
  // Planar robot: x, y, yaw are known well; z, roll, pitch are not estimated at all (large variance).
  const double known = 1e-4, unknown = 1e6;
  for (int i = 0; i < 6; ++i)
  {
    const bool planar = i == 0 || i == 1 || i == 5;
    odom.pose.covariance[i * 6 + i] = planar ? known : unknown;
    odom.twist.covariance[i * 6 + i] = planar ? known : unknown;
  }
  odom_pub_.publish(odom);
  if (!tf_suspended_)
    tf_.sendTransform(makeTransform(odom_frame_, base_frame_, s.pose.x, s.pose.y, 0.0, s.pose.yaw, now));
}

void Tb3SimRos::publishLocalisation(const ros::Time& now)
{
  // map -> odom as amcl publishes it: the correction that puts the drifted odometry back on the truth, stamped ahead
  // by one period (amcl's transform_tolerance) so that tf can look the robot up between two corrections.
  const sim::Pose2D& e = odom_error_;
  const double c = std::cos(e.yaw), sn = std::sin(e.yaw);
  tf_.sendTransform(makeTransform(map_frame_, odom_frame_, -c * e.x - sn * e.y, sn * e.x - c * e.y, 0.0, -e.yaw,
                                  now + ros::Duration(localisation_period_)));
}

void Tb3SimRos::publishScan(const ros::Time& now)
{
  world_->scan(ranges_);
  const sim::LidarConfig& lidar = world_->config().lidar;
  sensor_msgs::LaserScan scan;
  scan.header.stamp = now;
  scan.header.frame_id = scan_frame_;
  scan.angle_increment = static_cast<float>(2.0 * M_PI / lidar.beams);
  scan.angle_min = 0.0f;
  scan.angle_max = scan.angle_increment * static_cast<float>(lidar.beams - 1);
  scan.time_increment = 0.0f;  // every beam is cast at the same instant
  scan.scan_time = static_cast<float>(1.0 / scan_rate_);
  scan.range_min = static_cast<float>(lidar.range_min);
  scan.range_max = static_cast<float>(lidar.range_max);
  if (lidar_shift_ == 0)
    scan.ranges = ranges_;
  else
  {
    const int n = static_cast<int>(ranges_.size());
    scan.ranges.resize(ranges_.size());
    for (int i = 0; i < n; ++i)
      scan.ranges[static_cast<size_t>(i)] = ranges_[static_cast<size_t>(((i + lidar_shift_) % n + n) % n)];
  }
  scan_pub_.publish(scan);
}

void Tb3SimRos::publishJointStates(const ros::Time& now, double dt)
{
  // Wheel angles integrated from the executed body velocity (v ∓ ω·L/2) / r, for robot_state_publisher.
  const sim::DiffDriveLimits& d = world_->config().robot.drive;
  const sim::BodyVelocity v = world_->robot().velocity;
  const double wl = (v.linear - 0.5 * v.angular * d.wheel_separation) / d.wheel_radius;
  const double wr = (v.linear + 0.5 * v.angular * d.wheel_separation) / d.wheel_radius;
  wheel_left_ = std::remainder(wheel_left_ + wl * dt, 2.0 * M_PI);
  wheel_right_ = std::remainder(wheel_right_ + wr * dt, 2.0 * M_PI);
  sensor_msgs::JointState js;
  js.header.stamp = now;
  js.name = { "wheel_left_joint", "wheel_right_joint" };
  js.position = { wheel_left_, wheel_right_ };
  js.velocity = { wl, wr };
  joints_pub_.publish(js);
}

void Tb3SimRos::publishOccupancy()
{
  std::vector<sim::BoxSpec> boxes = world_->spec().walls;
  for (const sim::BoxSpec& b : world_->obstacles())
    boxes.push_back(b);
  const sim::OccupancyRaster g = sim::rasterizeBoxes(boxes, map_resolution_);
  nav_msgs::OccupancyGrid grid;
  grid.header.stamp = simNow();
  grid.header.frame_id = map_frame_;
  grid.info.map_load_time = grid.header.stamp;
  grid.info.resolution = static_cast<float>(g.resolution);
  grid.info.width = static_cast<uint32_t>(g.width);
  grid.info.height = static_cast<uint32_t>(g.height);
  grid.info.origin.position.x = g.origin_x;
  grid.info.origin.position.y = g.origin_y;
  grid.info.origin.orientation.w = 1.0;
  grid.data = g.cells;
  map_pub_.publish(grid);
}

void Tb3SimRos::publishCounters()
{
  const uint32_t contacts = world_->contactCount();
  if (!contacts_published_ || contacts != published_contacts_)
  {
    std_msgs::UInt32 msg;
    msg.data = contacts;
    collisions_pub_.publish(msg);
    if (contacts_published_ && contacts > published_contacts_)
    {
      const sim::Pose2D p = world_->robot().pose;
      ROS_WARN("tb3_sim_node: contact %u at t=%.3f s, robot at (%.3f, %.3f)", contacts, world_->time(), p.x, p.y);
    }
    published_contacts_ = contacts;
    contacts_published_ = true;
  }
  if (counters_dirty_)
  {
    std_msgs::UInt32 msg;
    msg.data = dropped_commands_;
    dropped_pub_.publish(msg);
    msg.data = clamped_commands_;
    clamped_pub_.publish(msg);
    counters_dirty_ = false;
  }
}

/// run()'s timers: what is due when, in sim time, and the wall time of the last /clock.
struct Tb3SimRos::Schedule
{
  int64_t step_ns;
  int64_t timeout_ns;     ///< the cmd_vel watchdog
  double clock_min_wall;  ///< s (wall) between two /clock messages at most once per step
  sim::Periodic scan, odom, localisation, slip;
  int64_t last_joint_ns;
  ros::WallTime last_clock_wall;
};

Tb3SimRos::Schedule Tb3SimRos::makeSchedule() const
{
  const int64_t step_ns = std::llround(1e9 / physics_rate_);
  const int64_t scan_ns = std::max(step_ns, static_cast<int64_t>(std::llround(1e9 / scan_rate_)));
  const int64_t odom_ns = std::max(step_ns, static_cast<int64_t>(std::llround(1e9 / odom_rate_)));
  const int64_t loc_ns = std::llround(localisation_period_ * 1e9), slip_ns = std::llround(odom_slip_period_ * 1e9);
  const int64_t now = world_->timeNanoseconds();
  // The cap only matters when the configured pace would exceed it; below that /clock ticks every step,
  // even when a loaded machine makes the loop catch up in bursts.
  return Schedule{step_ns,
                  std::llround(cmd_vel_timeout_ * 1e9),
                  sim::clockMinWallPeriod(clock_max_wall_rate_, real_time_factor_, physics_rate_),
                  sim::Periodic(scan_ns, scan_ns),
                  sim::Periodic(odom_ns, odom_ns),
                  sim::Periodic(loc_ns, now + loc_ns),
                  sim::Periodic(slip_ns, now + slip_ns),
                  now,
                  ros::WallTime::now()};
}

void Tb3SimRos::publishDue(Schedule& due, int64_t t, const ros::WallTime& wall)
{
  const ros::Time stamp = stampOf(t);
  const bool odom_due = due.odom.due(t), scan_due = due.scan.due(t);
  // /clock every step, but never faster than clock_max_wall_rate in wall time (when far faster than
  // real time, rospy subscribers could not keep up); always before an odom or scan with that stamp.
  if (odom_due || scan_due || (wall - due.last_clock_wall).toSec() >= due.clock_min_wall)
  {
    publishClock(stamp);
    due.last_clock_wall = wall;
  }
  if (drifting() && odom_slip_ != 0.0 && due.slip.due(t))
  {
    // A wheel slips: odometry jumps, and the next correction of map -> odom takes it back.
    slip_state_ = slip_state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    const double a = 2.0 * M_PI * static_cast<double>((slip_state_ >> 11) % 1000003) / 1000003.0;
    odom_error_.x += odom_slip_ * std::cos(a);
    odom_error_.y += odom_slip_ * std::sin(a);
    due.slip.ran(t);
  }
  if (drifting() && due.localisation.due(t))
  {
    publishLocalisation(stamp);
    due.localisation.ran(t);
  }
  if (odom_due)
  {
    publishOdom(stamp);
    publishJointStates(stamp, static_cast<double>(t - due.last_joint_ns) * 1e-9);
    due.last_joint_ns = t;
    due.odom.ran(t);
  }
  if (scan_due)
  {
    publishScan(stamp);
    due.scan.ran(t);
  }
  publishCounters();
}

void Tb3SimRos::run()
{
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  publishStatic();
  publishOccupancy();
  publishClock(simNow());
  publishOdom(simNow());
  if (drifting())
    publishLocalisation(simNow());
  publishScan(simNow());
  publishCounters();
  Schedule due = makeSchedule();
  const double dt = static_cast<double>(due.step_ns) * 1e-9;
  sim::Pacer pacer(real_time_factor_, world_->timeNanoseconds(), due.last_clock_wall.toSec());
  sim::ResumeSaver resume(simNow().toSec(), due.last_clock_wall.toSec());

  const bool lockstep = lockstep_ && real_time_factor_ == 0.0 && !wall_stamps_;
  if (lockstep && clock_offset_ns_ > 0)
  {
    // Restarted under running nodes: let their cmd_vel publishers reconnect before the clock moves.
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_);
    while (ros::ok() && cmd_sub_.getNumPublishers() == 0 && ros::WallTime::now() < until)
      queue->callAvailable(ros::WallDuration(0.001));
  }
  while (ros::ok())
  {
    queue->callAvailable();
    if (lockstep)
      waitForControllers(due.step_ns, queue);
    if (last_cmd_ns_ >= 0 && world_->timeNanoseconds() - last_cmd_ns_ > due.timeout_ns)
      stopCommanded();  // cmd_vel watchdog: no command for cmd_vel_timeout (sim time) → stop
    world_->step(dt);
    const int64_t t = world_->timeNanoseconds();
    const ros::WallTime wall = ros::WallTime::now();
    publishDue(due, t, wall);
    if (!wall_stamps_ && resume.due(wall.toSec()))
    {
      const double sim_s = stampOf(t).toSec();
      pnh_.setParam("clock_resume_pace", resume.save(sim_s, wall.toSec()));
      pnh_.setParam("clock_resume_wall", wall.toSec());
      pnh_.setParam("clock_resume", sim_s);
    }
    const sim::Pacer::Decision pace = pacer.after(t, ros::WallTime::now().toSec());
    if (pace.sleep_s > 0.0)
      ros::WallDuration(pace.sleep_s).sleep();
    else if (pace.behind)  // too slow to keep up (CPU starved): re-anchored instead of racing to catch up
      ROS_WARN_THROTTLE(10.0, "tb3_sim_node: cannot keep real-time factor %g; running behind", real_time_factor_);
  }
}
}  // namespace lifelong_nav
