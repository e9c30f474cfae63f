#include "lifelong_nav/route.h"

#include "lifelong_nav/evaluation.h"

#include <cmath>
#include <string>

namespace lifelong_nav
{
std::vector<Point2> routePoses(const TopoMap& map, const std::vector<int>& path, std::vector<size_t>* legs)
{
  std::vector<Point2> out;
  if (legs)
    legs->clear();
  for (size_t i = 0; i < path.size(); ++i)
  {
    const int s = path[i];
    if (s == map.unknownState())
      break;
    if (s < 0 || s >= map.numNodes())
      throw ArgumentError("route: " + std::to_string(s) + " is not a state of map " + map.source());
    if (i > 0)
    {
      const int prev = path[i - 1];
      const int id = map.edgeBetween(prev, s);
      if (id < 0)
        throw ArgumentError("route: no edge between " + map.stateName(prev) + " and " + map.stateName(s) +
                            " in map " + map.source());
      const TopoEdge& e = map.edges()[static_cast<size_t>(id)];
      if (e.a == prev)  // the corners are written from a to b (a tree edge: parent to child)
        out.insert(out.end(), e.via.begin(), e.via.end());
      else
        out.insert(out.end(), e.via.rbegin(), e.via.rend());
    }
    out.push_back({ map.node(s).x, map.node(s).y });
    if (legs)
      legs->resize(out.size(), i);
  }
  return out;
}

double pathLength(const std::vector<Point2>& points)
{
  double len = 0.0;
  for (size_t i = 1; i < points.size(); ++i)
    len += std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  return len;
}

std::vector<std::string> stateNames(const TopoMap& map, const std::vector<int>& path)
{
  std::vector<std::string> out;
  out.reserve(path.size());
  for (int s : path)
    out.push_back(map.stateName(s));
  return out;
}

std::vector<int> pathToHome(const TopoMap& map, int state)
{
  if (state < 0 || state >= map.numNodes())
    throw ArgumentError("route: no way home from " +
                        (state == map.unknownState() ? std::string("U") : "state " + std::to_string(state)) +
                        " in map " + map.source());
  if (map.isGraph())
    return ShortestPaths(map).path(state, map.home());
  std::vector<int> path{ state };
  while (path.back() != map.home())
    path.push_back(map.parent(path.back()));
  return path;
}
}  // namespace lifelong_nav
