/// @file topo_map_queries.cpp
/// What a loaded TopoMap answers (topo_map.h): names of kinds and branches, lookups by name and state, the tree's
/// parent and children, a node's action slots, and the fingerprint models are checked against (docs/map_format.md).
/// Reading and checking a map file is topo_map.cpp's.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
const char* toString(NodeKind kind)
{
  switch (kind)
  {
    case NodeKind::Home:
      return "home";
    case NodeKind::Waypoint:
      return "waypoint";
    case NodeKind::Destination:
      return "destination";
  }
  return "?";
}

const char* toString(Branch branch)
{
  switch (branch)
  {
    case Branch::Left:
      return "left";
    case Branch::Right:
      return "right";
    case Branch::Forward:
      return "forward";
  }
  return "?";
}

int TopoMap::goalIndex(int s) const
{
  if (s < 0 || s >= numStates())
    return -1;
  return goal_index_[static_cast<size_t>(s)];
}

int TopoMap::find(const std::string& name) const
{
  if (name == "U")
    return unknownState();
  for (int i = 0; i < numNodes(); ++i)
    if (nodes_[i].name == name)
      return i;
  return -1;
}

std::string TopoMap::stateName(int s) const
{
  if (s == unknownState())
    return "U";
  return node(s).name;
}

int TopoMap::numWaypoints() const
{
  int count = 0;
  for (const TopoNode& node : nodes_)
    count += node.kind == NodeKind::Waypoint;
  return count;
}

int TopoMap::depth() const
{
  int d = 0;
  for (const TopoNode& node : nodes_)
    d = std::max(d, node.depth);
  return d;
}

int TopoMap::child(int s, Branch b) const
{
  if (s < 0 || s >= numNodes())
    return -1;
  return nodes_[static_cast<size_t>(s)].children[static_cast<size_t>(b)];
}

int TopoMap::parent(int s) const
{
  if (s < 0 || s >= numNodes())
    return -1;
  return nodes_[static_cast<size_t>(s)].parent;
}

const std::vector<int>& TopoMap::slots(int s) const
{
  static const std::vector<int> kNone;
  if (s < 0 || s >= numNodes())
    return kNone;
  return slots_[static_cast<size_t>(s)];
}

int TopoMap::edgeBetween(int s, int t) const
{
  for (int id : slots(s))
    if (id >= 0 && edges_[static_cast<size_t>(id)].other(s) == t)
      return id;
  return -1;
}

std::string TopoMap::fingerprint() const
{
  // FNV-1a over the structure a model depends on, in state order. A graph map's actions are its slots, so their
  // order (which follows the poses) enters it; a tree map's digest is the one it always had.
  std::ostringstream desc;
  if (graph_)
  {
    desc << "graph;";
    for (size_t s = 0; s < nodes_.size(); ++s)
    {
      desc << nodes_[s].name << '|' << toString(nodes_[s].kind);
      for (int id : slots_[s])
        desc << '|' << nodes_[static_cast<size_t>(edges_[static_cast<size_t>(id)].other(static_cast<int>(s)))].name;
      desc << ';';
    }
  }
  else
    for (const TopoNode& node : nodes_)
      desc << node.name << '|' << toString(node.kind) << '|' << (node.parent >= 0 ? nodes_[node.parent].name : "")
           << '|' << (node.parent >= 0 ? toString(node.branch) : "") << ';';
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : desc.str())
  {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}
}  // namespace lifelong_nav
