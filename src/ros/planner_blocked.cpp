/// @file planner_blocked.cpp
/// The planner's blocked corridors (docs/lifelong.md, "Blocked corridors"): when the follower reports BLOCKED during
/// a navigate goal, the edge is recorded (Blockages, blockages.h), the robot drives back to the edge's first node,
/// the map without that edge goes to transfer_manager/update_map as a change of its own (the transfer runs on this
/// node's train action and swaps under the usual rule), and the same goal goes on by the relearned model. The
/// latched ~blocked_edges lists what is blocked; ~reopen puts edges back and relearns.
#include <lifelong_nav/UpdateMap.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

#include "dqn_planner_ros.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/map_edit.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
const char* kNode = "dqn_planner";

uint8_t stateCode(Blockage::State s)
{
  switch (s)
  {
    case Blockage::State::Relearning:
      return BlockedEdge::RELEARNING;
    case Blockage::State::Cut:
      return BlockedEdge::CUT;
    case Blockage::State::NoDetour:
      return BlockedEdge::NO_DETOUR;
    case Blockage::State::Failed:
      return BlockedEdge::FAILED;
  }
  return BlockedEdge::FAILED;
}

std::string namesOf(const TopoMap& map, const std::vector<int>& path)
{
  std::string s;
  for (const std::string& n : stateNames(map, path))
    s += (s.empty() ? "" : "-") + n;
  return s;
}

}  // namespace

bool DqnPlannerRos::onBlocked(const FollowerStatus& msg, const std::string& prev, const std::string& next)
{
  if (on_blocked_ != "relearn")
    return false;
  if (detour_.active)
  {
    abortDetour("blocked " + detour_.edge + ", and the way back to " + detour_.node + " is blocked too: " +
                msg.message);
    return true;
  }
  // On a drive back (the route is that node twice) the corridor is the one between the node it goes back to and the
  // node it had headed for; it then goes on to that node instead, along the corridor.
  const bool retracing = drive_.retracing;
  const std::string from = retracing ? retrace_toward_ : prev;
  const std::string to = retracing ? prev : next;
  const std::string goal_name = nav_server_->isActive() ? drive_.planner->map().stateName(drive_.route.node_path.back())
                                                        : std::string();
  if (from.empty() || from == to || goal_name.empty())
    return false;
  const Blockage* listed = recordBlockage(msg, from, to);
  if (!listed)
    return false;
  const std::string edge = listed->label();
  if (endWithoutDetour(*listed, msg, from, to, goal_name))
    return true;
  relearn_change_ = relearn_change_.empty() ? "blocked " + edge : relearn_change_ + ", blocked " + edge;
  failed_fingerprint_.clear();

  detour_ = Detour();
  detour_.active = true;
  detour_.goal = goal_name;
  detour_.node = from;
  detour_.edge = edge;
  detour_.blocked_wall = ros::WallTime::now();
  detour_.end = drive_.end;
  driveBack(from, edge, wayBack(from, to, retracing));
  startRelearn();
  NavigateFeedback fb;
  fb.current_node = prev;
  fb.next_node = from;
  fb.status = "blocked " + edge + " (" + msg.message + "); back to " + from + "; " + relearnStatus();
  nav_server_->publishFeedback(fb);
  return true;
}

const Blockage* DqnPlannerRos::recordBlockage(const FollowerStatus& msg, const std::string& from,
                                              const std::string& to)
{
  // The first blockage's base is the map served now (the drive may have begun on a model swapped out since, such
  // as the cut map before a reopen's relearn).
  if (!blockages_)
    blockages_ = std::make_unique<Blockages>(served()->map());
  Blockage b;
  b.from = from;
  b.to = to;
  b.stamp = msg.header.stamp.toSec();
  b.range = std::isnan(msg.obstacle_range) ? drive_.obstacle_range : msg.obstacle_range;
  b.x = b.y = b.yaw = std::numeric_limits<double>::quiet_NaN();
  robotPose(b.x, b.y, &b.yaw);
  const Blockage* listed = nullptr;
  try
  {
    listed = &blockages_->add(b);
  }
  catch (const LifelongNavError& e)
  {
    ROS_WARN("%s: blocked between %s and %s, not an edge of %s: %s", kNode, printable(from).c_str(),
             printable(to).c_str(), printable(blockages_->base().name()).c_str(), e.what());
    return nullptr;
  }
  ROS_WARN("%s: blocked %s (obstacle %s m ahead, robot at %.2f, %.2f): %s", kNode, listed->label().c_str(),
           fixedDecimal(b.range, 2).c_str(), b.x, b.y, listed->message.c_str());
  publishBlocked();
  publishMarkers();
  return listed;
}

