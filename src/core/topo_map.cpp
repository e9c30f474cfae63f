/// @file topo_map.cpp
/// Reading a topological map file and checking it (docs/map_format.md): TopoMap::load and fromYaml, through the
/// TopoMapBuilder below. What a loaded map answers is topo_map_queries.cpp's.
#include "lifelong_nav/topo_map.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "lifelong_nav/file_io.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/yaml_rules.h"

namespace lifelong_nav
{
namespace
{
std::string directoryOf(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash == 0 ? 1 : slash);
}

std::string stemOf(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = base.find_last_of('.');
  return dot == std::string::npos ? base : base.substr(0, dot);
}

const std::set<std::string> kTopKeys = {"name", "frame_id", "world", "description", "nodes", "links"};
const std::set<std::string> kNodeKeys = {"name", "kind", "x", "y", "parent", "branch", "via", "description"};
const std::set<std::string> kLinkKeys = {"from", "to", "via", "description"};

double polylineLength(const Point2& from, const std::vector<Point2>& via, const Point2& to)
{
  double len = 0.0;
  Point2 prev = from;
  for (const Point2& p : via)
  {
    len += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  return len + std::hypot(to.x - prev.x, to.y - prev.y);
}
}  // namespace

/// Reads a map document in the order of docs/map_format.md: the header keys, each node on its own, then the tree
/// (parents, one child per branch, leaves, reachability) and the goals. Each step refuses what it checks with a
/// message naming the file and the node; the YAML value rules are yaml_rules.h's.
class TopoMapBuilder
{
public:
  explicit TopoMapBuilder(const std::string& source) : file_(printable(source, 4096), &yaml::throwAs<MapError>)
  {
    map_.source_ = source;
  }

  TopoMap build(const std::string& text)
  {
    const YAML::Node root = yaml::parseDocument(text, file_);
    if (!root || root.IsNull())
      file_.fail("empty map file");
    if (!root.IsMap())
      file_.fail("a map must be a YAML mapping with a 'nodes' list");
    yaml::checkKeys(root, kTopKeys, file_);
    map_.graph_ = static_cast<bool>(root["links"]);
    readHeader(root);
    readNodes(root["nodes"]);
    linkParents();
    if (map_.graph_)
    {
      readLinks(root["links"]);
      checkGraphEdges();
      computeGraphDepths();
      orderGraphSlots();
    }
    else
    {
      checkDestinationsAreLeaves();
      computeDepths();
      treeEdges();
    }
    indexGoals();
    return std::move(map_);
  }

private:
  yaml::Where nodeWhere(const std::string& label) const
  {
    return file_ / ("node " + quoted(label));
  }

  void readHeader(const YAML::Node& root)
  {
    if (root["name"])
      map_.name_ = yaml::string(root["name"], "key 'name'", file_, kMaxNameLength);
    if (root["frame_id"])
      map_.frame_id_ = yaml::string(root["frame_id"], "key 'frame_id'", file_, kMaxNameLength);
    for (const char* body : kRobotFrames)  // a map is fixed in the world, never carried by the robot
      if (map_.frame_id_ == body)
        file_.fail(std::string("frame_id '") + body + "' is a frame of the robot's body; a map's frame is fixed "
                                                      "in the world (map)");
    if (root["world"])
      map_.world_path_ = yaml::string(root["world"], "key 'world'", file_, 4096);
  }

  void readNodes(const YAML::Node& list)
  {
    if (!list || list.IsNull())
      file_.fail("missing key 'nodes'");
    if (!list.IsSequence())
      file_.fail("'nodes' must be a list");
    if (list.size() == 0)
      file_.fail("'nodes' is empty");
    if (list.size() > kMaxMapNodes)
      file_.fail("'nodes' has " + std::to_string(list.size()) + " nodes; a map may have at most " +
                 std::to_string(kMaxMapNodes));
    for (size_t i = 0; i < list.size(); ++i)
      readNode(list[i], i);
    if (map_.home_ < 0)
      file_.fail("no home node (exactly one node must have kind: home)");
    if (!first_orphan_.empty())
      nodeWhere(first_orphan_).fail("missing 'parent' (only the home node has none)");
  }

