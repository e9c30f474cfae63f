/// @file world_file.h
/// The simulator world file of docs/world_format.md: the spawn pose, static walls and named obstacles, all boxes
/// standing on the floor. Loading is strict: unknown or duplicate keys, missing, quoted or non-finite numbers,
/// numbers the physics cannot hold and non-positive sizes are refused with a WorldError naming the file and the
/// key. The rule for "a number the physics can hold" lives here, for the loader and the simulator's services.
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
namespace sim
{
/// A planar pose: metres and radians in the world frame (REP 103).
struct Pose2D
{
  double x = 0.0;    ///< m
  double y = 0.0;    ///< m
  double yaw = 0.0;  ///< rad, counter-clockwise from +x
};

/// An oriented box standing on the floor. Walls are written with length/thickness, obstacles with
/// size_x/size_y; both end up here with size_x along the box's own x axis.
struct BoxSpec
{
  std::string name;     ///< obstacle name (empty for walls)
  double x = 0.0;       ///< m, centre
  double y = 0.0;       ///< m, centre
  double size_x = 0.0;  ///< m, extent along the box x axis (wall: length)
  double size_y = 0.0;  ///< m, extent along the box y axis (wall: thickness)
  double yaw = 0.0;     ///< rad
};

/// A whole world file.
struct WorldSpec
{
  std::string frame_id = "map";  ///< frame of every coordinate in the file
  Pose2D robot;                  ///< spawn pose of base_footprint
  std::vector<BoxSpec> walls;
  std::vector<BoxSpec> obstacles;
  std::string source;  ///< file path (or the name given to parseWorldYaml), for messages
};

/// Largest magnitude of any coordinate (m), size (m) or angle (rad) the simulator accepts. Bullet computes in single
/// precision: a float near 1e4 still resolves 1 mm, the scale of the contact distances, while a value finite in
/// double can be infinite as a float (1e39) or lose every digit of a pose (1e300 rad) — docs/world_format.md.
constexpr double kMaxPhysicsMagnitude = 1.0e4;
/// Smallest size of a box side, m (1 mm): smaller sides round to nothing in the collision shapes.
constexpr double kMinPhysicsSize = 1.0e-3;

/// Whether the simulator can hold `v` as a coordinate, size or angle: finite and |v| <= kMaxPhysicsMagnitude.
bool physicsCanHold(double v);

/// "" when physicsCanHold(v); otherwise why not, naming `label` ("'x'") and the value.
std::string physicsProblem(double v, const std::string& label);

/// Check a pose (spawn pose, a reset_pose request) against physicsCanHold. Throws WorldError naming `context`.
void validatePose(const Pose2D& pose, const std::string& context);

/// Load and validate a world file (a regular file of at most kMaxWorldFileBytes, file_io.h). Throws WorldError
/// naming the file and the key at fault.
WorldSpec loadWorldFile(const std::string& path);

/// Parse and validate world YAML text; `source` names it in error messages.
WorldSpec parseWorldYaml(const std::string& text, const std::string& source);

/// Check an obstacle (name of text.h's rule, pose and sizes the physics can hold, sizes >= kMinPhysicsSize), as the
/// loader and World::addObstacle (the add_obstacle service) do. Throws WorldError naming `context`.
void validateObstacle(const BoxSpec& box, const std::string& context);
}  // namespace sim
}  // namespace lifelong_nav
