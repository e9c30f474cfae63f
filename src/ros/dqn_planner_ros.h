/// @file dqn_planner_ros.h
/// ROS wrapper of the planner service (planner_service.h): serves a trained model on a topological map
/// (docs/ros_api.md). Actions ~navigate (lifelong_nav/Navigate: drive to a node through the path follower) and
/// ~train (lifelong_nav/Train: train or transfer-train on a background thread, swap when the new model reaches the
/// swap floor); service ~plan (lifelong_nav/Plan); latched ~path (nav_msgs/Path, for the follower), ~current_node
/// (std_msgs/String), ~served_map (std_msgs/String: the served map file) and ~topo_markers
/// (visualization_msgs/MarkerArray); subscribes the follower's status and
/// move_base_simple/goal (a pose clicked in rviz, in any tf frame, becomes a pose goal: planner_goals.h), the scan
/// and `map` (the occupancy grid) for the straight drive onto the graph of a robot that is off it; publishes
/// /diagnostics (planner_diagnostics.h).
#pragma once

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <geometry_msgs/PoseStamped.h>
#include <lifelong_nav/BlockedEdges.h>
#include <lifelong_nav/FollowerStatus.h>
#include <lifelong_nav/Reopen.h>
#include <lifelong_nav/NavigateAction.h>
#include <lifelong_nav/Plan.h>
#include <lifelong_nav/TrainAction.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lifelong_nav/blockages.h"
#include "lifelong_nav/planner_service.h"
#include "planner_diagnostics.h"
#include "planner_goals.h"

namespace lifelong_nav
{
class DqnPlannerRos
{
public:
  /// `nh` for the follower's topics and move_base_simple/goal, `pnh` (~) for parameters, actions, service, topics.
  DqnPlannerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);
  ~DqnPlannerRos();

  /// Read the parameters once, load (or train) the served model and start serving. Logs and returns false on error.
  bool init();

private:
  /// The goal being driven.
  struct Drive
  {
    bool active = false;
    PlannedRoute route;
    std::shared_ptr<const RoutePlanner> planner;  ///< the model (and map) the route came from
    nav_msgs::Path path;
    ros::Time sent;
    ros::WallTime sent_wall;  ///< the follower timeout counts both clocks (sim time can run far ahead of wall time)
    bool status_seen = false;
    bool retracing = false;  ///< the drive back to the node the robot had left (route: that node twice)
    std::string detour;      ///< the detour's account for the result ("by the detour around blocked V1-V2 ...")
    size_t target = 0;       ///< the pose the follower last said it drives to
    PlannerGoals::GoalEnd end;  ///< how the goal ends beyond its node (a pose, a final yaw)
    /// m, the follower's last obstacle range from a scan it read (its status says NaN when the scan is stale): what a
    /// blockage found by "no progress" records as the range seen.
    double obstacle_range = std::numeric_limits<double>::quiet_NaN();
  };

  /// A navigate goal held while the map without a blocked corridor is learned (planner_blocked.cpp): the robot
  /// drives back to `node`, the blocked edge's first node, and goes on by the relearned model from there.
  struct Detour
  {
    bool active = false;
    std::string goal;          ///< the goal's node name
    std::string node;          ///< the node the robot goes back to and routes from
    bool back = false;         ///< the robot is at `node` (the drive back has ended, or was not needed)
    bool held = false;         ///< a goal sent during the relearn whose route crosses `edge` (holdForBlocked)
    std::string edge;          ///< the blocked edge's label, "V1-V2"
    ros::WallTime blocked_wall;  ///< when it was found (the detour's latency is logged from it)
    uint32_t reported_episode = 0;  ///< the training episode its feedback last named
    PlannerGoals::GoalEnd end;      ///< how the goal ends beyond its node: the detour ends the same way
  };

  /// An update_map call of a relearn, made on its own thread (the transfer it starts runs on this node's train
  /// action, which the callback thread must stay free to serve).
  struct RelearnCall
  {
    std::mutex mutex;
    bool done = false;
    bool success = false;
    bool swapped = false;
    std::string message;
  };