  /// Best name for a node in a message, even when its name is missing or bad.
  static std::string labelOf(const YAML::Node& yn, size_t index)
  {
    if (yn.IsMap() && yn["name"] && yn["name"].IsScalar())
      return yn["name"].Scalar();
    return "#" + std::to_string(index + 1) + " (line " + std::to_string(yn.Mark().line + 1) + ")";
  }

  void readNode(const YAML::Node& yn, size_t i)
  {
    const yaml::Where at = nodeWhere(labelOf(yn, i));
    if (!yn.IsMap())
      at.fail("a node must be a mapping with name, kind, x, y");
    yaml::checkKeys(yn, kNodeKeys, at);
    TopoNode node;
    if (!yn["name"])
      at.fail("missing 'name'");
    node.name = yaml::name(yn["name"], "name", at);
    if (node.name == "U")
      at.fail("the name 'U' is reserved for the virtual unknown state");
    const auto dup = index_.find(node.name);
    if (dup != index_.end())
      at.fail("duplicate name (also node #" + std::to_string(dup->second + 1) + ")");
    node.kind = readKind(yn, at);
    node.x = readCoordinate(yn, "x", at);
    node.y = readCoordinate(yn, "y", at);
    std::string parent;
    if (node.kind == NodeKind::Home)
      readHome(yn, i, at);
    else
      parent = readEdge(yn, node, at);
    index_[node.name] = static_cast<int>(i);
    parent_names_.push_back(parent);
    map_.nodes_.push_back(node);
  }

  static NodeKind readKind(const YAML::Node& yn, const yaml::Where& at)
  {
    if (!yn["kind"])
      at.fail("missing 'kind'");
    const std::string kind = yaml::string(yn["kind"], "'kind'", at, kMaxNameLength, true);
    if (kind == "home")
      return NodeKind::Home;
    if (kind == "waypoint")
      return NodeKind::Waypoint;
    if (kind == "destination")
      return NodeKind::Destination;
    at.fail("bad kind " + quoted(kind) + " (home, waypoint or destination)");
  }

  static double readCoordinate(const YAML::Node& yn, const std::string& key, const yaml::Where& at)
  {
    if (!yn[key])
      at.fail("missing coordinate '" + key + "'");
    return boundedCoordinate(yaml::number(yn[key], "coordinate '" + key + "'", at), key, at);
  }

  /// docs/map_format.md: |x|, |y| <= kMaxCoordinate, so that distances and poses stay exact in float and double.
  static double boundedCoordinate(double v, const std::string& key, const yaml::Where& at)
  {
    if (!(std::fabs(v) <= kMaxCoordinate))
      at.fail("coordinate '" + key + "' = " + std::to_string(v).substr(0, 40) + " is beyond the " +
              std::to_string(static_cast<long>(kMaxCoordinate)) + " m a map coordinate may have");
    return v;
  }

  /// The root: no parent, branch or via keys at all (null included), and the only one.
  void readHome(const YAML::Node& yn, size_t i, const yaml::Where& at)
  {
    for (const char* key : {"parent", "branch", "via"})
      if (yn[key])
        at.fail(std::string("the home node is the root and must not have ") +
                (std::string(key) == "via" ? "via points" : std::string("a ") + key));
    if (map_.home_ >= 0)
      at.fail("a second home node (the first is " + quoted(map_.nodes_[map_.home_].name) + ")");
    map_.home_ = static_cast<int>(i);
  }