bool DqnPlannerRos::endWithoutDetour(const Blockage& listed, const FollowerStatus& msg, const std::string& from,
                                     const std::string& to, const std::string& goal_name)
{
  const std::string edge = listed.label();
  if (listed.state == Blockage::State::NoDetour || listed.state == Blockage::State::Failed)
  {
    endDrive(false, "blocked between " + from + " and " + to + " (" + msg.message + "); " + listed.message +
                        ": the goal " + goal_name + " has no route around " + edge);
    return true;
  }
  // The goal needs a way from the node the robot goes back to that avoids every cut edge.
  const TopoMap& base = blockages_->base();
  const int goal = base.find(goal_name), node = base.find(from);
  if (goal < 0 || node < 0 || !reachableWithout(base, blockages_->cutEdges(), node)[static_cast<size_t>(goal)])
  {
    endDrive(false, "blocked between " + from + " and " + to + " (" + msg.message + "); the goal " + goal_name +
                        " is cut off from " + from + " without " + edge);
    return true;
  }
  return false;
}

std::vector<Point2> DqnPlannerRos::wayBack(const std::string& from, const std::string& to, bool retracing)
{
  // The way it came (retrace_), or on a drive back the rest of the corridor to the other node.
  if (!retracing)
    return retrace_;
  const TopoMap& drive_map = drive_.planner->map();
  const int e = drive_map.edgeBetween(drive_map.find(from), drive_map.find(to));
  double x = 0.0, y = 0.0;
  if (e < 0 || !robotPose(x, y))
    return {};
  // The corridor's polyline towards `from`, from the end of the segment the robot is nearest to.
  return restOfPolyline(routePoses(drive_map, { drive_map.find(to), drive_map.find(from) }), Point2{ x, y });
}

void DqnPlannerRos::driveBack(const std::string& from, const std::string& edge, const std::vector<Point2>& back)
{
  if (back.empty())
  {
    detour_.back = true;
    stopRobot();
    drive_.active = false;
    return;
  }
  const TopoMap& drive_map = drive_.planner->map();
  PlannedRoute r;
  r.success = true;
  const int s = drive_map.find(from);
  r.node_path = { s, s };
  r.poses = back;
  r.pose_leg.assign(back.size(), 1);
  r.message = "back to " + from + " while the map without " + edge + " is learned";
  drive_.route = r;
  drive_.retracing = true;
  drive_.status_seen = false;
  drive_.target = 0;
  drive_.path = toPath(drive_map, r, nextPathStamp());
  drive_.sent = ros::Time::now();
  drive_.sent_wall = ros::WallTime::now();
  publishPath(drive_.path);
}

bool DqnPlannerRos::holdForBlocked(const std::string& goal, const PlannedRoute& route,
                                   const PlannerGoals::GoalEnd& end, const RoutePlanner& planner, Drive previous,
                                   const Detour& held, NavigateResult& result)
{
  const Blockage* crossed = blockages_->crossed(planner.map(), route.node_path);
  if (!crossed)
    return false;
  if (crossed->state == Blockage::State::NoDetour || crossed->state == Blockage::State::Failed)
  {
    if (previous.active)
      stopRobot();
    result.message = "the route to " + goal + " crosses blocked " + crossed->label() + " (" + crossed->message +
                     "); reopen it with " + reopen_srv_.getService() + " once it is clear";
    ROS_WARN("%s: navigate to '%s' refused: %s", kNode, printable(goal).c_str(), result.message.c_str());
    nav_server_->setAborted(result, result.message);
    return true;
  }
  // Relearning: the goal waits for the relearned model where the robot is (or where its drive back ends).
  detour_ = Detour();
  detour_.active = detour_.held = true;
  detour_.goal = goal;
  detour_.edge = crossed->label();
  detour_.blocked_wall = ros::WallTime::now();
  detour_.end = end;
  if (held.active)
  {
    // The goal it replaced was held too: the robot goes on back to where that one waited.
    detour_.node = held.node;
    detour_.back = held.back;
    if (previous.active)
      drive_ = std::move(previous);
  }
  else
  {
    if (previous.active)
      stopRobot();
    detour_.node = planner.map().stateName(route.node_path.front());
    detour_.back = true;
  }
  ROS_INFO("%s: navigate to %s held: its route crosses %s, which is being relearned", kNode, printable(goal).c_str(),
           detour_.edge.c_str());
  NavigateFeedback fb;
  fb.current_node = detour_.node;
  fb.next_node = detour_.node;
  fb.status = detourStatus();
  nav_server_->publishFeedback(fb);
  return true;
}