  /// A train job's outcome or progress, handed from its thread to the callback thread.
  struct TrainShared
  {
    std::mutex mutex;
    bool has_progress = false;
    TrainProgress progress;
    bool done = false;
    TrainJobResult result;
  };

  bool readParameters();
  bool loadOrTrain();
  // loadOrTrain's steps (planner_train.cpp); what they throw ends the start-up with its message.
  bool restoreServed();
  std::shared_ptr<const TopoMap> loadLaunchMap() const;
  bool launchModelNamed() const;
  void loadLaunchModel(const std::shared_ptr<const TopoMap>& map);
  void trainAtStart(const std::shared_ptr<const TopoMap>& map);
  void advertise();

  void onNavigateGoal();
  void onNavigatePreempt();
  void onFollowerStatus(const FollowerStatus::ConstPtr& msg);
  void onClickedGoal(const geometry_msgs::PoseStamped::ConstPtr& msg);
  bool onPlan(Plan::Request& req, Plan::Response& res);
  void onTrainGoal();
  void onTrainPreempt();
  void onTimer();

  // Blocked corridors (planner_blocked.cpp; docs/lifelong.md, "Blocked corridors").
  /// The follower reported BLOCKED on the leg prev → next: record the edge and drive back to relearn it, or
  /// return false (the goal then aborts as before).
  bool onBlocked(const FollowerStatus& msg, const std::string& prev, const std::string& next);
  // onBlocked's steps: the blockage into the list (nullptr: not an edge), the goal ended where nothing goes round
  // it, the way back to the corridor's first node and the drive along it.
  const Blockage* recordBlockage(const FollowerStatus& msg, const std::string& from, const std::string& to);
  bool endWithoutDetour(const Blockage& listed, const FollowerStatus& msg, const std::string& from,
                        const std::string& to, const std::string& goal_name);
  std::vector<Point2> wayBack(const std::string& from, const std::string& to, bool retracing);
  void driveBack(const std::string& from, const std::string& edge, const std::vector<Point2>& back);
  /// A route of a navigate goal crosses a blocked edge: hold the goal for the relearn or refuse it (true), or
  /// drive it (false). `previous` is the drive the goal replaced (a drive back goes on while the goal waits).
  bool holdForBlocked(const std::string& goal, const PlannedRoute& route, const PlannerGoals::GoalEnd& end,
                      const RoutePlanner& planner, Drive previous, const Detour& held, NavigateResult& result);
  void startRelearn();
  void finishRelearn();
  void continueDetour();
  void restoreBlocked();  ///< at start-up after a respawn: the blocked edges of blocked_record_
  void saveBlocked();     ///< blocked_record_ after each change of the list (removed when it is empty)
  void reportWaiting();  ///< the feedback of a goal waiting at the node for the relearn: the training's progress
  void driveDetour(const std::shared_ptr<const RoutePlanner>& planner, const PlannedRoute& route);
  void abortDetour(const std::string& message);
  void afterSwap();
  bool onReopen(Reopen::Request& req, Reopen::Response& res);
  void publishBlocked();
  void addBlockedMarkers(visualization_msgs::MarkerArray& array) const;
  std::string relearnStatus() const;
  /// The status of every feedback of a detour: why the goal waits (held, or blocked on the way) and the relearn's.
  /// Each feedback says it, so a client that missed the first still reads why its goal waits.
  std::string detourStatus() const;
  ros::Time nextPathStamp();

  void startTrainJob(const TrainGoalConstPtr& goal);
  void finishTrainJob();
  bool swapIn(const TrainJobResult& result, std::string& problem);