  /// A non-root node's parent name, branch and via corners; returns the parent's name ("" when missing).
  std::string readEdge(const YAML::Node& yn, TopoNode& node, const yaml::Where& at)
  {
    std::string parent;
    if (yn["parent"])
      parent = yaml::name(yn["parent"], "parent", at);
    else if (first_orphan_.empty() && !map_.graph_)
      first_orphan_ = node.name;  // reported after the home check: "no home" is the clearer fault
    if (parent == node.name)
      at.fail("is its own parent");
    if (map_.graph_)
    {
      // A graph map's actions are edge slots ordered by heading (docs/mdp.md): a branch would name nothing.
      if (yn["branch"])
        at.fail("'branch' has no meaning in a graph map (a map with 'links'): a node's actions are its edges "
                "ordered by heading (docs/mdp.md)");
      if (yn["via"] && parent.empty())
        at.fail("'via' without a 'parent': the corners belong to the edge from the parent");
    }
    else if (yn["branch"])
    {
      const std::string branch = yaml::string(yn["branch"], "'branch'", at, kMaxNameLength, true);
      if (branch == "left")
        node.branch = Branch::Left;
      else if (branch == "right")
        node.branch = Branch::Right;
      else if (branch == "forward")
        node.branch = Branch::Forward;
      else
        at.fail("bad branch " + quoted(branch) + " (left, right or forward)");
    }
    else if (!parent.empty())
      at.fail("missing 'branch' (left, right or forward)");
    if (yn["via"])
      node.via = readVia(yn["via"], at);
    return parent;
  }

  static std::vector<Point2> readVia(const YAML::Node& via, const yaml::Where& at)
  {
    if (!via.IsSequence())
      at.fail(std::string("'via' is ") + (via.IsNull() ? "null" : "not a list") +
              "; a list of [x, y] points is expected");
    std::vector<Point2> points;
    for (size_t k = 0; k < via.size(); ++k)
    {
      const std::string key = "via[" + std::to_string(k) + "]";
      const YAML::Node p = via[k];
      if (!p.IsSequence() || p.size() != 2)
        at.fail("'" + key + "' must be a pair [x, y]");
      points.push_back({boundedCoordinate(yaml::number(p[0], "coordinate '" + key + "[0]'", at), key + "[0]", at),
                        boundedCoordinate(yaml::number(p[1], "coordinate '" + key + "[1]'", at), key + "[1]", at)});
    }
    return points;
  }

  void linkParents()
  {
    for (int i = 0; i < map_.numNodes(); ++i)
    {
      TopoNode& node = map_.nodes_[i];
      if (node.kind == NodeKind::Home || (map_.graph_ && parent_names_[i].empty()))
        continue;
      const auto it = index_.find(parent_names_[i]);
      if (it == index_.end())
        nodeWhere(node.name).fail("unknown parent " + quoted(parent_names_[i]));
      if (map_.graph_)
      {
        // In a graph map a parent is shorthand for one more edge; the node keeps no tree structure.
        addEdge(it->second, i, std::move(node.via), nodeWhere(node.name), "the parent edge of node " + quoted(node.name));
        node.via.clear();
        continue;
      }
      node.parent = it->second;
      TopoNode& parent = map_.nodes_[node.parent];
      int& slot = parent.children[static_cast<size_t>(node.branch)];
      if (slot >= 0)
        nodeWhere(node.name).fail("parent " + quoted(parent.name) + " already has a " + toString(node.branch) +
                                  " child " + quoted(map_.nodes_[slot].name) + " (one child per branch)");
      slot = i;
    }
  }

  void checkDestinationsAreLeaves() const
  {
    for (const TopoNode& node : map_.nodes_)
    {
      if (node.kind != NodeKind::Destination)
        continue;
      for (int c : node.children)
        if (c >= 0)
          nodeWhere(node.name).fail("a destination must be a leaf, but it has child " + quoted(map_.nodes_[c].name));
    }
  }

  /// Depth of every node from Home; a node Home does not reach hangs from a cycle, which the message names.
  void computeDepths()
  {
    const int n = map_.numNodes();
    std::vector<int> depth(n, -1);
    depth[map_.home_] = 0;
    std::vector<int> stack{map_.home_};
    while (!stack.empty())
    {
      const int s = stack.back();
      stack.pop_back();
      for (int c : map_.nodes_[s].children)
        if (c >= 0 && depth[c] < 0)
        {
          depth[c] = depth[s] + 1;
          stack.push_back(c);
        }
    }
    for (int i = 0; i < n; ++i)
      if (depth[i] < 0)
        failUnreachable(i);
    for (int i = 0; i < n; ++i)
      map_.nodes_[i].depth = depth[i];
  }

