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
  {}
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

/// A file that cannot be read or written as asked: missing, a folder, a device or FIFO, too large, the same file as
/// an input, a write error (docs/cli.md). The message names the file (and the option that gave it, if any).
class FileError : public LifelongNavError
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
