#include "lifelong_nav/sim/follower_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace sim
{
double wrapAngle(double a)
{
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0)
    a += 2.0 * M_PI;
  return a - M_PI;
}

Pose2D advancePose(const Pose2D& pose, const BodyVelocity& v, double dt)
{
  const double turn = v.angular * dt;
  Pose2D out = pose;
  if (std::fabs(turn) < 1e-9)
  {
    out.x += v.linear * dt * std::cos(pose.yaw);
    out.y += v.linear * dt * std::sin(pose.yaw);
    return out;
  }
  const double r = v.linear / v.angular;  // the arc's radius, signed
  out.x += r * (std::sin(pose.yaw + turn) - std::sin(pose.yaw));
  out.y -= r * (std::cos(pose.yaw + turn) - std::cos(pose.yaw));
  out.yaw = wrapAngle(pose.yaw + turn);
  return out;
}

namespace
{
/// The fastest turn that can still stop within `error` at angular acceleration `alpha` when the command holds for
/// `tau` before braking starts: ω τ + ω² / 2α = |error|, so ω = α (√(τ² + 2|error|/α) − τ) (√(2α|error|) at τ = 0).
double stoppingSpeed(double error, double alpha, double tau)
{
  return alpha * (std::sqrt(tau * tau + 2.0 * std::fabs(error) / alpha) - tau);
}
}  // namespace

Pose2D compose(const Pose2D& parent, const Pose2D& child)
{
  const double c = std::cos(parent.yaw), sn = std::sin(parent.yaw);
  return {parent.x + c * child.x - sn * child.y, parent.y + sn * child.x + c * child.y, wrapAngle(parent.yaw + child.yaw)};
}

Point2D toParent(const Pose2D& frame, const Point2D& p)
{
  const double c = std::cos(frame.yaw), sn = std::sin(frame.yaw);
  return {frame.x + c * p.x - sn * p.y, frame.y + sn * p.x + c * p.y};
}

Point2D toChild(const Pose2D& frame, const Point2D& p)
{
  const double c = std::cos(frame.yaw), sn = std::sin(frame.yaw);
  const double dx = p.x - frame.x, dy = p.y - frame.y;
  return {c * dx + sn * dy, -sn * dx + c * dy};
}

RangeReading readRange(float r, double range_min, double range_max)
{
  if (std::isnan(r))
    return RangeReading::NoReturn;
  if (r == -std::numeric_limits<float>::infinity())
    return RangeReading::TooClose;
  // Compared as floats, the type sensor_msgs/LaserScan carries them in: a reading of exactly range_min is a return.
  if (r == std::numeric_limits<float>::infinity() || r < static_cast<float>(range_min) ||
      r > static_cast<float>(range_max))
    return RangeReading::NoReturn;
  return RangeReading::Return;
}

std::vector<Point2D> scanPoints(const LaserScanReadings& scan, const Pose2D& scanner)
{
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) || !std::isfinite(scan.range_min) ||
      !std::isfinite(scan.range_max))
    throw ArgumentError("laser scan with a non-finite angle_min, angle_increment, range_min or range_max");
  if (!std::isfinite(scanner.x) || !std::isfinite(scanner.y) || !std::isfinite(scanner.yaw))
    throw ArgumentError("laser scan placed at a non-finite pose");
  std::vector<Point2D> points;
  points.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i)
  {
    const float r = scan.ranges[i];
    switch (readRange(r, scan.range_min, scan.range_max))
    {
      case RangeReading::NoReturn:
        break;
      case RangeReading::TooClose:
        points.push_back({scanner.x, scanner.y});
        break;
      case RangeReading::Return:
      {
        const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
        points.push_back(toParent(scanner, {r * std::cos(a), r * std::sin(a)}));
        break;
      }
    }
  }
  return points;
}

double nearestAhead(const std::vector<Point2D>& points, const Pose2D& robot, double cone)
{
  double nearest = std::numeric_limits<double>::infinity();
  for (const Point2D& p : points)
  {
    const Point2D q = toChild(robot, p);
    const double d = std::hypot(q.x, q.y);
    // A point at the robot's origin has no bearing: it is ahead whatever the heading.
    if (d < nearest && (d == 0.0 || std::fabs(std::atan2(q.y, q.x)) <= cone))
      nearest = d;
  }
  return nearest;
}

ScanGuard::ScanGuard(double timeout, double cone, double start) : timeout_(timeout), cone_(cone), start_(start)
{
  if (!std::isfinite(timeout) || timeout <= 0.0)
    throw ArgumentError("scan_timeout must be finite and > 0, got " + std::to_string(timeout));
  if (!std::isfinite(cone) || cone <= 0.0 || cone > M_PI)
    throw ArgumentError("obstacle_cone must be in (0, pi], got " + std::to_string(cone));
}

