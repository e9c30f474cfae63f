/// @file map_edit.cpp
/// A map with corridors taken out (map_edit.h).
#include "lifelong_nav/map_edit.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <deque>
#include <sstream>

namespace lifelong_nav
{
int edgeNamed(const TopoMap& map, const std::string& a, const std::string& b)
{
  const int s = map.find(a), t = map.find(b);
  for (const auto& [name, state] : { std::make_pair(a, s), std::make_pair(b, t) })
    if (state < 0 || state >= map.numNodes())
      throw ArgumentError("map " + map.name() + " has no node '" + name + "'");
  const int e = map.edgeBetween(s, t);
  if (e < 0)
    throw ArgumentError("map " + map.name() + " has no edge " + a + "-" + b);
  return e;
}

std::vector<bool> reachableWithout(const TopoMap& map, const std::vector<int>& cut, int from)
{
  std::vector<bool> seen(static_cast<size_t>(map.numNodes()), false);
  if (from < 0 || from >= map.numNodes())
    return seen;
  std::deque<int> open{ from };
  seen[static_cast<size_t>(from)] = true;
  while (!open.empty())
  {
    const int s = open.front();
    open.pop_front();
    for (const int e : map.slots(s))
    {
      if (e < 0 || std::find(cut.begin(), cut.end(), e) != cut.end())
        continue;
      const int t = map.edges()[static_cast<size_t>(e)].other(s);
      if (!seen[static_cast<size_t>(t)])
      {
        seen[static_cast<size_t>(t)] = true;
        open.push_back(t);
      }
    }
  }
  return seen;
}

std::vector<int> cutOffWithout(const TopoMap& map, const std::vector<int>& cut)
{
  const std::vector<bool> joined = reachableWithout(map, cut, map.home());
  std::vector<int> off;
  for (int s = 0; s < map.numNodes(); ++s)
    if (!joined[static_cast<size_t>(s)])
      off.push_back(s);
  return off;
}

std::string mapYamlWithout(const TopoMap& map, const std::vector<int>& cut, const std::string& comment)
{
  const std::vector<int> off = cutOffWithout(map, cut);
  if (!off.empty())
  {
    std::string names;
    for (size_t i = 0; i < off.size() && i < 10; ++i)
      names += (i ? ", " : "") + map.stateName(off[i]);
    throw ArgumentError("without the cut edges, " + std::to_string(off.size()) + " node(s) of map " + map.name() +
                        " have no way to Home: " + names + (off.size() > 10 ? ", ..." : ""));
  }
  YAML::Emitter e;
  e.SetDoublePrecision(17);  // every double written round-trips
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << map.name();
  e << YAML::Key << "frame_id" << YAML::Value << map.frameId();
  if (!map.worldPath().empty())
    e << YAML::Key << "world" << YAML::Value << map.worldPath();
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginSeq;
  for (const TopoNode& n : map.nodes())
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << n.name << YAML::Key << "kind"
      << YAML::Value << toString(n.kind) << YAML::Key << "x" << YAML::Value << n.x << YAML::Key << "y" << YAML::Value
      << n.y << YAML::EndMap;
  e << YAML::EndSeq;
  e << YAML::Key << "links" << YAML::Value << YAML::BeginSeq;
  for (size_t id = 0; id < map.edges().size(); ++id)
  {
    if (std::find(cut.begin(), cut.end(), static_cast<int>(id)) != cut.end())
      continue;
    const TopoEdge& edge = map.edges()[id];
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "from" << YAML::Value << map.stateName(edge.a) << YAML::Key
      << "to" << YAML::Value << map.stateName(edge.b);
    if (!edge.via.empty())
    {
      e << YAML::Key << "via" << YAML::Value << YAML::BeginSeq;
      for (const Point2& p : edge.via)
        e << YAML::Flow << YAML::BeginSeq << p.x << p.y << YAML::EndSeq;
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  if (!e.good())
    throw ArgumentError("cannot write map " + map.name() + " as YAML: " + e.GetLastError());
  std::ostringstream text;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);)
    text << "# " << line << "\n";
  text << e.c_str() << "\n";
  return text.str();
}
}  // namespace lifelong_nav
