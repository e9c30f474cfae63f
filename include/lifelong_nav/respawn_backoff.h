/// @file respawn_backoff.h
/// Backoff of a node that cannot start (docs/ros_api.md, "Backoff"): roslaunch respawns a dead node after a fixed
/// `respawn_delay`, so a node whose parameter or file is wrong would crash-loop every second forever. Instead, a node
/// that fails to start sleeps before it exits, for a delay that doubles with each failure in a row (1, 2, 4, ... s, at
/// most kMaxRespawnDelay), counted in a small state file under $ROS_HOME; a node that starts clears it.
#pragma once

#include <string>

namespace lifelong_nav
{
constexpr double kFirstRespawnDelay = 1.0;  ///< s, after the first failure
constexpr double kMaxRespawnDelay = 60.0;   ///< s, the longest delay
/// s: a failure this long after the last one starts the count again.
constexpr double kRespawnBackoffReset = 600.0;

/// Record one more failure to start in `state_file` (created with its folders; written atomically) at `now_s`
/// (seconds since the epoch) and return the delay, seconds, to sleep before exiting. An unreadable or corrupt state
/// file counts as none; one that cannot be written still yields the first delay.
double recordStartFailure(const std::string& state_file, double now_s);
/// The node started: forget its failures (removes `state_file`).
void clearStartFailures(const std::string& state_file);
/// $ROS_HOME/lifelong_nav/backoff/<node name with '/' as '_'>: the state file of a node.
std::string backoffStateFile(const std::string& node_name);
}  // namespace lifelong_nav
