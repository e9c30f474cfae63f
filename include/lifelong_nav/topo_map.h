/// @file topo_map.h
/// The topological map of docs/map_format.md: named places rooted at Home joined by corridors, plus the virtual
/// unknown state U appended as the last state. A tree map (the paper's form) gives every node but Home a parent on a
/// branch; a graph map (a `links:` list) may have loops. Loading validates the whole contract and throws MapError.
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
  int depth = 0;                              ///< edges from Home (fewest, on a graph map)
};

/// An undirected corridor between two nodes: a tree edge (parent `a`, child `b`) or a link of a graph map.
struct TopoEdge
{
  int a = -1;               ///< state index of one end (the parent, or the link's `from`)
  int b = -1;               ///< state index of the other end
  std::vector<Point2> via;  ///< corners from a to b
  double length = 0.0;      ///< m, the polyline a → via → b

  /// The end that is not `s`.
  int other(int s) const
  {
    return s == a ? b : a;
  }
};

/// Most nodes a map may have (docs/map_format.md): keeps every per-map table (shortest routes, |S|^2) bounded.
constexpr size_t kMaxMapNodes = 10000;
/// Most edges at one node of a graph map (docs/map_format.md): a graph map's actions are a node's edge slots, so this
/// bounds the network's outputs.
constexpr int kMaxDegree = 8;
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
  /// Parent of s, or -1 for Home and U (and for every node of a graph map: its edges are edges(), not a tree).
  int parent(int s) const;

  /// Whether the map is a graph map (it has a `links:` list; docs/map_format.md): actions are edge slots ordered by
  /// heading and steps cost their length (docs/mdp.md). A tree map is the paper's form.
  bool isGraph() const
  {
    return graph_;
  }
  /// Every edge: a tree map's in node order (the edge to each node from its parent), a graph map's parent edges in
  /// node order, then its links in file order.
  const std::vector<TopoEdge>& edges() const
  {
    return edges_;
  }
  /// Edge ids at s in action order: a tree map's left, right, forward child and the parent (-1 where none); a graph
  /// map's edges ordered by the heading of their first leg, counter-clockwise from +x (docs/mdp.md). Empty for U.
  const std::vector<int>& slots(int s) const;
  /// Actions per state: 4 on a tree map, the largest degree on a graph map (at most kMaxDegree).
  int numActions() const
  {
    return num_actions_;
  }
  /// The edge between two nodes, or -1.
  int edgeBetween(int s, int t) const;
  /// Independent cycles: edges − nodes + 1 (0 on a tree).
  int numCycles() const
  {
    return static_cast<int>(edges_.size()) - numNodes() + 1;
  }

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
  bool graph_ = false;
  std::vector<TopoEdge> edges_;
  std::vector<std::vector<int>> slots_;  ///< per node, edge ids in action order
  int num_actions_ = 4;
};
}  // namespace lifelong_nav
