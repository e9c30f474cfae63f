/// @file planner_markers.cpp
/// The planner's ~topo_markers (docs/ros_api.md): the graph's edges along their corners, the nodes by kind with
/// their names, the active route highlighted, and the blocked corridors (addBlockedMarkers, planner_blocked.cpp).
#include <visualization_msgs/MarkerArray.h>

#include "dqn_planner_ros.h"
#include "lifelong_nav/route.h"

namespace lifelong_nav
{
namespace
{
std_msgs::ColorRGBA color(float r, float g, float b, float a = 1.0f)
{
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point point(double x, double y, double z = 0.0)
{
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}
}  // namespace

void DqnPlannerRos::publishMarkers()
{
  const auto planner = served();
  const TopoMap& map = planner->map();
  const double s = marker_scale_;
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  auto base = [&](const std::string& ns, int id, int type) {
    visualization_msgs::Marker m;
    m.header.frame_id = map.frameId();
    m.header.stamp = ros::Time(0);
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    return m;
  };
  // Nodes by kind: Home yellow, waypoints blue, destinations red (docs/maps.md's colours).
  visualization_msgs::Marker nodes = base("nodes", 0, visualization_msgs::Marker::SPHERE_LIST);
  nodes.scale.x = nodes.scale.y = nodes.scale.z = 0.3 * s;
  visualization_msgs::Marker edges = base("edges", 0, visualization_msgs::Marker::LINE_LIST);
  edges.scale.x = 0.03 * s;
  edges.color = color(0.3f, 0.3f, 0.8f, 0.8f);
  for (int i = 0; i < map.numNodes(); ++i)
  {
    const TopoNode& n = map.node(i);
    nodes.points.push_back(point(n.x, n.y, 0.05));
    nodes.colors.push_back(n.kind == NodeKind::Home          ? color(1.0f, 0.85f, 0.0f)
                           : n.kind == NodeKind::Destination ? color(0.85f, 0.1f, 0.1f)
                                                             : color(0.2f, 0.4f, 1.0f));
    visualization_msgs::Marker label = base("names", i, visualization_msgs::Marker::TEXT_VIEW_FACING);
    label.pose.position = point(n.x + 0.3 * s, n.y + 0.25 * s, 0.35 * s);
    label.scale.z = 0.32 * s;
    label.color = color(0.05f, 0.05f, 0.05f);
    label.text = n.name;
    array.markers.push_back(label);
  }
  // Every edge, tree edges and a graph map's links alike, so the loops show.
  for (const TopoEdge& e : map.edges())
  {
    const std::vector<Point2> seg = routePoses(map, { e.a, e.b });
    for (size_t k = 1; k < seg.size(); ++k)
    {
      edges.points.push_back(point(seg[k - 1].x, seg[k - 1].y, 0.02));
      edges.points.push_back(point(seg[k].x, seg[k].y, 0.02));
    }
  }
  array.markers.push_back(nodes);
  array.markers.push_back(edges);
  if (drive_.active && drive_.planner->map().fingerprint() == map.fingerprint())
  {
    visualization_msgs::Marker route = base("route", 0, visualization_msgs::Marker::LINE_STRIP);
    route.scale.x = 0.08 * s;
    route.color = color(0.1f, 0.9f, 0.2f);
    for (const Point2& p : drive_.route.poses)
      route.points.push_back(point(p.x, p.y, 0.06));
    array.markers.push_back(route);
  }
  addBlockedMarkers(array);
  markers_pub_.publish(array);
}
}  // namespace lifelong_nav