std::string DqnPlannerRos::relearnStatus() const
{
  if (!relearn_thread_.joinable())
    return "relearning";
  std::string s = "relearning without " + (relearn_labels_.empty() ? std::string("the blocked edges") : "");
  for (size_t i = 0; i < relearn_labels_.size(); ++i)
    s += (i ? ", " : "") + relearn_labels_[i];
  if (last_train_feedback_.episodes > 0)
    s += " (episode " + std::to_string(last_train_feedback_.episode) + "/" +
         std::to_string(last_train_feedback_.episodes) + ")";
  return s;
}

void DqnPlannerRos::startRelearn()
{
  if (!blockages_ || relearn_thread_.joinable())
    return;
  const std::string served_fp = served()->map().fingerprint();
  std::string yaml, fp;
  try
  {
    if (!blockages_->wantsRelearn(served_fp))
      return;
    yaml = blockages_->targetYaml();
    fp = TopoMap::fromYaml(yaml, "blocked map").fingerprint();
  }
  catch (const LifelongNavError& e)
  {
    blockages_->failed(blockages_->cutLabels(), e.what());
    publishBlocked();
    return;
  }
  if (fp == failed_fingerprint_)
    return;
  relearn_labels_ = blockages_->cutLabels();
  relearn_fingerprint_ = fp;
  const std::string change = relearn_change_.empty() ? "blocked corridors" : relearn_change_;
  relearn_change_.clear();
  last_train_feedback_ = TrainFeedback();
  relearn_call_ = std::make_shared<RelearnCall>();
  auto call = relearn_call_;
  const std::string service = update_map_service_;
  ROS_INFO("%s: relearning %s (%s): the map without %zu edge(s) through %s", kNode,
           printable(blockages_->base().name()).c_str(), change.c_str(), relearn_labels_.size(), service.c_str());
  relearn_thread_ = std::thread([call, service, yaml, change] {
    UpdateMap srv;
    srv.request.yaml_text = yaml;
    srv.request.change = change;
    bool called = false;
    std::string problem;
    if (!ros::service::waitForService(service, ros::Duration(5.0)))
      problem = "no transfer_manager answers on " + service;
    else if (!(called = ros::service::call(service, srv)))
      problem = "the call of " + service + " failed";
    std::lock_guard<std::mutex> lock(call->mutex);
    call->done = true;
    call->success = called && srv.response.success;
    call->swapped = called && srv.response.swapped;
    call->message = called ? srv.response.message : problem;
  });
}

void DqnPlannerRos::finishRelearn()
{
  if (!relearn_thread_.joinable())
    return;
  bool success = false, swapped = false;
  std::string message;
  {
    std::lock_guard<std::mutex> lock(relearn_call_->mutex);
    if (!relearn_call_->done)
      return;
    success = relearn_call_->success;
    swapped = relearn_call_->swapped;
    message = relearn_call_->message;
  }
  relearn_thread_.join();
  if (success && swapped)
  {
    ROS_INFO("%s: relearned without %zu edge(s): %s", kNode, relearn_labels_.size(),
             printable(message, 2000).c_str());
    return;  // afterSwap marked them learned
  }
  const std::string why = success ? "the relearned model was not swapped in: " + message : message;
  ROS_WARN("%s: relearning failed: %s", kNode, printable(why, 2000).c_str());
  failed_fingerprint_ = relearn_fingerprint_;
  if (blockages_)
    blockages_->failed(relearn_labels_, why);
  publishBlocked();
  publishMarkers();
  if (detour_.active)
    abortDetour("blocked " + detour_.edge + "; relearning failed: " + why);
}

void DqnPlannerRos::afterSwap()
{
  if (!blockages_)
    return;
  const std::string fp = served()->map().fingerprint();
  if (fp == relearn_fingerprint_)
    blockages_->learned(relearn_labels_);
  else if (fp != blockages_->targetFingerprint())
  {
    // A map from elsewhere (update_map with a new map, a train goal on another map): the cuts were of the old one.
    ROS_WARN("%s: the served map changed to %s; the %zu blocked edge(s) of %s are forgotten", kNode,
             printable(served()->map().source()).c_str(), blockages_->list().size(),
             printable(blockages_->base().source()).c_str());
    blockages_.reset();
    if (detour_.active)
      abortDetour("blocked " + detour_.edge + "; the served map changed to " + served()->map().source() +
                  " while the goal waited");
  }
  if (blockages_ && blockages_->empty() && fp == blockages_->base().fingerprint())
    blockages_.reset();  // every edge reopened and learned back
  publishBlocked();
}

