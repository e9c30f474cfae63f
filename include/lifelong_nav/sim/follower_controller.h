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
  double yaw_tolerance = 0.1;             ///< rad, a final heading (setPath's final_heading) counts as reached within this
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

/// What the safety checks around the control law allow this step.
enum class MotionLimit
{
  None,       ///< drive as the path asks
  NoForward,  ///< an obstacle within the stop distance ahead: turning (and backing) only
  Stop        ///< no fresh scan or no way to use it: no motion at all
};

class FollowerController
{
public:
  explicit FollowerController(const FollowerParams& params = FollowerParams());

  /// Replace the path (points in the same frame as the poses given to update()). An empty path stops
  /// and goes Idle. Non-finite points, and finite ones so far apart that the path's length overflows, are
  /// refused: returns false and goes Idle with a message. With `final_heading`, the path ends with a turn on the spot
  /// to the last point's yaw once its position is reached: Arrived only within yaw_tolerance of it.
  bool setPath(const std::vector<Pose2D>& points, double now, bool final_heading = false);
  /// Drop the path and go Idle.
  void clear(const std::string& why);

  /// One control step at time `now` (s) with the robot at `robot`; returns the velocity to command, restricted by
  /// `limit` (the restricted command is what the acceleration ramp continues from, so motion resumes smoothly). Time
  /// spent restricted counts towards blocked_timeout: a robot held by an obstacle or a silent lidar makes no progress.
  BodyVelocity update(const Pose2D& robot, double now, MotionLimit limit = MotionLimit::None);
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
  // The steps of update():
  /// Seconds since the last update() (0 for the first); moves the progress clock past time that was not failing.
  double advanceClock(double now);
  /// At the last position (reached within goal_tolerance, or turning already; `dist` m off it): Arrived, or a turn on
  /// the spot to the final heading.
  BodyVelocity turnToFinalHeading(const Pose2D& robot, double dist, double now, double dt, MotionLimit limit);
  /// Notes progress along the path; true once there was none for blocked_timeout.
  bool blockedWithoutProgress(double now);
  /// The velocity that heads for the target point, (dx, dy) and `dist` m from `robot`, before ramp and limits.
  BodyVelocity towardsTarget(const Pose2D& robot, double dx, double dy, double dist) const;
  /// `target` through the acceleration ramp (over `dt` s) and the velocity limits, then restricted by `limit`.
  BodyVelocity rampAndLimit(const BodyVelocity& target, double dt, MotionLimit limit);

