/// @file package_paths.h
/// Where the package's own files are, from any working directory: the source tree (devel space) or the install
/// space's share/lifelong_nav, and the entries of ROS_PACKAGE_PATH. The tools take a bare map name ("house") for the
/// package's maps/house.yaml, as transfer_manager/update_map does (docs/cli.md).
#pragma once

#include <string>
#include <vector>

namespace lifelong_nav
{
/// Folders that hold this package's maps/ and data/, most specific first.
std::vector<std::string> packageDirs();

/// A map argument as the tools take it: unchanged when it names a file or contains a '/', else the first
/// <package dir>/maps/<argument>.yaml (".yaml" optional) that exists; unchanged when none does (the loader then
/// reports it missing).
std::string resolveMapArgument(const std::string& argument);
}  // namespace lifelong_nav