void DqnPlannerRos::continueDetour()
{
  if (!detour_.active)
    return;
  if (!nav_server_->isActive())
  {
    detour_ = Detour();
    return;
  }
  const auto planner = served();
  // Still learning (the feedback of the drive back says so). The goal goes on once the relearned model is served,
  // not only once its record is written; a failed relearn aborts it (finishRelearn).
  if (blockages_ && blockages_->wantsRelearn(planner->map().fingerprint()))
  {
    reportWaiting();
    return;
  }
  const TopoMap& map = planner->map();
  RouteRequest req;
  req.goal = detour_.goal;
  req.robot_state = map.find(detour_.node);
  req.from_robot = true;
  PlannedRoute route = planRoute(*planner, req);
  if (!route.success)
  {
    abortDetour("blocked " + detour_.edge + "; after relearning: " + route.message);
    return;
  }
  PlannerGoals::finishRoute(route, detour_.end);  // a pose goal goes on to its pose, a final yaw is turned to
  if (blockages_)
    if (const Blockage* still = blockages_->crossed(map, route.node_path))
    {
      abortDetour("blocked " + detour_.edge + "; the relearned route crosses blocked " + still->label() + " (" +
                  still->message + ")");
      return;
    }
  // Still on the way back: that way first, then the route from its end.
  if (!detour_.back && drive_.active && drive_.retracing)
  {
    const std::vector<Point2>& way = drive_.route.poses;
    prependLeadIn(route, std::vector<Point2>(way.begin() + static_cast<long>(std::min(drive_.target, way.size())),
                                             way.end()));
  }
  driveDetour(planner, route);
}

void DqnPlannerRos::reportWaiting()
{
  // While it waits at the node the follower says nothing: the feedback follows the training instead.
  if (!detour_.back || last_train_feedback_.episode == detour_.reported_episode)
    return;
  detour_.reported_episode = last_train_feedback_.episode;
  NavigateFeedback fb;
  fb.current_node = fb.next_node = detour_.node;
  fb.status = detourStatus();
  nav_server_->publishFeedback(fb);
}

void DqnPlannerRos::driveDetour(const std::shared_ptr<const RoutePlanner>& planner, const PlannedRoute& route)
{
  const TopoMap& map = planner->map();
  const std::string edge = detour_.edge;
  const double latency = (ros::WallTime::now() - detour_.blocked_wall).toSec();
  const std::string names = namesOf(map, route.node_path);
  drive_ = Drive();
  drive_.active = true;
  drive_.route = route;
  drive_.planner = planner;
  drive_.path = toPath(map, route, nextPathStamp());
  drive_.end = detour_.end;
  if (drive_.end.final_yaw)
    PlannerGoals::setFinalYaw(drive_.path, drive_.end.yaw);
  drive_.sent = ros::Time::now();
  drive_.sent_wall = ros::WallTime::now();
  drive_.detour = "by the detour around blocked " + edge + ": " + names;
  detour_ = Detour();
  publishPath(drive_.path);
  ROS_INFO("%s: on by the relearned model %.2f s (wall) after %s was found blocked: %s", kNode, latency,
           edge.c_str(), names.c_str());
  NavigateFeedback fb;
  fb.current_node = map.stateName(route.node_path.front());
  fb.next_node = route.node_path.size() > 1 ? map.stateName(route.node_path[1]) : fb.current_node;
  fb.status = "relearned without " + edge + "; on " + drive_.detour;
  nav_server_->publishFeedback(fb);
  publishMarkers();
}

void DqnPlannerRos::abortDetour(const std::string& message)
{
  if (drive_.active)
    stopRobot();
  NavigateResult result;
  result.message = message;
  if (drive_.planner)
  {
    result.node_path = stateNames(drive_.planner->map(), drive_.route.node_path);
    result.path = drive_.path;
  }
  detour_ = Detour();
  drive_ = Drive();
  ROS_WARN("%s: navigate aborted: %s", kNode, printable(message, 2000).c_str());
  if (nav_server_->isActive())
    nav_server_->setAborted(result, message);
  publishMarkers();
}

