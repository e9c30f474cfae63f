/// @file blockages.h
/// The corridors a robot found blocked on its served map, and the map change that takes them out
/// (docs/lifelong.md, "Blocked corridors"). ROS-free: the planner node records a blockage when its follower reports
/// BLOCKED, asks for the map targetYaml() to be learned by transfer, and marks the blockages learned when that
/// map is served. A blockage that would cut nodes off (a tree edge) stays in the map: goals across it are refused.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
struct Blockage
{
  enum class State
  {
    Relearning,  ///< to be learned: part of targetYaml(), not yet served
    Cut,         ///< the served map is cut there
    NoDetour,    ///< taking it out would cut nodes off: kept in the map
    Failed,      ///< its relearn failed: kept in the map until it is reopened
  };
  std::string from, to;  ///< the node driven from, the node driven to
  double stamp = 0.0;    ///< s, when it was found
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< the robot's pose then (map frame; NaN: unknown)
  double range = 0.0;    ///< m, the obstacle's distance then (NaN: unknown)
  State state = State::Relearning;
  std::string message;

  /// "from-to", the edge's name in messages.
  std::string label() const
  {
    return from + "-" + to;
  }
};

const char* toString(Blockage::State state);

class Blockages
{
public:
  /// `base`: the served map when the first corridor was found blocked; every cut is made from it.
  explicit Blockages(TopoMap base);

  const TopoMap& base() const
  {
    return base_;
  }
  const std::vector<Blockage>& list() const
  {
    return list_;
  }
  bool empty() const
  {
    return list_.empty();
  }

  /// Record a blockage of the edge b.from-b.to of the base map (ArgumentError when there is none). A new one is
  /// Relearning when the map without it and the other cut edges keeps every node joined to Home, else NoDetour with
  /// a message naming the nodes it would cut off. One already listed keeps its state and takes the new stamp, pose
  /// and range. Returns the listed record.
  const Blockage& add(Blockage b);

  /// Put the blocked edge a-b back (either order), or every one when both are empty. Returns how many were
  /// reopened; ArgumentError when a named edge is not blocked.
  int reopen(const std::string& a, const std::string& b);

  /// Edge ids of the base map to take out: the Relearning and Cut ones.
  std::vector<int> cutEdges() const;
  /// The map to serve: the base without cutEdges() (mapYamlWithout), headed by a comment naming the cuts.
  std::string targetYaml() const;
  /// Whether a relearn is wanted: some blockage is Relearning, or the served map `served_fingerprint` is not the
  /// target (a reopened edge).
  bool wantsRelearn(const std::string& served_fingerprint) const;
  /// The fingerprint of the map targetYaml() describes.
  std::string targetFingerprint() const;

  /// A map with the cut edges `learned` (labels, as targetYaml() had them when sent) is served now: those still
  /// listed become Cut.
  void learned(const std::vector<std::string>& labels);
  /// The relearn of `labels` failed: those still Relearning become Failed with `message`.
  void failed(const std::vector<std::string>& labels, const std::string& message);

  /// Labels of the Relearning and Cut blockages (what targetYaml() cuts).
  std::vector<std::string> cutLabels() const;
  /// The first listed blockage a route of `map` (states) crosses, by node names; nullptr when it crosses none.
  const Blockage* crossed(const TopoMap& map, const std::vector<int>& node_path) const;

  /// The list as a YAML record (docs/lifelong.md, "Across a restart"): the base map's file and fingerprint, then
  /// each blockage with its state; unknown numbers are null.
  std::string toYaml() const;
  /// The list a record holds, on its base map loaded again from its file. MapError when the record is malformed,
  /// the base cannot be loaded or is not the map the record was written on, or a blockage is not one of its edges.
  static Blockages fromYaml(const std::string& text, const std::string& source);

private:
  int edgeOf(const Blockage& b) const;

  TopoMap base_;
  std::vector<Blockage> list_;
};
}  // namespace lifelong_nav