  std::shared_ptr<const RoutePlanner> served() const;
  bool robotPose(double& x, double& y, double* yaw = nullptr);
  nav_msgs::Path toPath(const TopoMap& map, const PlannedRoute& route, const ros::Time& stamp) const;
  void publishPath(const nav_msgs::Path& path);
  void stopRobot();
  void endDrive(bool success, const std::string& message);
  void publishMarkers();
  void publishServed();
  /// What /diagnostics reports (planner_diagnostics.h).
  PlannerHealth health();
  void updateCurrentNode();
  void updateCurrentNode(bool pose_known, double x, double y);  ///< with the robot's pose looked up already

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  /// Goals beyond "a destination from the robot's node": off the graph, poses, waypoints, final yaw (planner_goals.h).
  std::unique_ptr<PlannerGoals> goals_;
  std::unique_ptr<PlannerDiagnostics> diagnostics_;  ///< /diagnostics (planner_diagnostics.h)
  double tf_max_age_ = 1.0;  ///< s, an older robot transform is a WARN on /diagnostics

  // Parameters (config/dqn_planner.yaml has every default with its unit).
  std::string launch_model_;  ///< ~model as launched (model_path_ becomes the start-up training's output)
  std::string map_path_, model_path_, model_out_, profile_, train_dir_, maps_dir_, record_path_, run_id_;
  std::string blocked_record_;  ///< ~train_dir/blocked.yaml: the blocked edges, kept for a respawned planner
  bool restored_ = false;       ///< the served model was restored from record_path_ (a respawn in the same launch)
  std::vector<std::string> extra_map_dirs_;
  std::string global_frame_ = "map", base_frame_ = "base_footprint", status_topic_;
  int seed_ = 0, train_feedback_every_ = 50, train_nice_ = 10;
  double train_memory_limit_mb_ = kDefaultTrainMemoryBytes / 1e6;  ///< MB, the estimate's cap of a train goal
  double node_tolerance_ = 0.3, follower_timeout_ = 5.0, timer_rate_ = 10.0, marker_scale_ = 1.0;

  mutable std::mutex served_mutex_;  ///< guards served_ (swapped by the callback thread, read by every handler)
  std::shared_ptr<const RoutePlanner> served_;

  std::unique_ptr<actionlib::SimpleActionServer<NavigateAction>> nav_server_;
  std::unique_ptr<actionlib::SimpleActionServer<TrainAction>> train_server_;
  std::unique_ptr<actionlib::SimpleActionClient<NavigateAction>> self_client_;
  ros::ServiceServer plan_srv_;
  ros::Publisher path_pub_, current_node_pub_, markers_pub_, served_pub_, blocked_pub_;
  ros::ServiceServer reopen_srv_;
  ros::Subscriber status_sub_, clicked_sub_;
  ros::WallTimer timer_;

  Drive drive_;
  std::string last_node_ = "Home";  ///< the last node the robot was at (Home after start-up)
  /// The way back to last_node_ along what the robot last drove (retraceToLastNode), kept when a drive ends off a
  /// node (cancelled, preempted, blocked), so that a goal of that node drives back to it instead of "already at".
  std::vector<Point2> retrace_;
  std::string published_node_;
  ros::Time last_path_stamp_;

  std::thread train_thread_;
  std::shared_ptr<TrainShared> train_shared_;
  std::shared_ptr<std::atomic<bool>> train_cancel_;
  TrainGoalConstPtr pending_train_;  ///< accepted while a preempted job was still stopping
  std::string train_output_dir_;     ///< the running job's folder, removed when the job writes nothing
  int train_jobs_ = 0;
  TrainFeedback last_train_feedback_;  ///< the running job's latest progress (a held goal's feedback names it)

  // Blocked corridors (planner_blocked.cpp).
  std::string on_blocked_ = "relearn";  ///< ~on_blocked: relearn | abort
  std::string update_map_service_ = "/transfer_manager/update_map";
  std::unique_ptr<Blockages> blockages_;  ///< null while nothing is blocked
  Detour detour_;
  std::string retrace_toward_;            ///< the node the robot was heading to when retrace_ was taken
  std::thread relearn_thread_;
  std::shared_ptr<RelearnCall> relearn_call_;
  std::vector<std::string> relearn_labels_;  ///< the cuts the running (or last) relearn learns
  std::string relearn_fingerprint_;          ///< its map's fingerprint
  std::string relearn_change_;               ///< what changed since, for the record ("blocked V1-V2")
  std::string failed_fingerprint_;           ///< a target whose relearn failed: not retried until the cuts change
};
}  // namespace lifelong_nav
