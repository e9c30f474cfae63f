#include "lifelong_nav/topo_map.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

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
/// Builds error messages that always start with the file name, and names the node when there is one.
class Reporter
{
public:
  explicit Reporter(std::string source) : source_(std::move(source))
  {
  }
  [[noreturn]] void fail(const std::string& what) const
  {
    throw MapError(source_ + ": " + what);
  }
  [[noreturn]] void failNode(const std::string& node, const std::string& what) const
  {
    fail("node '" + node + "': " + what);
  }
  const std::string& source() const
  {
    return source_;
  }

private:
  std::string source_;
};

std::string nodeLabel(const YAML::Node& yn, size_t index)
{
  // Best name for a node in a message, even when its name is missing or bad.
  if (yn.IsMap() && yn["name"] && yn["name"].IsScalar())
    return yn["name"].Scalar();
  std::ostringstream os;
  os << "#" << index + 1 << " (line " << yn.Mark().line + 1 << ")";
  return os.str();
}

double readCoordinate(const Reporter& rep, const std::string& node, const YAML::Node& value, const std::string& key)
{
  if (!value)
    rep.failNode(node, "missing coordinate '" + key + "'");
  if (!value.IsScalar())
    rep.failNode(node, "coordinate '" + key + "' is not a number");
  double v = 0.0;
  try
  {
    v = value.as<double>();
  }
  catch (const YAML::Exception&)
  {
    // yaml-cpp refuses a literal that overflows a double (1e999); that is a non-finite number, not a word.
    const std::string& text = value.Scalar();
    char* end = nullptr;
    const double parsed = std::strtod(text.c_str(), &end);
    if (!text.empty() && end == text.c_str() + text.size() && !std::isfinite(parsed))
      rep.failNode(node, "coordinate '" + key + "' is not finite: '" + text + "'");
    rep.failNode(node, "coordinate '" + key + "' is not a number: '" + text + "'");
  }
  if (!std::isfinite(v))
    rep.failNode(node, "coordinate '" + key + "' is not finite: '" + value.Scalar() + "'");
  return v;
}

/// A string value; `node` empty means a top-level key of the map.
std::string readString(const Reporter& rep, const std::string& node, const YAML::Node& value, const std::string& key)
{
  if (!value.IsScalar())
  {
    if (node.empty())
      rep.fail("key '" + key + "' must be a string");
    rep.failNode(node, "'" + key + "' must be a string");
  }
  return value.Scalar();
}

