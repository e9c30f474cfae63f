/// @file dqn_planner_ros.cpp
/// The planner node (docs/ros_api.md): parameters, what it advertises, navigate goals and their drives, plan, the
/// follower's status, /diagnostics and the timer. The served model and the train action are in planner_train.cpp,
/// the markers in planner_markers.cpp, blocked corridors in planner_blocked.cpp, goals in planner_goals.cpp.
#include "dqn_planner_ros.h"

#include <ros/package.h>
#include <std_msgs/String.h>
#include <tf2/exceptions.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdlib>

#include "lifelong_nav/file_io.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/text.h"
#include "ros_geometry.h"
#include "ros_params.h"

namespace lifelong_nav
{
namespace
{
const char* kNode = "dqn_planner";

std::string rosHome()
{
  if (const char* h = std::getenv("ROS_HOME"))
    return h;
  const char* home = std::getenv("HOME");
  return std::string(home ? home : "/tmp") + "/.ros";
}
}  // namespace

DqnPlannerRos::DqnPlannerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh)
  : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_)
{
}

DqnPlannerRos::~DqnPlannerRos()
{
  if (relearn_thread_.joinable())
    relearn_thread_.detach();  // a service call cannot be interrupted; its shared state outlives this node object
  if (train_thread_.joinable())
  {
    train_cancel_->store(true);
    train_thread_.join();
  }
}

bool DqnPlannerRos::init()
{
  goals_ = std::make_unique<PlannerGoals>(nh_, pnh_, tf_buffer_, kNode);
  if (!readParameters() || !goals_->init(global_frame_, base_frame_) ||
      !readNumber(pnh_, "tf_max_age", tf_max_age_, kNode, 0.0, false, 3600.0) || !loadOrTrain())
    return false;
  advertise();
  return true;
}

bool DqnPlannerRos::readParameters()
{
  if (!pnh_.getParam("map", map_path_) || map_path_.empty())
  {
    ROS_FATAL("%s: the parameter ~map (a topological map file, docs/map_format.md) is required", kNode);
    return false;
  }
  profile_ = kServedProfile;
  status_topic_ = "path_follower/status";
  bool ok = readParam(pnh_, "model", model_path_, kNode) && readParam(pnh_, "model_out", model_out_, kNode) &&
            readParam(pnh_, "profile", profile_, kNode) && readParam(pnh_, "seed", seed_, kNode) &&
            readParam(pnh_, "train_dir", train_dir_, kNode) && readParam(pnh_, "maps_dir", maps_dir_, kNode) &&
            readParam(pnh_, "extra_map_dirs", extra_map_dirs_, kNode) &&
            readParam(pnh_, "served_record", record_path_, kNode) &&
            readParam(pnh_, "global_frame", global_frame_, kNode) && readParam(pnh_, "base_frame", base_frame_, kNode) &&
            readParam(pnh_, "follower_status_topic", status_topic_, kNode) &&
            readParam(pnh_, "train_feedback_every", train_feedback_every_, kNode) &&
            readParam(pnh_, "train_nice", train_nice_, kNode) &&
            readNumber(pnh_, "node_tolerance", node_tolerance_, kNode, 0.0, false) &&
            readNumber(pnh_, "follower_timeout", follower_timeout_, kNode, 0.0, false) &&
            readNumber(pnh_, "timer_rate", timer_rate_, kNode, 0.0, false, 1000.0) &&
            readNumber(pnh_, "marker_scale", marker_scale_, kNode, 0.0, false) &&
            readNumber(pnh_, "train_memory_limit_mb", train_memory_limit_mb_, kNode, 0.0, false, 1e9) &&
            readParam(pnh_, "on_blocked", on_blocked_, kNode) &&
            readParam(pnh_, "update_map_service", update_map_service_, kNode);
  if (!ok)
    return false;
  if (on_blocked_ != "relearn" && on_blocked_ != "abort")
  {
    ROS_FATAL("%s: ~on_blocked is '%s'; it must be relearn or abort (docs/lifelong.md)", kNode,
              printable(on_blocked_).c_str());
    return false;
  }
  if (seed_ < 0 || train_feedback_every_ <= 0)
  {
    ROS_FATAL("%s: ~seed must be >= 0 and ~train_feedback_every > 0", kNode);
    return false;
  }
  if (train_dir_.empty())
    train_dir_ = rosHome() + "/lifelong_nav";
  if (maps_dir_.empty())
    maps_dir_ = ros::package::getPath("lifelong_nav") + "/maps";
  if (record_path_.empty())
    record_path_ = train_dir_ + "/served.yaml";
  blocked_record_ = train_dir_ + "/blocked.yaml";
  ros::param::param<std::string>("/run_id", run_id_, "");
  if (!makeDirectories(train_dir_))
  {
    ROS_FATAL("%s: cannot create ~train_dir %s", kNode, train_dir_.c_str());
    return false;
  }
  return true;
}

