/// @file route.h
/// Routes on a topological map: node paths to metric poses through the corridors' `via` corners, and the parent
/// chain back to Home (docs/map_format.md).
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// Metric points of a node path in the map frame, metres: each node's pose, preceded by the `via` corners of the
/// edge that leads to it (as written when going down the tree, reversed when going up). Stops at U, which has no
/// pose. Throws ArgumentError naming both nodes when two consecutive states are not joined by an edge.
/// `legs` (optional) receives, for each pose, the index in `path` of the node that pose leads to (0 for the start).
std::vector<Point2> routePoses(const TopoMap& map, const std::vector<int>& path, std::vector<size_t>* legs = nullptr);

/// Length of a polyline, metres.
double pathLength(const std::vector<Point2>& points);

/// The names of a state path ("U" for the unknown state).
std::vector<std::string> stateNames(const TopoMap& map, const std::vector<int>& path);

/// The node path from `state` to Home, both ends included: the one route that needs no learning. On a tree map the
/// parent chain; on a graph map the shortest route by length (Dijkstra, evaluation.h).
/// Throws ArgumentError for U or an index that is not a state.
std::vector<int> pathToHome(const TopoMap& map, int state);
}  // namespace lifelong_nav