bool ScanGuard::setScan(std::vector<Point2D> points, double stamp)
{
  if (has_scan_ && stamp < stamp_)
    return false;
  points_ = std::move(points);
  stamp_ = stamp;
  has_scan_ = true;
  return true;
}

double ScanGuard::age(double now) const
{
  return std::max(0.0, now - (has_scan_ ? stamp_ : start_));
}

bool ScanGuard::fresh(double now) const
{
  return has_scan_ && age(now) <= timeout_;
}

double ScanGuard::ahead(const Pose2D& robot, double now) const
{
  if (!fresh(now))
    return std::numeric_limits<double>::quiet_NaN();
  return nearestAhead(points_, robot, cone_);
}

double SafetyLimits::leastStopDistance(const FollowerParams& p) const
{
  return footprint_radius + p.max_linear_speed * p.max_linear_speed / (2.0 * p.max_linear_acceleration) +
         p.max_linear_speed / control_rate;
}

void SafetyLimits::validate(const FollowerParams& p) const
{
  p.validate();
  auto fail = [](const std::string& what) { throw ArgumentError("follower parameter " + what); };
  if (!std::isfinite(control_rate) || control_rate <= 0.0)
    fail("'control_rate' must be finite and > 0, got " + std::to_string(control_rate));
  if (!std::isfinite(footprint_radius) || footprint_radius <= 0.0)
    fail("'footprint_radius' must be finite and > 0, got " + std::to_string(footprint_radius));
  if (!std::isfinite(obstacle_stop_distance) || obstacle_stop_distance < 0.0)
    fail("'obstacle_stop_distance' must be finite and >= 0 (0: no safety stop), got " +
         std::to_string(obstacle_stop_distance));
  if (!std::isfinite(scan_timeout) || scan_timeout <= 0.0)
    fail("'scan_timeout' must be finite and > 0, got " + std::to_string(scan_timeout));
  if (!std::isfinite(obstacle_cone) || obstacle_cone <= 0.0 || obstacle_cone > M_PI)
    fail("'obstacle_cone' must be in (0, pi], got " + std::to_string(obstacle_cone));
  if (p.heading_gain / control_rate >= 1.0)
    fail("'heading_gain' " + std::to_string(p.heading_gain) + " /s at 'control_rate' " + std::to_string(control_rate) +
         " Hz turns past the heading every step: heading_gain / control_rate must be < 1");
  const double least = leastStopDistance(p);
  if (obstacle_stop_distance > 0.0 && obstacle_stop_distance < least)
    fail("'obstacle_stop_distance' " + std::to_string(obstacle_stop_distance) + " m cannot be held: at " +
         std::to_string(p.max_linear_speed) + " m/s and " + std::to_string(p.max_linear_acceleration) +
         " m/s^2, with one control period of travel at " + std::to_string(control_rate) + " Hz, a base of radius " +
         std::to_string(footprint_radius) + " m needs at least " + std::to_string(least) +
         " m (lower max_linear_speed or raise the distance or the acceleration)");
}

void FollowerParams::validate() const
{
  const std::pair<const char*, double> positive[] = {
      {"max_linear_speed", max_linear_speed},
      {"max_angular_speed", max_angular_speed},
      {"waypoint_tolerance", waypoint_tolerance},
      {"goal_tolerance", goal_tolerance},
      {"yaw_tolerance", yaw_tolerance},
      {"heading_gain", heading_gain},
      {"linear_gain", linear_gain},
      {"rotate_in_place_angle", rotate_in_place_angle},
      {"blocked_timeout", blocked_timeout},
      {"max_linear_acceleration", max_linear_acceleration},
      {"max_angular_acceleration", max_angular_acceleration},
      {"max_control_gap", max_control_gap},
  };
  for (const auto& [name, v] : positive)
    if (!std::isfinite(v) || v <= 0.0)
      throw ArgumentError(std::string("follower parameter '") + name + "' must be finite and > 0, got " +
                          std::to_string(v));
  if (!std::isfinite(progress_epsilon) || progress_epsilon < 0.0)
    throw ArgumentError("follower parameter 'progress_epsilon' must be finite and >= 0");
  if (!std::isfinite(corner_angle) || corner_angle < 0.0)
    throw ArgumentError("follower parameter 'corner_angle' must be finite and >= 0");
}

FollowerController::FollowerController(const FollowerParams& params) : params_(params)
{
  params_.validate();
  limits_.max_linear_speed = params_.max_linear_speed;
  limits_.max_angular_speed = params_.max_angular_speed;
  limits_.max_linear_acceleration = params_.max_linear_acceleration;
  limits_.max_angular_acceleration = params_.max_angular_acceleration;
}

