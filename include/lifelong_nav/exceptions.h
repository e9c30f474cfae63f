/// @file exceptions.h
/// Typed exceptions of the ROS-free core. Messages always name the file, node, key or value at fault.
#pragma once

#include <stdexcept>
#include <string>

namespace lifelong_nav
{
/// Base of every error the core throws.
class LifelongNavError : public std::runtime_error
{
public:
  explicit LifelongNavError(const std::string& what) : std::runtime_error(what)
  {
  }
};

/// A topological map file that is missing, not YAML or violates the map contract (docs/map_format.md).
class MapError : public LifelongNavError
{
public:
  using LifelongNavError::LifelongNavError;
};

/// A simulator world file that is missing or malformed (docs/world_format.md).
class WorldError : public LifelongNavError
{
public:
  using LifelongNavError::LifelongNavError;
};

/// A model file that is missing, truncated, corrupted or trained for another map.
class ModelError : public LifelongNavError
{
public:
  using LifelongNavError::LifelongNavError;
};

/// A bad argument to a core function or a command-line tool.
class ArgumentError : public LifelongNavError
{
public:
  using LifelongNavError::LifelongNavError;
};
}  // namespace lifelong_nav
