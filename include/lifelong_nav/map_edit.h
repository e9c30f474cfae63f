/// @file map_edit.h
/// A map with corridors taken out (docs/lifelong.md, "Blocked corridors"): which nodes a cut leaves joined, and the
/// map text of what remains, so that a blocked corridor becomes a map change of its own that the transfer learns.
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// The id in map.edges() of the edge between the nodes named `a` and `b` (either order). Throws ArgumentError
/// naming the map and the pair when there is no such node or edge.
int edgeNamed(const TopoMap& map, const std::string& a, const std::string& b);

/// Per node (state order, U excluded): whether it is still joined to `from` by edges other than `cut` (edge ids).
std::vector<bool> reachableWithout(const TopoMap& map, const std::vector<int>& cut, int from);

/// The nodes a cut leaves without a way to Home, in state order (empty: the map stays connected).
std::vector<int> cutOffWithout(const TopoMap& map, const std::vector<int>& cut);

/// The YAML text of `map` without the edges `cut`, as a graph map (docs/map_format.md, "Graph maps"): the same name
/// and frame, the world as an absolute path, every node in the same order (so states keep their indices and a model
/// transfers node by node), and every other edge as a link with its corners. `comment` heads the text (one `#`
/// line per line). Throws ArgumentError naming the nodes cut off when the remaining map would not be connected. The
/// text loads with TopoMap::fromYaml to the same nodes and edge geometry (numbers are written to round-trip).
std::string mapYamlWithout(const TopoMap& map, const std::vector<int>& cut, const std::string& comment);
}  // namespace lifelong_nav