bool FollowerController::setPath(const std::vector<Pose2D>& points, double now, bool final_heading)
{
  for (const auto& p : points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
    {
      clear("path refused: it has a non-finite point");
      return false;
    }
  if (final_heading && !points.empty() && !std::isfinite(points.back().yaw))
  {
    clear("path refused: its final heading is not finite");
    return false;
  }
  if (points.empty())
  {
    clear("empty path: stopped");
    return true;
  }
  std::vector<double> tail(points.size(), 0.0);
  for (size_t i = points.size() - 1; i-- > 0;)
    tail[i] = tail[i + 1] + std::hypot(points[i + 1].x - points[i].x, points[i + 1].y - points[i].y);
  // Finite coordinates can still be too far apart for a double (1e308 to -1e308): such a path has no length to
  // make progress along, so it is refused rather than followed with a progress check that can never fire.
  if (!std::isfinite(tail[0]))
  {
    clear("path refused: its length is not finite (points too far apart)");
    return false;
  }
  path_ = points;
  tail_length_ = std::move(tail);
  target_ = 0;
  final_heading_ = final_heading;
  turning_ = false;
  state_ = FollowerState::Following;
  message_ = "following a path of " + std::to_string(path_.size()) + " poses";
  remaining_ = tail_length_[0];
  has_best_ = false;
  best_remaining_ = 0.0;
  last_progress_time_ = now;
  held_since_ = -1.0;
  last_step_time_ = -1.0;
  return true;
}

void FollowerController::clear(const std::string& why)
{
  path_.clear();
  tail_length_.clear();
  target_ = 0;
  remaining_ = 0.0;
  state_ = FollowerState::Idle;
  message_ = why;
  output_ = BodyVelocity();
}

double FollowerController::remainingFrom(const Pose2D& robot) const
{
  const Pose2D& t = path_[target_];
  return std::hypot(t.x - robot.x, t.y - robot.y) + tail_length_[target_];
}

BodyVelocity FollowerController::stopAndHold(FollowerState state, const std::string& message)
{
  state_ = state;
  message_ = message;
  output_ = BodyVelocity();
  return output_;
}

void FollowerController::hold(double now)
{
  output_ = BodyVelocity();
  if (held_since_ < 0.0)
    held_since_ = now;
}

double FollowerController::advanceClock(double now)
{
  const double dt = last_update_time_ < 0.0 ? 0.0 : std::max(0.0, now - last_update_time_);
  last_update_time_ = now;
  // Neither the time held without a pose nor a jump of the clock beyond max_control_gap since the last step on this
  // path is time without progress.
  double not_failing = last_step_time_ < 0.0 ? 0.0 : std::max(0.0, now - last_step_time_ - params_.max_control_gap);
  last_step_time_ = state_ == FollowerState::Following ? now : -1.0;
  if (held_since_ >= 0.0)
  {
    not_failing = std::max(not_failing, now - held_since_);
    held_since_ = -1.0;
  }
  last_progress_time_ += not_failing;
  return dt;
}

BodyVelocity FollowerController::turnToFinalHeading(const Pose2D& robot, double dist, double now, double dt,
                                                    MotionLimit limit)
{
  const double yaw_error = final_heading_ ? wrapAngle(path_.back().yaw - robot.yaw) : 0.0;
  if (std::fabs(yaw_error) <= params_.yaw_tolerance)
    return stopAndHold(FollowerState::Arrived,
                       "arrived within " + std::to_string(dist) + " m of the last pose" +
                           (final_heading_ ? " and " + fixedDecimal(std::fabs(yaw_error), 3) + " rad of its heading"
                                           : std::string()));
  // At the last position: turn on the spot to the final heading (a turn never counts as blocked progress: the
  // timeout still bounds it, as a robot that cannot turn must end).
  turning_ = true;
  message_ = "turning to the final heading";
  if (now - last_progress_time_ > params_.blocked_timeout)
    return stopAndHold(FollowerState::Blocked, "blocked: could not turn to the final heading within " +
                                                   fixedDecimal(params_.blocked_timeout, 1) + " s");
  BodyVelocity turn;
  // No faster than can still stop at the heading when this command holds until the next control step, which can come
  // late (lockstep, a busy machine; in rostests 0.05-0.12 s of sim time apart, some twice at one time): τ is the
  // longest recent interval between steps, not only this one's.
  step_interval_ = std::max(std::max(dt, 0.0), 0.9 * step_interval_);
  const double w_stop = stoppingSpeed(yaw_error, params_.max_angular_acceleration, step_interval_);
  turn.angular = std::copysign(
      std::min({ params_.heading_gain * std::fabs(yaw_error), w_stop, params_.max_angular_speed }), yaw_error);
  output_ = dt > 0.0 ? rampVelocity(limits_, output_, turn, dt) : turn;
  output_.linear = 0.0;
  BodyVelocity clamped;
  clampCommand(limits_, output_, clamped);
  output_ = clamped;
  if (limit == MotionLimit::Stop)
    output_ = BodyVelocity();
  return output_;
}

bool FollowerController::blockedWithoutProgress(double now)
{
  // Progress is a finite remaining distance that shrank by progress_epsilon. A remaining distance that is not
  // finite (a robot pose far out of the path's range) never counts as progress, so the blocked timeout still fires.
  const bool finite = std::isfinite(remaining_);
  if (finite && (!has_best_ || remaining_ < best_remaining_ - params_.progress_epsilon))
  {
    has_best_ = true;
    best_remaining_ = remaining_;
    last_progress_time_ = now;
    return false;
  }
  return now - last_progress_time_ > params_.blocked_timeout;
}

BodyVelocity FollowerController::towardsTarget(const Pose2D& robot, double dx, double dy, double dist) const
{
  const size_t last = path_.size() - 1;
  const Pose2D& t = path_[target_];
  const double error = wrapAngle(std::atan2(dy, dx) - robot.yaw);
  BodyVelocity target;
  // Turn towards the error but never faster than can be stopped within it at the angular acceleration.
  const double w_stop = stoppingSpeed(error, params_.max_angular_acceleration, 0.0);
  target.angular =
      std::copysign(std::min({params_.heading_gain * std::fabs(error), w_stop, params_.max_angular_speed}), error);
  if (std::fabs(error) < params_.rotate_in_place_angle)
  {
    double v = params_.max_linear_speed * std::cos(error);
    // Slow for the last point and for sharp corners, so the turn happens near the point, not past it.
    bool slow = target_ == last;
    if (!slow)
    {
      const Pose2D& n = path_[target_ + 1];
      const double turn = wrapAngle(std::atan2(n.y - t.y, n.x - t.x) - std::atan2(dy, dx));
      slow = std::fabs(turn) > params_.corner_angle;
    }
    if (slow)
    {
      const double left = target_ == last ? dist : std::max(0.0, dist - 0.5 * params_.waypoint_tolerance);
      v = std::min(
          {v, params_.linear_gain * dist + 0.02, std::sqrt(2.0 * params_.max_linear_acceleration * 0.5 * left) + 0.01});
    }
    target.linear = std::max(0.0, v);
  }
  return target;
}

BodyVelocity FollowerController::rampAndLimit(const BodyVelocity& target, double dt, MotionLimit limit)
{
  output_ = dt > 0.0 ? rampVelocity(limits_, output_, target, dt) : target;
  BodyVelocity clamped;
  clampCommand(limits_, output_, clamped);
  output_ = clamped;
  // The safety stop acts at once, not through the ramp; the ramp then continues from what was commanded.
  if (limit == MotionLimit::Stop)
    output_ = BodyVelocity();
  else if (limit == MotionLimit::NoForward)
    output_.linear = std::min(output_.linear, 0.0);
  return output_;
}

BodyVelocity FollowerController::update(const Pose2D& robot, double now, MotionLimit limit)
{
  const double dt = advanceClock(now);
  if (state_ != FollowerState::Following)
  {
    output_ = BodyVelocity();
    return output_;
  }
  if (!std::isfinite(robot.x) || !std::isfinite(robot.y) || !std::isfinite(robot.yaw))
    return stopAndHold(FollowerState::Following, "robot pose is not finite: holding");

  const size_t last = path_.size() - 1;
  // Pass every intermediate point already within tolerance (the first is usually where the robot stands).
  while (target_ < last &&
         std::hypot(path_[target_].x - robot.x, path_[target_].y - robot.y) < params_.waypoint_tolerance)
    ++target_;

  const Pose2D& t = path_[target_];
  const double dx = t.x - robot.x, dy = t.y - robot.y;
  const double dist = std::hypot(dx, dy);
  remaining_ = remainingFrom(robot);

  if (target_ == last && (dist < params_.goal_tolerance || turning_))
    return turnToFinalHeading(robot, dist, now, dt, limit);
  if (blockedWithoutProgress(now))
    return stopAndHold(FollowerState::Blocked, "blocked: no progress for " + fixedDecimal(params_.blocked_timeout, 1) +
                                                   " s, " + fixedDecimal(remaining_, 2) + " m from the goal");
  return rampAndLimit(towardsTarget(robot, dx, dy, dist), dt, limit);
}
}  // namespace sim
}  // namespace lifelong_nav