  FollowerParams params_;
  DiffDriveLimits limits_;
  std::vector<Pose2D> path_;
  std::vector<double> tail_length_;  ///< path length from point i to the end, m
  size_t target_ = 0;
  bool final_heading_ = false;  ///< turn to path_.back().yaw at the end
  bool turning_ = false;        ///< the last position is reached: turning to the final heading
  double step_interval_ = 0.0;  ///< the longest recent interval between control steps (decays by 0.9 a step)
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

/// Where a base at `pose` is `dt` seconds later while it drives `v` (an arc; a straight line when it does not turn).
/// path_follower_node moves a robot pose that tf gives late by the command the base has been driving since
/// (docs/sim.md, "Path follower"): a stale pose seen at speed would otherwise stop a turn too late.
Pose2D advancePose(const Pose2D& pose, const BodyVelocity& v, double dt);

// ---- The safety stop's reading of the lidar (path_follower_node; rules in docs/ros_api.md) ------------------------

/// A point in the plane, m.
struct Point2D
{
  double x = 0.0;
  double y = 0.0;
};

/// `child` given in `parent`'s frame, expressed in the frame `parent` is given in (2-D pose composition).
Pose2D compose(const Pose2D& parent, const Pose2D& child);
/// A point given in `frame`, expressed in the frame `frame` is given in.
Point2D toParent(const Pose2D& frame, const Point2D& p);
/// A point given in the frame `frame` is given in, expressed in `frame`.
Point2D toChild(const Pose2D& frame, const Point2D& p);

/// What one range of a scan says, read as drivers publish it (REP 117).
enum class RangeReading
{
  Return,   ///< finite and within [range_min, range_max]: something is there
  NoReturn, ///< NaN, +inf, or finite outside [range_min, range_max] (the LDS-01 driver publishes 0.0 for a beam
            ///< without a return): nothing is known, it is not an obstacle
  TooClose  ///< -inf: something closer than range_min, taken as an obstacle at the scanner
};
RangeReading readRange(float r, double range_min, double range_max);

/// The fields of a sensor_msgs/LaserScan the safety stop reads.
struct LaserScanReadings
{
  std::vector<float> ranges;   ///< m, beam i at angle_min + i · angle_increment in the scanner's frame
  double angle_min = 0.0;      ///< rad
  double angle_increment = 0.0;///< rad
  double range_min = 0.0;      ///< m
  double range_max = 0.0;      ///< m
};

/// The obstacles a scan saw, as points in the frame `scanner` is given in (`scanner`: the scanner's pose there, from
/// tf; with the base frame's pose at the scan's stamp composed in, the odom frame). No-return beams give no point; a
/// too-close beam gives the scanner's own position. Throws ArgumentError for a non-finite angle_min/angle_increment or
/// range limits.
std::vector<Point2D> scanPoints(const LaserScanReadings& scan, const Pose2D& scanner);

/// The distance from `robot`'s origin to the nearest point within `cone` (rad) either side of its heading; points and
/// robot in the same frame. +inf when the cone holds none.
double nearestAhead(const std::vector<Point2D>& points, const Pose2D& robot, double cone);

/// The latest scan, kept in the odom frame so that the robot's travel since carries it forward (a static obstacle
/// stays where it was however late the next scan is) and a localisation jump of map → odom does not move it. A scan is
/// used only while its stamp is at most `timeout` old; after that, and before the first, the robot must stop.
class ScanGuard
{
public:
  /// `start`: the time from which the first scan is awaited. Throws ArgumentError unless timeout > 0 and the cone is
  /// in (0, π].
  ScanGuard(double timeout, double cone, double start);

  /// A scan stamped `stamp` whose obstacles are `points` (odom frame). One older than the scan held is ignored
  /// (returns false): scans can arrive out of order, the newest is the truth.
  bool setScan(std::vector<Point2D> points, double stamp);

  /// Seconds since the newest scan's stamp (since `start` before the first); never negative.
  double age(double now) const;
  /// True while a scan at most `timeout` old is held.
  bool fresh(double now) const;
  /// The nearest obstacle of the held scan within the cone of `robot` (odom frame), m; NaN when the scan is not fresh
  /// (a stale scan is never used), +inf when the cone is clear.
  double ahead(const Pose2D& robot, double now) const;
  bool hasScan() const
  {
    return has_scan_;
  }
  double timeout() const
  {
    return timeout_;
  }

private:
  double timeout_, cone_, start_;
  bool has_scan_ = false;
  double stamp_ = 0.0;
  std::vector<Point2D> points_;
};

/// The limits the follower must keep on a real base (config/path_follower.yaml), checked together: a value the
/// follower cannot hold is refused rather than driven with.
struct SafetyLimits
{
  double control_rate = 20.0;            ///< Hz of the control loop
  double footprint_radius = 0.105;       ///< m, the base's circumscribed radius (TurtleBot3 Burger)
  double obstacle_stop_distance = 0.24;  ///< m from the base's origin; 0 = no safety stop
  double obstacle_cone = 0.6;            ///< rad, half-angle around the heading
  double scan_timeout = 0.5;             ///< s

  /// The braking distance at full speed plus one control period's travel, beyond the footprint: the least
  /// obstacle_stop_distance that stops the base before its footprint reaches what the scan saw, m.
  double leastStopDistance(const FollowerParams& p) const;
  /// Throws ArgumentError naming the value (and what it must be) when one is out of range or the combination cannot
  /// be held: a stop distance shorter than leastStopDistance(), a heading gain the control rate cannot follow without
  /// overshooting every step (heading_gain / control_rate >= 1).
  void validate(const FollowerParams& p) const;
};
}  // namespace sim
}  // namespace lifelong_nav