/// Refuses non-scalar, duplicate and unknown keys of a mapping; `node` empty means the top level.
void checkKeys(const Reporter& rep, const std::string& node, const YAML::Node& mapping,
               const std::set<std::string>& allowed)
{
  const auto fail = [&](const std::string& what) {
    if (node.empty())
      rep.fail(what);
    rep.failNode(node, what);
  };
  std::set<std::string> seen;
  for (const auto& kv : mapping)
  {
    if (!kv.first.IsScalar())
      fail("a key must be a plain name (line " + std::to_string(kv.first.Mark().line + 1) + ")");
    const std::string& key = kv.first.Scalar();
    if (!seen.insert(key).second)
      fail("duplicate key '" + key + "'");
    if (!allowed.count(key))
    {
      std::string list;
      for (const std::string& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      fail("unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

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
}  // namespace

TopoMap TopoMap::load(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw MapError(path + ": cannot open map file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw MapError(path + ": cannot read map file");
  TopoMap map = fromYaml(text.str(), path);
  if (!map.world_path_.empty() && map.world_path_.front() != '/')
    map.world_path_ = directoryOf(path) + "/" + map.world_path_;
  if (map.name_.empty())
    map.name_ = stemOf(path);
  return map;
}

TopoMap TopoMap::fromYaml(const std::string& text, const std::string& source)
try
{
  const Reporter rep(source);
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    rep.fail("not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (!root || root.IsNull())
    rep.fail("empty map file");
  if (!root.IsMap())
    rep.fail("a map must be a YAML mapping with a 'nodes' list");

  checkKeys(rep, "", root, { "name", "frame_id", "world", "description", "nodes" });

  TopoMap map;
  map.source_ = source;
  if (root["name"])
    map.name_ = readString(rep, "", root["name"], "name");
  if (root["frame_id"])
    map.frame_id_ = readString(rep, "", root["frame_id"], "frame_id");
  if (root["world"])
    map.world_path_ = readString(rep, "", root["world"], "world");

  const YAML::Node ynodes = root["nodes"];
  if (!ynodes || ynodes.IsNull())
    rep.fail("missing key 'nodes'");
  if (!ynodes.IsSequence())
    rep.fail("'nodes' must be a list");
  if (ynodes.size() == 0)
    rep.fail("'nodes' is empty");

  static const std::regex kNamePattern("[A-Za-z0-9_]+");
  static const std::set<std::string> kNodeKeys = { "name", "kind", "x", "y", "parent", "branch", "via", "description" };
  std::map<std::string, int> index;
  std::vector<std::string> parent_names;
  std::string first_orphan;
  for (size_t i = 0; i < ynodes.size(); ++i)
  {
    const YAML::Node yn = ynodes[i];
    const std::string label = nodeLabel(yn, i);
    if (!yn.IsMap())
      rep.failNode(label, "a node must be a mapping with name, kind, x, y");
    checkKeys(rep, label, yn, kNodeKeys);
    TopoNode node;
    if (!yn["name"])
      rep.failNode(label, "missing 'name'");
    node.name = readString(rep, label, yn["name"], "name");
    if (!std::regex_match(node.name, kNamePattern))
      rep.failNode(label, "bad name (allowed characters: A-Z a-z 0-9 _)");
    if (node.name == "U")
      rep.failNode(label, "the name 'U' is reserved for the virtual unknown state");
    if (index.count(node.name))
      rep.failNode(node.name, "duplicate name (also node #" + std::to_string(index[node.name] + 1) + ")");

    if (!yn["kind"])
      rep.failNode(node.name, "missing 'kind'");
    const std::string kind = readString(rep, node.name, yn["kind"], "kind");
    if (kind == "home")
      node.kind = NodeKind::Home;
    else if (kind == "waypoint")
      node.kind = NodeKind::Waypoint;
    else if (kind == "destination")
      node.kind = NodeKind::Destination;
    else
      rep.failNode(node.name, "bad kind '" + kind + "' (home, waypoint or destination)");

    node.x = readCoordinate(rep, node.name, yn["x"], "x");
    node.y = readCoordinate(rep, node.name, yn["y"], "y");

    std::string parent;
    if (yn["parent"] && !yn["parent"].IsNull())
      parent = readString(rep, node.name, yn["parent"], "parent");
    if (node.kind == NodeKind::Home)
    {
      if (!parent.empty())
        rep.failNode(node.name, "the home node is the root and must not have a parent");
      if (yn["branch"])
        rep.failNode(node.name, "the home node is the root and must not have a branch");
      if (yn["via"])
        rep.failNode(node.name, "the home node is the root and must not have via points");
      if (map.home_ >= 0)
        rep.failNode(node.name, "a second home node (the first is '" + map.nodes_[map.home_].name + "')");
      map.home_ = static_cast<int>(i);
    }
    else
    {
      if (parent.empty() && first_orphan.empty())
        first_orphan = node.name;  // reported after the home check: "no home" is the clearer fault
      if (parent == node.name)
        rep.failNode(node.name, "is its own parent");
      if (!yn["branch"] && !parent.empty())
        rep.failNode(node.name, "missing 'branch' (left, right or forward)");
      const std::string branch = yn["branch"] ? readString(rep, node.name, yn["branch"], "branch") : "forward";
      if (branch == "left")
        node.branch = Branch::Left;
      else if (branch == "right")
        node.branch = Branch::Right;
      else if (branch == "forward")
        node.branch = Branch::Forward;
      else
        rep.failNode(node.name, "bad branch '" + branch + "' (left, right or forward)");
      if (yn["via"])
      {
        const YAML::Node via = yn["via"];
        if (!via.IsSequence())
          rep.failNode(node.name, "'via' must be a list of [x, y] points");
        for (size_t k = 0; k < via.size(); ++k)
        {
          const std::string key = "via[" + std::to_string(k) + "]";
          if (!via[k].IsSequence() || via[k].size() != 2)
            rep.failNode(node.name, "'" + key + "' must be a pair [x, y]");
          node.via.push_back({ readCoordinate(rep, node.name, via[k][0], key + "[0]"),
                               readCoordinate(rep, node.name, via[k][1], key + "[1]") });
        }
      }
    }
    index[node.name] = static_cast<int>(i);
    parent_names.push_back(parent);
    map.nodes_.push_back(node);
  }

  if (map.home_ < 0)
    rep.fail("no home node (exactly one node must have kind: home)");
  if (!first_orphan.empty())
    rep.failNode(first_orphan, "missing 'parent' (only the home node has none)");

  // Link parents and children.
  const int n = map.numNodes();
  for (int i = 0; i < n; ++i)
  {
    TopoNode& node = map.nodes_[i];
    if (node.kind == NodeKind::Home)
      continue;
    const auto it = index.find(parent_names[i]);
    if (it == index.end())
      rep.failNode(node.name, "unknown parent '" + parent_names[i] + "'");
    node.parent = it->second;
    TopoNode& parent = map.nodes_[node.parent];
    int& slot = parent.children[static_cast<size_t>(node.branch)];
    if (slot >= 0)
      rep.failNode(node.name, "parent '" + parent.name + "' already has a " + toString(node.branch) + " child '" +
                                  map.nodes_[slot].name + "' (one child per branch)");
    slot = i;
  }
  for (const TopoNode& node : map.nodes_)
  {
    if (node.kind != NodeKind::Destination)
      continue;
    for (int c : node.children)
      if (c >= 0)
        rep.failNode(node.name, "a destination must be a leaf, but it has child '" + map.nodes_[c].name + "'");
  }

  // Every node must hang from Home; walking up from a node that does not reaches a cycle.
  std::vector<int> depth(n, -1);
  depth[map.home_] = 0;
  std::vector<int> stack{ map.home_ };
  while (!stack.empty())
  {
    const int s = stack.back();
    stack.pop_back();
    for (int c : map.nodes_[s].children)
      if (c >= 0 && depth[c] < 0)
      {
        depth[c] = depth[s] + 1;
        stack.push_back(c);
      }
  }
  for (int i = 0; i < n; ++i)
  {
    if (depth[i] >= 0)
      continue;
    // Find the cycle above node i.
    std::vector<int> seen_at(n, -1);
    std::vector<int> chain;
    int s = i;
    while (seen_at[s] < 0)
    {
      seen_at[s] = static_cast<int>(chain.size());
      chain.push_back(s);
      s = map.nodes_[s].parent;
    }
    std::string cycle;
    for (size_t k = static_cast<size_t>(seen_at[s]); k < chain.size(); ++k)
      cycle += map.nodes_[chain[k]].name + " -> ";
    cycle += map.nodes_[s].name;
    if (seen_at[s] == 0)
      rep.failNode(map.nodes_[i].name, "is on a cycle (" + cycle + ") and is unreachable from Home");
    rep.failNode(map.nodes_[i].name, "is unreachable from Home: its ancestors form a cycle (" + cycle + ")");
  }
  for (int i = 0; i < n; ++i)
    map.nodes_[i].depth = depth[i];

  map.goal_index_.assign(static_cast<size_t>(map.numStates()), -1);
  for (int i = 0; i < n; ++i)
    if (map.nodes_[i].kind == NodeKind::Destination)
    {
      map.goal_index_[i] = static_cast<int>(map.goals_.size());
      map.goals_.push_back(i);
    }
  if (map.goals_.empty())
    rep.fail("no destination node (at least one node must have kind: destination)");
  return map;
}
catch (const YAML::Exception& e)
{
  // A structural surprise yaml-cpp caught (e.g. a non-scalar key): still one clear MapError.
  throw MapError(source + ": malformed map (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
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
