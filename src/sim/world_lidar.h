// The simulated lidar of World (world.cpp): beams cast through the Bullet world's broadphase, with the collision
// groups that keep them off the robot's own body. Private to the simulator library (src/sim).
#pragma once

#include <btBulletCollisionCommon.h>

#include <vector>

#include "lifelong_nav/rng.h"
#include "lifelong_nav/sim/world.h"

namespace lifelong_nav
{
namespace sim
{
// Collision groups: static geometry, the robot, and lidar rays. Rays see only static geometry, so the
// lidar (which sits inside the robot's cylinder) never hits its own body.
constexpr int kStaticGroup = 1;
constexpr int kRobotGroup = 2;
constexpr int kRayGroup = 4;

/// One scan of `lidar` mounted on a robot at `robot` (the world frame) into `ranges`, as World::scan gives it: the
/// beams through `broadphase` (`stack`: the tree walk's scratch space), the readings' noise from `noise`.
void castLidar(const LidarConfig& lidar, const Pose2D& robot, btDbvtBroadphase& broadphase,
               btAlignedObjectArray<const btDbvtNode*>& stack, Rng& noise, std::vector<float>& ranges);
}  // namespace sim
}  // namespace lifelong_nav
