/// @file world_file.h
/// The simulator world file of docs/world_format.md: the spawn pose, static walls and named obstacles, all boxes
/// standing on the floor. Loading is strict: unknown keys, missing or non-finite numbers and
/// non-positive sizes are refused with a WorldError naming the file and the key.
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

/// Load and validate a world file. Throws WorldError naming the file and the key at fault.
WorldSpec loadWorldFile(const std::string& path);

/// Parse and validate world YAML text; `source` names it in error messages.
WorldSpec parseWorldYaml(const std::string& text, const std::string& source);

/// Check an obstacle (name [A-Za-z0-9_]+, finite pose, positive sizes). Throws WorldError naming `context`.
void validateObstacle(const BoxSpec& box, const std::string& context);
}  // namespace sim
}  // namespace lifelong_nav
