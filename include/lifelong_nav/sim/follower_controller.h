/// @file follower_controller.h
/// The path follower's control law, ROS-free: drive a differential-drive base through a list of
/// points in order (turning in place at sharp corners), stop at the last one, and give up when no
/// progress is made for a while. path_follower_node wraps it with tf2, topics and a timer.
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/sim/diff_drive.h"
#include "lifelong_nav/sim/world_file.h"

namespace lifelong_nav
{
namespace sim
{
/// Tuning of the follower; all defaults live (with units) in config/path_follower.yaml too.
struct FollowerParams
{
  double max_linear_speed = 0.22;         ///< m/s
  double max_angular_speed = 2.0;         ///< rad/s
  double max_linear_acceleration = 1.0;   ///< m/s²
  double max_angular_acceleration = 3.0;  ///< rad/s²
  double waypoint_tolerance = 0.10;       ///< m, an intermediate point counts as passed within this
  double goal_tolerance = 0.05;           ///< m, the last point counts as reached within this
  double heading_gain = 2.5;              ///< 1/s, ω = gain · heading error
  double linear_gain = 1.0;               ///< 1/s, v ≤ gain · distance when slowing for a point
  double rotate_in_place_angle = 0.6;     ///< rad, turn on the spot when the heading error is larger
  double corner_angle = 0.3;              ///< rad, slow down for a point whose turn is sharper
  double blocked_timeout = 10.0;          ///< s without progress before giving up
  double progress_epsilon = 0.05;         ///< m, distance remaining must shrink by this to count as progress
  /// s; a longer gap between two control steps counts only this long towards blocked_timeout: the loop did not
  /// run (the clock jumped, as when a restarted simulator continues the old one's clock), the robot was not failing
  double max_control_gap = 1.0;

  /// Throws ArgumentError when a value is non-finite or out of range.
  void validate() const;
};

enum class FollowerState
{
  Idle = 0,       ///< no path (or an empty one): not moving
  Following = 1,  ///< driving towards targetIndex()
  Arrived = 2,    ///< last point reached within goal_tolerance
  Blocked = 3     ///< no progress for blocked_timeout: stopped
};

class FollowerController
{
public:
  explicit FollowerController(const FollowerParams& params = FollowerParams());

  /// Replace the path (points in the same frame as the poses given to update()). An empty path stops
  /// and goes Idle. Non-finite points, and finite ones so far apart that the path's length overflows, are
  /// refused: returns false and goes Idle with a message.
  bool setPath(const std::vector<Pose2D>& points, double now);
  /// Drop the path and go Idle.
  void clear(const std::string& why);

  /// One control step at time `now` (s) with the robot at `robot`; returns the velocity to command.
  BodyVelocity update(const Pose2D& robot, double now);
  /// No control step at `now`: the robot's pose is unknown (stale tf), so the caller holds it still. The time from
  /// the first hold to the next update() does not count towards blocked_timeout: a robot that could not be
  /// steered has not failed to make progress.
  void hold(double now);

  FollowerState state() const
  {
    return state_;
  }
  size_t targetIndex() const
  {
    return target_;
  }
  size_t numPoints() const
  {
    return path_.size();
  }
  /// Distance left along the path from the last pose given to update(), m.
  double distanceRemaining() const
  {
    return remaining_;
  }
  const std::string& message() const
  {
    return message_;
  }
  const FollowerParams& params() const
  {
    return params_;
  }

private:
  double remainingFrom(const Pose2D& robot) const;
  BodyVelocity stopAndHold(FollowerState state, const std::string& message);

  FollowerParams params_;
  DiffDriveLimits limits_;
  std::vector<Pose2D> path_;
  std::vector<double> tail_length_;  ///< path length from point i to the end, m
  size_t target_ = 0;
  FollowerState state_ = FollowerState::Idle;
  std::string message_ = "no path";
  double remaining_ = 0.0;
  bool has_best_ = false;  ///< best_remaining_ holds a finite distance of this path
  double best_remaining_ = 0.0;
  double last_progress_time_ = 0.0;
  double last_update_time_ = -1.0;
  double held_since_ = -1.0;  ///< time of the first hold() since the last update(), or -1
  double last_step_time_ = -1.0;  ///< time of the last update() while following the current path, or -1
  BodyVelocity output_;
};

/// Angle wrapped to (-π, π].
double wrapAngle(double a);

/// The follower's safety stop looks at the nearest return within `cone` (rad) either side of the scanner's heading:
/// ranges[i] lies at angle_min + i · angle_increment. NaN beams are ignored, +inf is no return and -inf (closer than
/// the scanner's range_min) counts as 0. Returns +inf when the cone holds no return.
double nearestAhead(const std::vector<float>& ranges, double angle_min, double angle_increment, double cone);

/// A range measured with the robot at `at_scan`, seen from `now`: less the robot's travel along the scan's heading
/// since (more when it backed away). A scan is used until the next one arrives, 4.4 cm of travel later at 5 Hz and
/// 0.22 m/s, and later still when it is delivered late; carried forward by odometry it stays a bound on how close a
/// static obstacle is (docs/ros_api.md, path_follower_node).
double rangeFrom(double range, const Pose2D& at_scan, const Pose2D& now);
}  // namespace sim
}  // namespace lifelong_nav