  [[noreturn]] void failUnreachable(int i) const
  {
    const int n = map_.numNodes();
    std::vector<int> seen_at(n, -1);
    std::vector<int> chain;
    int s = i;
    while (seen_at[s] < 0)
    {
      seen_at[s] = static_cast<int>(chain.size());
      chain.push_back(s);
      s = map_.nodes_[s].parent;
    }
    std::string cycle;
    for (size_t k = static_cast<size_t>(seen_at[s]); k < chain.size() && k < static_cast<size_t>(seen_at[s]) + 20; ++k)
      cycle += map_.nodes_[chain[k]].name + " -> ";
    if (chain.size() - static_cast<size_t>(seen_at[s]) > 20)
      cycle += "... -> ";
    cycle += map_.nodes_[s].name;
    if (seen_at[s] == 0)
      nodeWhere(map_.nodes_[i].name).fail("is on a cycle (" + cycle + ") and is unreachable from Home");
    nodeWhere(map_.nodes_[i].name).fail("is unreachable from Home: its ancestors form a cycle (" + cycle + ")");
  }

  /// Tree map: the edge to each node from its parent, and each node's slots left, right, forward, parent.
  void treeEdges()
  {
    const int n = map_.numNodes();
    std::vector<int> edge_to(static_cast<size_t>(n), -1);
    for (int i = 0; i < n; ++i)
    {
      const TopoNode& node = map_.nodes_[i];
      if (node.parent < 0)
        continue;
      const TopoNode& p = map_.nodes_[node.parent];
      TopoEdge e;
      e.a = node.parent;
      e.b = i;
      e.via = node.via;
      e.length = polylineLength({p.x, p.y}, node.via, {node.x, node.y});
      edge_to[i] = static_cast<int>(map_.edges_.size());
      map_.edges_.push_back(std::move(e));
    }
    map_.slots_.assign(static_cast<size_t>(n), std::vector<int>(4, -1));
    for (int i = 0; i < n; ++i)
    {
      const TopoNode& node = map_.nodes_[i];
      for (size_t b = 0; b < 3; ++b)
        if (node.children[b] >= 0)
          map_.slots_[i][b] = edge_to[node.children[b]];
      map_.slots_[i][3] = edge_to[i];
    }
    map_.num_actions_ = 4;
  }

  yaml::Where linkWhere(size_t k, const YAML::Node& yl) const
  {
    std::string label = "#" + std::to_string(k + 1);
    if (yl.IsMap() && yl["from"] && yl["from"].IsScalar() && yl["to"] && yl["to"].IsScalar())
      label += " (" + yl["from"].Scalar() + "-" + yl["to"].Scalar() + ")";
    return file_ / ("link " + printable(label));
  }

  void readLinks(const YAML::Node& list)
  {
    if (!list.IsSequence())
      file_.fail(std::string("'links' is ") + (list.IsNull() ? "null" : "not a list") +
                 "; a list of {from, to, via} edges is expected");
    if (list.size() > kMaxMapNodes * static_cast<size_t>(kMaxDegree) / 2)
      file_.fail("'links' has " + std::to_string(list.size()) + " links; more than " +
                 std::to_string(kMaxMapNodes * kMaxDegree / 2) + " cannot fit the degree limit");
    for (size_t k = 0; k < list.size(); ++k)
    {
      const YAML::Node yl = list[k];
      const yaml::Where at = linkWhere(k, yl);
      if (!yl.IsMap())
        at.fail("a link must be a mapping with from, to and optional via");
      yaml::checkKeys(yl, kLinkKeys, at);
      int ends[2];
      const char* keys[2] = {"from", "to"};
      for (int j = 0; j < 2; ++j)
      {
        if (!yl[keys[j]])
          at.fail(std::string("missing '") + keys[j] + "'");
        const std::string name = yaml::name(yl[keys[j]], keys[j], at);
        const auto it = index_.find(name);
        if (it == index_.end())
          at.fail(std::string("unknown node ") + quoted(name) + " in '" + keys[j] + "'");
        ends[j] = it->second;
      }
      std::vector<Point2> via;
      if (yl["via"])
        via = readVia(yl["via"], at);
      addEdge(ends[0], ends[1], std::move(via), at, "link #" + std::to_string(k + 1));
    }
  }

