/// @file ros_params.h
/// Strict reading of a node's private parameters: a parameter that is absent keeps its documented default
/// (config/*.yaml); one that is present with a value of the wrong type, or out of range, is an error that names it —
/// never silently replaced by the default.
#pragma once

#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "lifelong_nav/respawn_backoff.h"

namespace lifelong_nav
{
/// What a parameter's value is, for a message: "the string '1e9'" (YAML 1.1 reads 1e9, nan without a dot or a
/// leading dot as strings).
inline std::string describeParam(const ros::NodeHandle& pnh, const std::string& name)
{
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v))
    return "a value";
  switch (v.getType())
  {
    case XmlRpc::XmlRpcValue::TypeString:
    {
      std::string text = static_cast<std::string>(v);
      for (char& c : text)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
          c = '?';
      return "the string '" + text.substr(0, 60) + "'";
    }
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "the integer " + std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: return "the number " + std::to_string(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a mapping";
    default: return "a value of another type";
  }
}

/// false (and a ROS_FATAL naming `node`, the parameter, its value and how to fix it) when ~name is set to a value
/// that is not a T.
template <typename T>
bool readParam(const ros::NodeHandle& pnh, const std::string& name, T& value, const char* node)
{
  if (!pnh.hasParam(name))
    return true;
  T v;
  if (!pnh.getParam(name, v))
  {
    ROS_FATAL("%s: parameter ~%s has a value of the wrong type (%s); set it as config/%s.yaml shows its default "
              "(a number as YAML reads one: 20.0 or 1.0e+4, never 1e4 or nan)",
              node, name.c_str(), describeParam(pnh, name).c_str(), node);
    return false;
  }
  value = v;
  return true;
}

/// readParam() for a number that must be finite and at least `min` (strictly above it unless `min_ok`).
inline bool readNumber(const ros::NodeHandle& pnh, const std::string& name, double& value, const char* node,
                       double min, bool min_ok, double max = 1e9)
{
  if (!readParam(pnh, name, value, node))
    return false;
  if (!std::isfinite(value) || value < min || (!min_ok && value == min) || value > max)
  {
    ROS_FATAL("%s: parameter ~%s must be finite, %s %g and at most %g, got %g; set it in that range "
              "(config/%s.yaml has its default)",
              node, name.c_str(), min_ok ? ">=" : ">", min, max, value, node);
    return false;
  }
  return true;
}

/// The exit of a node whose init() failed (its ROS_FATAL said why and how to fix it). With ~respawn_backoff true (the
/// launch files set it on respawned nodes) it first waits recordStartFailure()'s delay, so a respawned node that
/// cannot start retries after 1, 2, 4, ... 60 s instead of every second (docs/ros_api.md, "Backoff"). Returns 1.
inline int exitAfterFailedStart(const ros::NodeHandle& pnh, const char* node)
{
  bool backoff = false;
  pnh.getParam("respawn_backoff", backoff);
  if (!backoff)
    return 1;
  const std::string state = backoffStateFile(ros::this_node::getName());
  const double delay = recordStartFailure(state, ros::WallTime::now().toSec());
  ROS_FATAL("%s: could not start; waiting %.0f s before exiting (respawn backoff, %s)", node, delay, state.c_str());
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(delay);
  while (ros::ok() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 1;
}

/// A node that started forgets its failures to start.
inline void startedAfterBackoff()
{
  clearStartFailures(backoffStateFile(ros::this_node::getName()));
}
}  // namespace lifelong_nav
