/// @file world.h
/// A ROS-free Bullet world: static walls and named obstacles from a world file, a TurtleBot3 Burger
/// rigid body driven as a differential drive, a planar ray-cast lidar and robot–world contact counting.
/// step(dt) is deterministic: the same world, seed and command sequence give the same trajectory.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/sim/diff_drive.h"
#include "lifelong_nav/sim/world_file.h"

namespace lifelong_nav
{
namespace sim
{
/// The robot body and drive; defaults are the TurtleBot3 Burger's.
struct RobotConfig
{
  DiffDriveLimits drive;
  double radius = 0.105;  ///< m, footprint (collision cylinder) radius
  double height = 0.192;  ///< m, collision cylinder height
  double mass = 1.0;      ///< kg
  /// Relative standard deviation of the executed wheel speeds (slip), 0 = ideal wheels. Drawn from the seed.
  double wheel_noise = 0.0;
};

/// A planar 360° lidar mounted on the robot; defaults are the TurtleBot3 Burger's LDS-01.
struct LidarConfig
{
  int beams = 360;            ///< beams over a full turn, beam 0 along base_scan +x, counter-clockwise
  double range_min = 0.12;    ///< m
  double range_max = 3.5;     ///< m
  double x = -0.032;          ///< m, base_scan in base_footprint
  double y = 0.0;             ///< m
  double z = 0.182;           ///< m
  double noise_stddev = 0.0;  ///< m, Gaussian range noise drawn from the seed
};

/// Contact hysteresis: a contact begins when the gap closes to `begin_distance` and ends only once it
/// opens past `end_distance`, so a robot grinding along a wall counts one contact, not hundreds.
struct ContactConfig
{
  double begin_distance = 0.001;  ///< m
  double end_distance = 0.01;     ///< m
};

/// Everything World needs besides the world file.
struct WorldConfig
{
  RobotConfig robot;
  LidarConfig lidar;
  ContactConfig contact;
  double wall_height = 0.5;  ///< m, height of every wall and obstacle box
  uint64_t seed = 0;         ///< seeds wheel and lidar noise
};

/// Measured state of the robot.
struct RobotState
{
  Pose2D pose;            ///< base_footprint in the world frame
  BodyVelocity velocity;  ///< in base_footprint
};

class World
{
public:
  /// Build the Bullet world. Throws WorldError if the spawn pose overlaps a wall or an obstacle, and
  /// ArgumentError for bad configuration values.
  explicit World(const WorldSpec& spec, const WorldConfig& config = WorldConfig());
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Set the commanded body velocity, held until the next call. Out-of-range values are clamped to the
  /// drive limits; NaN or infinite values are rejected and leave the previous command in place.
  CommandResult setCommand(double linear, double angular);
  /// Current (clamped) command.
  BodyVelocity command() const;
  /// Stop commanding: same as setCommand(0, 0); the base still decelerates within its limits.
  void stop();

  /// Advance the simulation by dt seconds (> 0, finite; throws ArgumentError otherwise).
  void step(double dt);
  /// Simulated time since construction, s.
  double time() const;
  /// Simulated time since construction, ns (exact sum of the rounded step lengths, for clocks).
  int64_t timeNanoseconds() const;
  /// Number of steps taken.
  uint64_t steps() const;

  /// Pose and velocity of base_footprint.
  RobotState robot() const;
  /// Velocity the drive currently executes (command after the acceleration limits).
  BodyVelocity driveVelocity() const;

  /// Cast the lidar beams from the current pose into `ranges` (resized to beams), metres. A beam
  /// with no hit within range_max reads +inf; a hit closer than range_min reads -inf (REP 117).
  void scan(std::vector<float>& ranges);

  /// Cumulative number of robot–world contacts begun.
  uint32_t contactCount() const;
  /// Whether the robot currently touches anything.
  bool inContact() const;

  /// Add an obstacle, or replace the one of that name. Returns true if it replaced one. Throws
  /// WorldError when the box is invalid or would overlap the robot (nothing changes then).
  bool addObstacle(const BoxSpec& box);
  /// Remove a named obstacle; false when there is none of that name.
  bool removeObstacle(const std::string& name);
  /// Names of the obstacles present, sorted.
  std::vector<std::string> obstacleNames() const;
  /// The obstacles present, sorted by name.
  std::vector<BoxSpec> obstacles() const;

  /// Teleport the robot and zero its velocity and command. Throws WorldError if the pose is not
  /// finite or overlaps a wall or an obstacle (the robot stays where it was).
  void resetRobot(const Pose2D& pose);

  const WorldSpec& spec() const;
  const WorldConfig& config() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace sim
}  // namespace lifelong_nav
