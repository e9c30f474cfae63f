/// @file diff_drive.h
/// The TurtleBot3 Burger drive train: command limits, acceleration limits and wheel kinematics of a
/// differential drive. Plain data plus arithmetic, shared by the simulator world and the path follower.
#pragma once

namespace lifelong_nav
{
namespace sim
{
/// Limits and geometry of a differential-drive base; defaults are the TurtleBot3 Burger's.
struct DiffDriveLimits
{
  double wheel_radius = 0.033;            ///< m
  double wheel_separation = 0.160;        ///< m, between the wheel contact points
  double max_linear_speed = 0.22;         ///< m/s, |v| bound
  double max_angular_speed = 2.84;        ///< rad/s, |ω| bound
  double max_linear_acceleration = 2.5;   ///< m/s², 0 = unlimited
  double max_angular_acceleration = 3.2;  ///< rad/s², 0 = unlimited

  /// Throws ArgumentError when a value is non-finite or non-positive (accelerations may be 0).
  void validate() const;
};

/// Body velocity of the base: forward speed and yaw rate.
struct BodyVelocity
{
  double linear = 0.0;   ///< m/s along base_footprint +x
  double angular = 0.0;  ///< rad/s about +z
};

/// Wheel angular speeds.
struct WheelSpeeds
{
  double left = 0.0;   ///< rad/s
  double right = 0.0;  ///< rad/s
};

/// How a command was taken.
enum class CommandResult
{
  Accepted,  ///< within limits, used as given
  Clamped,   ///< finite but out of range, clamped to the limits
  Rejected   ///< NaN or infinite, dropped (the previous command stays)
};

/// Clamp a command to the speed limits. A non-finite command leaves `out` untouched and is Rejected.
CommandResult clampCommand(const DiffDriveLimits& limits, const BodyVelocity& command, BodyVelocity& out);

/// Move `current` towards `target` by at most the acceleration limits over `dt` seconds.
BodyVelocity rampVelocity(const DiffDriveLimits& limits, const BodyVelocity& current, const BodyVelocity& target,
                          double dt);

/// Wheel speeds that produce a body velocity.
WheelSpeeds toWheels(const DiffDriveLimits& limits, const BodyVelocity& body);

/// Body velocity produced by wheel speeds.
BodyVelocity fromWheels(const DiffDriveLimits& limits, const WheelSpeeds& wheels);
}  // namespace sim
}  // namespace lifelong_nav