void DqnPlannerRos::advertise()
{
  path_pub_ = pnh_.advertise<nav_msgs::Path>("path", 1, true);
  current_node_pub_ = pnh_.advertise<std_msgs::String>("current_node", 1, true);
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("topo_markers", 1, true);
  served_pub_ = pnh_.advertise<std_msgs::String>("served_map", 1, true);
  blocked_pub_ = pnh_.advertise<BlockedEdges>("blocked_edges", 1, true);
  reopen_srv_ = pnh_.advertiseService("reopen", &DqnPlannerRos::onReopen, this);
  plan_srv_ = pnh_.advertiseService("plan", &DqnPlannerRos::onPlan, this);
  status_sub_ = nh_.subscribe(status_topic_, 20, &DqnPlannerRos::onFollowerStatus, this);
  clicked_sub_ = nh_.subscribe("move_base_simple/goal", 1, &DqnPlannerRos::onClickedGoal, this);

  nav_server_ = std::make_unique<actionlib::SimpleActionServer<NavigateAction>>(pnh_, "navigate", false);
  nav_server_->registerGoalCallback([this] { onNavigateGoal(); });
  nav_server_->registerPreemptCallback([this] { onNavigatePreempt(); });
  nav_server_->start();
  train_server_ = std::make_unique<actionlib::SimpleActionServer<TrainAction>>(pnh_, "train", false);
  train_server_->registerGoalCallback([this] { onTrainGoal(); });
  train_server_->registerPreemptCallback([this] { onTrainPreempt(); });
  train_server_->start();
  self_client_ = std::make_unique<actionlib::SimpleActionClient<NavigateAction>>(pnh_, "navigate", false);
  diagnostics_ = std::make_unique<PlannerDiagnostics>(nh_, pnh_, [this] { return health(); }, tf_max_age_);
  timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / timer_rate_), [this](const ros::WallTimerEvent&) { onTimer(); });
  restoreBlocked();
  publishMarkers();
  publishServed();
  publishBlocked();
  std_msgs::String none;
  none.data = "none";
  current_node_pub_.publish(none);
  published_node_ = none.data;
  ROS_INFO("%s: serving %s/navigate, %s/train, %s/plan; path on %s; follower status from %s", kNode,
           pnh_.getNamespace().c_str(), pnh_.getNamespace().c_str(), pnh_.getNamespace().c_str(),
           path_pub_.getTopic().c_str(), status_sub_.getTopic().c_str());
}

std::shared_ptr<const RoutePlanner> DqnPlannerRos::served() const
{
  std::lock_guard<std::mutex> lock(served_mutex_);
  return served_;
}

bool DqnPlannerRos::robotPose(double& x, double& y, double* yaw)
{
  try
  {
    const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(global_frame_, base_frame_, ros::Time(0));
    x = t.transform.translation.x;
    y = t.transform.translation.y;
    if (yaw)
      *yaw = yawOf(t.transform.rotation);
    return std::isfinite(x) && std::isfinite(y);
  }
  catch (const tf2::TransformException&)
  {
    return false;
  }
}

nav_msgs::Path DqnPlannerRos::toPath(const TopoMap& map, const PlannedRoute& route, const ros::Time& stamp) const
{
  nav_msgs::Path path;
  path.header.frame_id = map.frameId();
  path.header.stamp = stamp;
  const auto& pts = route.poses;
  for (size_t i = 0; i < pts.size(); ++i)
  {
    // Each pose faces along the segment that reaches it (the first along the segment that leaves it).
    double yaw = 0.0;
    if (i > 0)
      yaw = std::atan2(pts[i].y - pts[i - 1].y, pts[i].x - pts[i - 1].x);
    else if (pts.size() > 1)
      yaw = std::atan2(pts[1].y - pts[0].y, pts[1].x - pts[0].x);
    geometry_msgs::PoseStamped ps;
    ps.header = path.header;
    ps.pose.position.x = pts[i].x;
    ps.pose.position.y = pts[i].y;
    ps.pose.orientation = quaternionOfYaw(yaw);
    path.poses.push_back(ps);
  }
  return path;
}

