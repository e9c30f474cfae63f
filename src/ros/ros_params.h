/// @file ros_params.h
/// Strict reading of a node's private parameters: a parameter that is absent keeps its documented default
/// (config/*.yaml); one that is present with a value of the wrong type, or out of range, is an error that names it —
/// never silently replaced by the default.
#pragma once

#include <ros/ros.h>

#include <cmath>
#include <string>

namespace lifelong_nav
{
/// false (and a ROS_FATAL naming `node` and the parameter) when ~name is set to a value that is not a T.
template <typename T>
bool readParam(const ros::NodeHandle& pnh, const std::string& name, T& value, const char* node)
{
  if (!pnh.hasParam(name))
    return true;
  T v;
  if (!pnh.getParam(name, v))
  {
    ROS_FATAL("%s: parameter ~%s has a value of the wrong type (see config/%s.yaml)", node, name.c_str(), node);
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
    ROS_FATAL("%s: parameter ~%s must be finite, %s %g and at most %g, got %g", node, name.c_str(), min_ok ? ">=" : ">",
              min, max, value);
    return false;
  }
  return true;
}
}  // namespace lifelong_nav
