#include "lifelong_nav/topo_map.h"

#include <yaml-cpp/yaml.h>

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

const std::set<std::string> kTopKeys = {"name", "frame_id", "world", "description", "nodes"};
const std::set<std::string> kNodeKeys = {"name", "kind", "x", "y", "parent", "branch", "via", "description"};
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
    readHeader(root);
    readNodes(root["nodes"]);
    linkParents();
    checkDestinationsAreLeaves();
    computeDepths();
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
    else if (first_orphan_.empty())
      first_orphan_ = node.name;  // reported after the home check: "no home" is the clearer fault
    if (parent == node.name)
      at.fail("is its own parent");
    if (yn["branch"])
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
      if (node.kind == NodeKind::Home)
        continue;
      const auto it = index_.find(parent_names_[i]);
      if (it == index_.end())
        nodeWhere(node.name).fail("unknown parent " + quoted(parent_names_[i]));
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

std::string TopoMap::fingerprint() const
{
  // FNV-1a over the structure a model depends on, in state order.
  std::ostringstream desc;
  for (const TopoNode& node : nodes_)
    desc << node.name << '|' << toString(node.kind) << '|' << (node.parent >= 0 ? nodes_[node.parent].name : "") << '|'
         << (node.parent >= 0 ? toString(node.branch) : "") << ';';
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