void DqnPlannerRos::publishPath(const nav_msgs::Path& path)
{
  path_pub_.publish(path);
}

ros::Time DqnPlannerRos::nextPathStamp()
{
  // Every path gets a stamp of its own: the follower's status names the path it is about by it.
  ros::Time stamp = ros::Time::now();
  if (stamp <= last_path_stamp_)
    stamp = last_path_stamp_ + ros::Duration(0, 1);
  last_path_stamp_ = stamp;
  return stamp;
}

void DqnPlannerRos::stopRobot()
{
  nav_msgs::Path empty;
  empty.header.frame_id = global_frame_;
  empty.header.stamp = nextPathStamp();
  publishPath(empty);
}

// ---- navigate -------------------------------------------------------------------------------------------------

// The feedback status of a detour (planner_blocked.cpp): why the goal waits, and the relearn's progress.
std::string DqnPlannerRos::detourStatus() const
{
  const std::string wait = detour_.back ? "waiting at " + detour_.node + "; " : std::string();
  return (detour_.held ? "held: the route crosses blocked " : "blocked ") + detour_.edge + "; " + wait + relearnStatus();
}

void DqnPlannerRos::onNavigateGoal()
{
  const bool was_driving = drive_.active;
  Drive previous = std::move(drive_);
  drive_ = Drive();
  const Detour held = detour_;  // a goal held for a relearn is replaced (holdForBlocked may hold this one instead)
  detour_ = Detour();
  const NavigateGoalConstPtr goal = nav_server_->acceptNewGoal();
  const auto planner = served();
  if (was_driving)
    goals_->noteDriveEnded(true, "preempted by a new goal");  // where the robot left the old route
  // The robot's node, the way back to the node it left, or the nearest node it can reach (planner_goals.h).
  PlannerGoals::GoalPlan plan = goals_->plan(*goal, *planner, last_node_, retrace_, node_tolerance_);
  PlannedRoute& route = plan.route;
  const bool retracing = plan.retracing;
  NavigateResult result;
  result.message = route.message;
  if (!route.success)
  {
    if (was_driving)
      stopRobot();  // the goal it replaced is over; this one is never driven
    ROS_WARN("%s: navigate to '%s' refused: %s", kNode, goal->use_pose ? "a pose" : printable(goal->goal).c_str(),
             printable(route.message, 2000).c_str());
    goals_->noteRefused(route.message);
    nav_server_->setAborted(result, route.message);
    publishMarkers();
    return;
  }
  const std::string goal_name = goal->use_pose ? planner->map().stateName(route.node_path.back()) : goal->goal;
  if (blockages_ && holdForBlocked(goal_name, route, plan.end, *planner, std::move(previous), held, result))
    return;
  result.node_path = stateNames(planner->map(), route.node_path);
  if (route.node_path.size() == 1)
  {
    if (was_driving)
      stopRobot();
    result.success = true;
    nav_server_->setSucceeded(result, route.message);
    return;
  }
  const ros::Time stamp = nextPathStamp();
  drive_.active = true;
  drive_.retracing = retracing;
  drive_.route = route;
  drive_.planner = planner;
  drive_.path = toPath(planner->map(), route, stamp);
  drive_.end = plan.end;
  if (plan.end.final_yaw)
    PlannerGoals::setFinalYaw(drive_.path, plan.end.yaw);
  drive_.sent = ros::Time::now();
  drive_.sent_wall = ros::WallTime::now();
  publishPath(drive_.path);
  ROS_INFO("%s: navigate to %s: %s", kNode, goal->use_pose ? "a pose" : printable(goal->goal).c_str(),
           printable(route.message, 2000).c_str());
  NavigateFeedback fb;
  fb.current_node = result.node_path.front();
  fb.next_node = result.node_path[1];
  fb.progress = 0.0f;
  nav_server_->publishFeedback(fb);
  publishMarkers();
}

void DqnPlannerRos::onNavigatePreempt()
{
  if (nav_server_->isNewGoalAvailable())
    return;  // the new goal's path replaces this one without a stop in between
  if (drive_.active)
  {
    stopRobot();
    ROS_INFO("%s: navigate goal cancelled: sent the follower an empty path", kNode);
  }
  NavigateResult result;
  result.message = goals_->withHoldReason("cancelled: the robot was stopped");
  if (detour_.active)
    result.message += " (it was waiting for the relearn without blocked " + detour_.edge + ")";
  detour_ = Detour();
  goals_->noteDriveEnded(true, result.message);
  if (drive_.active)
  {
    result.node_path = stateNames(drive_.planner->map(), drive_.route.node_path);
    result.path = drive_.path;
  }
  drive_ = Drive();
  nav_server_->setPreempted(result, result.message);
  publishMarkers();
}