  void addEdge(int a, int b, std::vector<Point2> via, const yaml::Where& at, const std::string& label)
  {
    const TopoNode& na = map_.nodes_[a];
    const TopoNode& nb = map_.nodes_[b];
    if (a == b)
      at.fail("self-loop: an edge from " + quoted(na.name) + " to itself");
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    const auto dup = edge_index_.find(key);
    if (dup != edge_index_.end())
      at.fail("duplicate edge between " + quoted(na.name) + " and " + quoted(nb.name) + " (also " +
              edge_labels_[static_cast<size_t>(dup->second)] + ")");
    TopoEdge e;
    e.a = a;
    e.b = b;
    e.via = std::move(via);
    e.length = polylineLength({na.x, na.y}, e.via, {nb.x, nb.y});
    if (!std::isfinite(e.length))
      at.fail("the edge between " + quoted(na.name) + " and " + quoted(nb.name) + " is not a finite polyline");
    if (e.length <= 0.0)
      at.fail("the edge between " + quoted(na.name) + " and " + quoted(nb.name) + " has length 0");
    edge_index_[key] = static_cast<int>(map_.edges_.size());
    edge_labels_.push_back(label);
    map_.edges_.push_back(std::move(e));
  }

  /// Degrees within kMaxDegree (so the network's outputs stay bounded).
  void checkGraphEdges()
  {
    std::vector<int> degree(static_cast<size_t>(map_.numNodes()), 0);
    for (const TopoEdge& e : map_.edges_)
    {
      ++degree[static_cast<size_t>(e.a)];
      ++degree[static_cast<size_t>(e.b)];
    }
    for (int i = 0; i < map_.numNodes(); ++i)
      if (degree[static_cast<size_t>(i)] > kMaxDegree)
        nodeWhere(map_.nodes_[i].name)
            .fail("has " + std::to_string(degree[static_cast<size_t>(i)]) + " edges; a node may have at most " +
                  std::to_string(kMaxDegree) + " (docs/map_format.md)");
  }

  /// Fewest edges from Home to every node; a node Home does not reach is named.
  void computeGraphDepths()
  {
    const int n = map_.numNodes();
    std::vector<std::vector<int>> adj(static_cast<size_t>(n));
    for (const TopoEdge& e : map_.edges_)
    {
      adj[static_cast<size_t>(e.a)].push_back(e.b);
      adj[static_cast<size_t>(e.b)].push_back(e.a);
    }
    std::vector<int> depth(static_cast<size_t>(n), -1);
    std::vector<int> queue{map_.home_};
    depth[static_cast<size_t>(map_.home_)] = 0;
    for (size_t q = 0; q < queue.size(); ++q)
      for (int t : adj[static_cast<size_t>(queue[q])])
        if (depth[static_cast<size_t>(t)] < 0)
        {
          depth[static_cast<size_t>(t)] = depth[static_cast<size_t>(queue[q])] + 1;
          queue.push_back(t);
        }
    for (int i = 0; i < n; ++i)
    {
      if (depth[static_cast<size_t>(i)] < 0)
        nodeWhere(map_.nodes_[i].name).fail("is unreachable from Home: no chain of edges joins them");
      map_.nodes_[i].depth = depth[static_cast<size_t>(i)];
    }
  }

