#include "lifelong_nav/sim/diff_drive.h"

#include <algorithm>
#include <cmath>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
namespace sim
{
namespace
{
void requirePositive(double v, const char* name)
{
  if (!std::isfinite(v) || v <= 0.0)
    throw ArgumentError(std::string("drive limit '") + name + "' must be finite and > 0, got " + std::to_string(v));
}

void requireNonNegative(double v, const char* name)
{
  if (!std::isfinite(v) || v < 0.0)
    throw ArgumentError(std::string("drive limit '") + name + "' must be finite and >= 0, got " + std::to_string(v));
}

double approach(double current, double target, double max_step)
{
  if (max_step <= 0.0)
    return target;
  return current + std::clamp(target - current, -max_step, max_step);
}
}  // namespace

void DiffDriveLimits::validate() const
{
  requirePositive(wheel_radius, "wheel_radius");
  requirePositive(wheel_separation, "wheel_separation");
  requirePositive(max_linear_speed, "max_linear_speed");
  requirePositive(max_angular_speed, "max_angular_speed");
  requireNonNegative(max_linear_acceleration, "max_linear_acceleration");
  requireNonNegative(max_angular_acceleration, "max_angular_acceleration");
}

CommandResult clampCommand(const DiffDriveLimits& limits, const BodyVelocity& command, BodyVelocity& out)
{
  if (!std::isfinite(command.linear) || !std::isfinite(command.angular))
    return CommandResult::Rejected;
  out.linear = std::clamp(command.linear, -limits.max_linear_speed, limits.max_linear_speed);
  out.angular = std::clamp(command.angular, -limits.max_angular_speed, limits.max_angular_speed);
  return (out.linear == command.linear && out.angular == command.angular) ? CommandResult::Accepted
                                                                          : CommandResult::Clamped;
}

BodyVelocity rampVelocity(const DiffDriveLimits& limits, const BodyVelocity& current, const BodyVelocity& target,
                          double dt)
{
  BodyVelocity v;
  const bool unlimited_lin = limits.max_linear_acceleration <= 0.0;
  const bool unlimited_ang = limits.max_angular_acceleration <= 0.0;
  v.linear =
      unlimited_lin ? target.linear : approach(current.linear, target.linear, limits.max_linear_acceleration * dt);
  v.angular =
      unlimited_ang ? target.angular : approach(current.angular, target.angular, limits.max_angular_acceleration * dt);
  return v;
}

WheelSpeeds toWheels(const DiffDriveLimits& limits, const BodyVelocity& body)
{
  const double half = 0.5 * limits.wheel_separation;
  return {(body.linear - body.angular * half) / limits.wheel_radius,
          (body.linear + body.angular * half) / limits.wheel_radius};
}

BodyVelocity fromWheels(const DiffDriveLimits& limits, const WheelSpeeds& wheels)
{
  const double r = limits.wheel_radius;
  return {0.5 * r * (wheels.left + wheels.right), r * (wheels.right - wheels.left) / limits.wheel_separation};
}
}  // namespace sim
}  // namespace lifelong_nav