void DqnPlannerRos::endDrive(bool success, const std::string& message)
{
  NavigateResult result;
  result.success = success;
  result.message = success ? message : goals_->withHoldReason(message);
  goals_->noteDriveEnded(success, result.message);
  result.node_path = stateNames(drive_.planner->map(), drive_.route.node_path);
  result.path = drive_.path;
  drive_ = Drive();
  if (success)
    nav_server_->setSucceeded(result, message);
  else
  {
    ROS_WARN("%s: navigate aborted: %s", kNode, result.message.c_str());
    nav_server_->setAborted(result, result.message);
  }
  publishMarkers();
}

void DqnPlannerRos::onFollowerStatus(const FollowerStatus::ConstPtr& msg)
{
  if (!drive_.active || !nav_server_->isActive() || msg->path_stamp != drive_.path.header.stamp)
    return;
  drive_.status_seen = true;
  drive_.target = msg->target_index;
  if (!std::isnan(msg->obstacle_range))
    drive_.obstacle_range = msg->obstacle_range;
  // Also on each status (sim time), not only on the wall timer: in lockstep the robot can pass a node between two
  // ticks of it. The one pose serves the feedback below too.
  double x = 0.0, y = 0.0;
  const bool pose_known = robotPose(x, y);
  updateCurrentNode(pose_known, x, y);
  goals_->noteFollowerStatus(*msg);
  const TopoMap& map = drive_.planner->map();
  const PlannedRoute& route = drive_.route;
  const size_t target = std::min<size_t>(msg->target_index, route.pose_leg.size() - 1);
  const size_t leg = std::max<size_t>(1, route.pose_leg[target]);
  const std::string prev = map.stateName(route.node_path[leg - 1]);
  const std::string next = map.stateName(route.node_path[leg]);
  last_node_ = prev;  // the robot has passed the node before the leg it drives
  // The way back to it, should the drive end here; on a drive back, the rest of that way.
  if (drive_.retracing)
    retrace_.assign(route.poses.begin() + std::min<size_t>(msg->target_index, route.poses.size()), route.poses.end());
  else
  {
    retrace_ = retraceToLastNode(route, msg->target_index);
    retrace_toward_ = next;
  }
  switch (msg->state)
  {
    case FollowerStatus::FOLLOWING:
    {
      NavigateFeedback fb;
      const int at = pose_known ? nearestNode(map, x, y, node_tolerance_) : -1;
      fb.current_node = at >= 0 ? map.stateName(at) : prev;
      fb.next_node = next;
      const double total = pathLength(route.poses);
      fb.progress = static_cast<float>(
          total > 0 ? std::min(1.0, std::max(0.0, 1.0 - msg->distance_remaining / total)) : 0.0);
      if (detour_.active)
        fb.status = detourStatus();
      else if (!msg->stop_reason.empty())
        fb.status = "the follower holds the robot: " + msg->stop_reason;
      nav_server_->publishFeedback(fb);
      break;
    }
    case FollowerStatus::ARRIVED:
      last_node_ = map.stateName(route.node_path.back());
      retrace_.clear();
      if (detour_.active)
      {
        // Back at the blocked edge's first node: the goal waits there for the relearn (continueDetour).
        detour_.back = true;
        drive_.active = false;
        continueDetour();
        break;
      }
      endDrive(true, "arrived at " + last_node_ + " (" + (drive_.detour.empty() ? route.message : drive_.detour) +
                         ")");
      break;
    case FollowerStatus::BLOCKED:
      if (!onBlocked(*msg, prev, next))
        endDrive(false, "blocked between " + prev + " and " + next + ": " + msg->message);
      break;
    default:
      endDrive(false, "the path follower dropped the path: " + msg->message);
      break;
  }
}

void DqnPlannerRos::onClickedGoal(const geometry_msgs::PoseStamped::ConstPtr& msg)
{
  // A pose goal (planner_goals.h): transformed into the map frame by tf2 when the goal is planned, then its nearest
  // node, the pose itself where a straight drive to it is clear, and its yaw.
  NavigateGoal goal;
  goal.use_pose = true;
  goal.pose = *msg;
  ROS_INFO("%s: clicked (%.2f, %.2f) in %s: a pose goal", kNode, msg->pose.position.x, msg->pose.position.y,
           msg->header.frame_id.empty() ? "the map frame" : printable(msg->header.frame_id).c_str());
  self_client_->sendGoal(goal);
}