bool DqnPlannerRos::onReopen(Reopen::Request& req, Reopen::Response& res)
{
  if (!blockages_ || blockages_->empty())
  {
    res.success = req.from_node.empty() && req.to_node.empty();
    res.message = res.success ? "nothing is blocked" : req.from_node + "-" + req.to_node + " is not blocked: nothing is";
    return true;
  }
  int n = 0;
  try
  {
    n = blockages_->reopen(req.from_node, req.to_node);
  }
  catch (const LifelongNavError& e)
  {
    res.success = false;
    res.message = e.what();
    return true;
  }
  const std::string what = req.from_node.empty() && req.to_node.empty() ? "reopened all (" + std::to_string(n) + ")"
                                                              : "reopened " + req.from_node + "-" + req.to_node;
  relearn_change_ = relearn_change_.empty() ? what : relearn_change_ + ", " + what;
  failed_fingerprint_.clear();
  const bool learn = blockages_->wantsRelearn(served()->map().fingerprint());
  if (!learn && blockages_->empty())
    blockages_.reset();
  publishBlocked();
  publishMarkers();
  startRelearn();
  res.success = true;
  res.message = what + (learn ? "; relearning by transfer (" + blocked_pub_.getTopic() + " lists what stays blocked)"
                              : "; the served map already has it: nothing to relearn");
  ROS_INFO("%s: %s", kNode, res.message.c_str());
  return true;
}

void DqnPlannerRos::restoreBlocked()
{
  // Only a planner that restored the served model of this launch (a respawn) takes its blocked edges back: a new
  // launch starts with none, and the first publishBlocked() replaces the old record.
  struct stat st;
  if (!restored_ || ::stat(blocked_record_.c_str(), &st) != 0)
    return;
  try
  {
    auto restored = std::make_unique<Blockages>(Blockages::fromYaml(
        readInputFile<MapError>(blocked_record_, "blocked record", kMaxMapFileBytes), blocked_record_));
    if (restored->empty())
      return;
    blockages_ = std::move(restored);
    ROS_INFO("%s: restored %zu blocked edge(s) of %s from %s", kNode, blockages_->list().size(),
             printable(blockages_->base().source()).c_str(), blocked_record_.c_str());
  }
  catch (const LifelongNavError& e)
  {
    ROS_WARN("%s: the blocked record %s is not restored: %s", kNode, blocked_record_.c_str(), e.what());
  }
}

void DqnPlannerRos::saveBlocked()
{
  try
  {
    if (blockages_ && !blockages_->empty())
      writeFileAtomically(blocked_record_, blockages_->toYaml(), "blocked record");
    else if (::unlink(blocked_record_.c_str()) != 0 && errno != ENOENT)
      throw FileError("cannot remove " + blocked_record_ + ": " + std::strerror(errno));
  }
  catch (const LifelongNavError& e)
  {
    ROS_WARN_THROTTLE(10.0, "%s: the blocked edges are not kept across a restart: %s", kNode, e.what());
  }
}

void DqnPlannerRos::publishBlocked()
{
  saveBlocked();
  BlockedEdges msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = served()->map().frameId();
  if (blockages_)
  {
    msg.base_map = blockages_->base().source();
    for (const Blockage& b : blockages_->list())
    {
      BlockedEdge e;
      e.from_node = b.from;
      e.to_node = b.to;
      e.stamp = ros::Time(std::max(0.0, b.stamp));
      e.pose.x = b.x;
      e.pose.y = b.y;
      e.pose.theta = b.yaw;
      e.obstacle_range = b.range;
      e.state = stateCode(b.state);
      e.message = b.message;
      msg.edges.push_back(e);
    }
  }
  blocked_pub_.publish(msg);
}

void DqnPlannerRos::addBlockedMarkers(visualization_msgs::MarkerArray& array) const
{
  if (!blockages_ || blockages_->empty())
    return;
  const TopoMap& base = blockages_->base();
  visualization_msgs::Marker m;
  m.header.frame_id = base.frameId();
  m.ns = "blocked";
  m.type = visualization_msgs::Marker::LINE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = 0.1 * marker_scale_;
  m.color.r = 0.95f;
  m.color.g = 0.05f;
  m.color.b = 0.05f;
  m.color.a = 1.0f;
  for (const Blockage& b : blockages_->list())
  {
    const std::vector<Point2> line = routePoses(base, { base.find(b.from), base.find(b.to) });
    for (size_t k = 1; k < line.size(); ++k)
      for (const Point2& p : { line[k - 1], line[k] })
      {
        geometry_msgs::Point q;
        q.x = p.x;
        q.y = p.y;
        q.z = 0.04;
        m.points.push_back(q);
      }
  }
  array.markers.push_back(m);
}
}  // namespace lifelong_nav