  /// A graph map's slots: each node's edges by the heading of their first leg, counter-clockwise from +x in
  /// [0, 2π), ties by the other end's state index (docs/mdp.md).
  void orderGraphSlots()
  {
    const int n = map_.numNodes();
    map_.slots_.assign(static_cast<size_t>(n), {});
    for (size_t id = 0; id < map_.edges_.size(); ++id)
    {
      map_.slots_[static_cast<size_t>(map_.edges_[id].a)].push_back(static_cast<int>(id));
      map_.slots_[static_cast<size_t>(map_.edges_[id].b)].push_back(static_cast<int>(id));
    }
    int most = 1;
    for (int s = 0; s < n; ++s)
    {
      std::vector<int>& slots = map_.slots_[static_cast<size_t>(s)];
      std::vector<std::pair<double, int>> keyed;
      for (int id : slots)
        keyed.emplace_back(heading(s, map_.edges_[static_cast<size_t>(id)]), id);
      std::sort(keyed.begin(), keyed.end(), [&](const std::pair<double, int>& l, const std::pair<double, int>& r) {
        if (l.first != r.first)
          return l.first < r.first;
        return map_.edges_[static_cast<size_t>(l.second)].other(s) < map_.edges_[static_cast<size_t>(r.second)].other(s);
      });
      for (size_t k = 0; k < keyed.size(); ++k)
        slots[k] = keyed[k].second;
      most = std::max(most, static_cast<int>(slots.size()));
    }
    map_.num_actions_ = most;
  }

  /// Heading of the first leg of `e` leaving s: towards the first corner (or the far end) not at s's position.
  double heading(int s, const TopoEdge& e) const
  {
    const TopoNode& from = map_.nodes_[s];
    std::vector<Point2> pts;
    if (s == e.a)
      pts.assign(e.via.begin(), e.via.end());
    else
      pts.assign(e.via.rbegin(), e.via.rend());
    const TopoNode& far = map_.nodes_[e.other(s)];
    pts.push_back({far.x, far.y});
    for (const Point2& p : pts)
      if (p.x != from.x || p.y != from.y)
      {
        double a = std::atan2(p.y - from.y, p.x - from.x);
        if (a < 0.0)
          a += 2.0 * M_PI;
        return a >= 2.0 * M_PI ? 0.0 : a;
      }
    return 0.0;
  }

  void indexGoals()
  {
    map_.goal_index_.assign(static_cast<size_t>(map_.numStates()), -1);
    for (int i = 0; i < map_.numNodes(); ++i)
      if (map_.nodes_[i].kind == NodeKind::Destination)
      {
        map_.goal_index_[i] = static_cast<int>(map_.goals_.size());
        map_.goals_.push_back(i);
      }
    if (map_.goals_.empty())
      file_.fail("no destination node (at least one node must have kind: destination)");
  }

  yaml::Where file_;
  TopoMap map_;
  std::map<std::string, int> index_;
  std::vector<std::string> parent_names_;
  std::string first_orphan_;
  std::map<std::pair<int, int>, int> edge_index_;  ///< (lower, higher state) -> edge id
  std::vector<std::string> edge_labels_;           ///< where each edge was written, for duplicate messages
};

TopoMap TopoMap::load(const std::string& path)
{
  TopoMap map = fromYaml(readInputFile<MapError>(path, "map file", kMaxMapFileBytes), path);
  if (!map.world_path_.empty() && map.world_path_.front() != '/')
    map.world_path_ = directoryOf(path) + "/" + map.world_path_;
  if (map.name_.empty())
    map.name_ = stemOf(path);
  return map;
}

TopoMap TopoMap::fromYaml(const std::string& text, const std::string& source)
try
{
  return TopoMapBuilder(source).build(text);
}
catch (const YAML::Exception& e)
{
  // A structural surprise yaml-cpp caught (e.g. a non-scalar key): still one clear MapError.
  throw MapError(printable(source, 4096) + ": malformed map (line " + std::to_string(e.mark.line + 1) +
                 "): " + printable(e.msg));
}
}  // namespace lifelong_nav