bool DqnPlannerRos::onPlan(Plan::Request& req, Plan::Response& res)
{
  const auto planner = served();
  NavigateGoal goal;
  goal.goal = req.goal;
  goal.start = req.start;
  // From the named start as it is; with none, from where the robot is (planner_goals.h), as a drive would go.
  const PlannedRoute route = goals_->plan(goal, *planner, last_node_, retrace_, node_tolerance_, false).route;
  res.success = route.success;
  res.message = route.message;
  if (route.success)
  {
    res.node_path = stateNames(planner->map(), route.node_path);
    res.path = toPath(planner->map(), route, ros::Time::now());
  }
  return true;
}

// ---- diagnostics (rules in docs/ros_api.md) ---------------------------------------------------------------------

PlannerHealth DqnPlannerRos::health()
{
  PlannerHealth h;
  h.served = served();
  h.training = train_thread_.joinable();
  if (train_shared_)
  {
    std::lock_guard<std::mutex> lock(train_shared_->mutex);
    if (h.training)
    {
      h.episode = train_shared_->progress.episode;
      h.episodes = train_shared_->progress.episodes;
      h.train_test_success = train_shared_->progress.test_success_rate;
    }
    else if (train_shared_->done)
    {
      // The job has been joined (finishTrainJob): its outcome stays until the next job starts.
      h.has_last_job = true;
      const bool cancelled = train_cancel_ && train_cancel_->load();
      h.last_job_ok = train_shared_->result.success || cancelled;
      h.last_job_message = cancelled ? std::string("cancelled") : train_shared_->result.message;
    }
  }
  Point2 robot;
  h.has_pose = goals_->robotPose(robot, h.tf_age, h.tf_error);
  if (h.has_pose && h.served)
  {
    const TopoMap& map = h.served->map();
    const int at = nearestNode(map, robot.x, robot.y, node_tolerance_);
    const int nearest = nearestNode(map, robot.x, robot.y, 1e18);
    h.node = at >= 0 ? map.stateName(at) : "";
    if (nearest >= 0)
    {
      h.nearest = map.stateName(nearest);
      h.nearest_distance = std::hypot(map.node(nearest).x - robot.x, map.node(nearest).y - robot.y);
    }
  }
  h.driving = drive_.active;
  h.hold_reason = drive_.active ? goals_->holdReason() : std::string();
  h.last_outcome = goals_->lastOutcome();
  h.last_outcome_ok = goals_->lastOutcomeOk();
  if (blockages_)
    for (const Blockage& b : blockages_->list())
    {
      ++h.blocked_count;
      h.blocked_detail += (h.blocked_detail.empty() ? "" : ", ") + b.label() + " (" + toString(b.state) + ")";
    }
  return h;
}

// ---- timer: follower watchdog, current node, train job --------------------------------------------------------

void DqnPlannerRos::onTimer()
{
  finishTrainJob();
  finishRelearn();
  startRelearn();
  continueDetour();
  diagnostics_->update();
  // Silence for follower_timeout of sim time *and* of wall time: in lockstep at a high real-time factor, 5 s of sim
  // time can pass while a busy machine delivers the path (a fraction of a wall second), which is no silence.
  if (drive_.active && !drive_.status_seen && nav_server_->isActive() &&
      (ros::Time::now() - drive_.sent).toSec() > follower_timeout_ &&
      (ros::WallTime::now() - drive_.sent_wall).toSec() > follower_timeout_)
    endDrive(false, "no path follower answered on " + status_sub_.getTopic() + " within " +
                        std::to_string(follower_timeout_) + " s");
  updateCurrentNode();
}

void DqnPlannerRos::updateCurrentNode()
{
  double x = 0.0, y = 0.0;
  const bool known = robotPose(x, y);
  updateCurrentNode(known, x, y);
}

void DqnPlannerRos::updateCurrentNode(bool pose_known, double x, double y)
{
  const auto planner = served();
  std::string name = "none";
  if (pose_known)
  {
    const int s = nearestNode(planner->map(), x, y, node_tolerance_);
    if (s >= 0)
    {
      name = planner->map().stateName(s);
      last_node_ = name;
    }
  }
  if (name != published_node_)
  {
    std_msgs::String msg;
    msg.data = name;
    current_node_pub_.publish(msg);
    published_node_ = name;
  }
}

void DqnPlannerRos::publishServed()
{
  std_msgs::String msg;
  msg.data = served()->map().source();
  served_pub_.publish(msg);
}

}  // namespace lifelong_nav
