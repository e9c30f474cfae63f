/// @file topo_map.h
/// The topological map of docs/map_format.md: a ternary tree of named places rooted at Home, plus the virtual
/// unknown state U appended as the last state. Loading validates the whole contract and throws MapError.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
enum class NodeKind
{
  Home,
  Waypoint,
  Destination
};

/// Branch of a child under its parent; the values double as the action indices left/right/forward.
enum class Branch
{
  Left = 0,
  Right = 1,
  Forward = 2
};

const char* toString(NodeKind kind);
const char* toString(Branch branch);

/// A 2-D point in the map frame, metres.
struct Point2
{
  double x = 0.0;
  double y = 0.0;
};

struct TopoNode
{
  std::string name;
  NodeKind kind = NodeKind::Waypoint;
  double x = 0.0;                             ///< m, in frame_id
  double y = 0.0;                             ///< m, in frame_id
  int parent = -1;                            ///< state index of the parent, -1 for Home
  Branch branch = Branch::Forward;            ///< branch under the parent (meaningless for Home)
  std::array<int, 3> children{{-1, -1, -1}};  ///< child state per Branch, -1 if none
  std::vector<Point2> via;                    ///< corridor corners from the parent to this node
  int depth = 0;                              ///< edges from Home
};

/// Most nodes a map may have (docs/map_format.md): keeps every per-map table (tree distances, |S|^2) bounded.
constexpr size_t kMaxMapNodes = 10000;
/// The largest |x| or |y| of a node or via point, metres (docs/map_format.md); beyond it a map is refused.
constexpr double kMaxCoordinate = 1e6;
/// Frames of the robot's body, which a map's frame_id may not be (docs/map_format.md).
constexpr const char* kRobotFrames[] = { "base_footprint", "base_link", "base_scan" };

class TopoMapBuilder;

class TopoMap
{
public:
  /// Load and validate a map file (a regular file of at most kMaxMapFileBytes, file_io.h). Throws MapError naming
  /// the file and the node or key at fault.
  static TopoMap load(const std::string& path);
  /// Parse and validate YAML text; `source` names it in error messages.
  static TopoMap fromYaml(const std::string& text, const std::string& source);

  const std::string& name() const
  {
    return name_;
  }
  const std::string& frameId() const
  {
    return frame_id_;
  }
  /// Absolute path of the world file, or empty when the map names none.
  const std::string& worldPath() const
  {
    return world_path_;
  }
  /// Where the map came from (file path or the `source` given to fromYaml).
  const std::string& source() const
  {
    return source_;
  }

  /// Number of real nodes (Home included, U excluded).
  int numNodes() const
  {
    return static_cast<int>(nodes_.size());
  }
  /// |S|: nodes + U.
  int numStates() const
  {
    return numNodes() + 1;
  }
  /// |G|: number of destinations.
  int numGoals() const
  {
    return static_cast<int>(goals_.size());
  }
  /// State index of U (always the last state).
  int unknownState() const
  {
    return numNodes();
  }
  /// State index of Home.
  int home() const
  {
    return home_;
  }
  /// Node of a real state (0 <= s < numNodes()).
  const TopoNode& node(int s) const
  {
    return nodes_.at(static_cast<size_t>(s));
  }
  const std::vector<TopoNode>& nodes() const
  {
    return nodes_;
  }
  /// State indices of the destinations, in file order; goal index g ↔ state goals()[g].
  const std::vector<int>& goals() const
  {
    return goals_;
  }
  /// Goal index of a state, or -1 when it is not a destination.
  int goalIndex(int s) const;
  /// State index of a name ("U" gives unknownState()), or -1 when there is no such node.
  int find(const std::string& name) const;
  /// Name of a state ("U" for unknownState()).
  std::string stateName(int s) const;
  /// Number of waypoint nodes.
  int numWaypoints() const;
  /// Largest depth of any node (edges from Home).
  int depth() const;
  /// Child of s on a branch, or -1. U has no children.
  int child(int s, Branch b) const;
  /// Parent of s, or -1 for Home and U.
  int parent(int s) const;

  /// Hex digest of what a trained model depends on: node names, kinds, tree structure, goal order.
  /// Poses do not enter it, so moving a node does not invalidate a model.
  std::string fingerprint() const;

private:
  friend class TopoMapBuilder;

  std::string name_;
  std::string frame_id_ = "map";
  std::string world_path_;
  std::string source_;
  std::vector<TopoNode> nodes_;
  std::vector<int> goals_;
  std::vector<int> goal_index_;
  int home_ = -1;
};
}  // namespace lifelong_nav
