/// @file planner_service.h
/// What the planner node does, without ROS (docs/ros_api.md): routes for navigate and plan requests by node name,
/// the robot's node from its pose, training and transfer jobs of bounded size that end with a swap only when the new
/// model reaches the swap floor (swapFloor), and the record of what is served so that a restarted node of the same
/// launch serves it again.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/planner.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// A navigate or plan request.
struct RouteRequest
{
  std::string goal;      ///< any node: a destination, Home or a waypoint (waypointRoute, goal_routes.h)
  std::string start;     ///< a node name; empty: `robot_state`
  int robot_state = -1;  ///< the robot's node (nearest within tolerance, else the last one reached); -1: unknown
  /// A route to drive (navigate): when a named start is not the robot's node, the robot first goes there along the
  /// tree. A plan request leaves it false and routes from the named start as it is.
  bool from_robot = false;
};

/// A route ready to drive, or why there is none.
struct PlannedRoute
{
  bool success = false;
  std::string message;
  std::vector<int> node_path;      ///< states from the start to the goal
  std::vector<Point2> poses;       ///< routePoses() of node_path, map frame, metres
  std::vector<size_t> pose_leg;    ///< per pose: the index in node_path of the node that pose leads to
  bool by_parent_chain = false;    ///< the route to Home, which needs no learning
};

/// The model's greedy route (RoutePlanner::route) between the named nodes, or the parent chain when the goal is Home
/// (preceded, for `from_robot`, by the tree path from the robot's node to a named start that differs from it).
/// A waypoint goal is routed by waypointRoute (goal_routes.h).
/// Refused with a message naming the culprit: an unknown goal or start, U as the goal, an unknown robot
/// node, a route that loops, reaches U or runs past |S| steps (never driven). Never throws for a bad request.
PlannedRoute planRoute(const RoutePlanner& planner, const RouteRequest& request);

/// The way back for a robot stopped on `route` while it headed for pose `target` (a cancel, a preemption, a block):
/// the poses of that leg it has already passed, in reverse order, ending at the pose of the node it last passed
/// (node_path[pose_leg[target] - 1]). Driving them retraces what was driven, so it needs no free-space check. Empty
/// when `target` is 0 or out of range.
std::vector<Point2> retraceToLastNode(const PlannedRoute& route, size_t target);

/// The node whose pose is nearest to (x, y) when it is within `tolerance` metres, else -1.
int nearestNode(const TopoMap& map, double x, double y, double tolerance);
/// The destination nearest to (x, y), at any distance (a goal clicked on a floor plan).
int nearestDestination(const TopoMap& map, double x, double y);

/// Testing success of the served model on `map`: its own test when `map` is the map it serves, else its greedy
/// routes played on `map` node by name (sourceSuccessOnTarget, transfer.h).
double successOnMap(const RoutePlanner& served, const TopoMap& map);

/// Bounded work (docs/ros_api.md): a train goal's map may have at most this many nodes, and a test evaluation of it
/// at most kMaxTrainEvalSteps rollout steps in the worst case ((1 + |G|)·|G| pairs of up to |S| steps each: it grows
/// with |nodes|³). A larger map is refused before anything is allocated or trained.
constexpr int kMaxTrainNodes = 1200;
/// Bounded work: the worst-case rollout steps of one test evaluation, (1 + |G|)·|G|·|S|. The largest shipped map,
/// lifelong/hospital_2_wing, needs 64 416.
constexpr double kMaxTrainEvalSteps = 250000.0;
/// (1 + |G|)·|G|·|S| of `map`: the most rollout steps one test evaluation can take.
double evaluationSteps(const TopoMap& map);
/// Bounded work: a train job's estimated memory (estimateTrainingMemory) may be at most this, and at most what the
/// machine has free (freeMemoryBytes); the planner node's ~train_memory_limit_mb sets it.
constexpr double kDefaultTrainMemoryBytes = 2e9;
/// The most a job may train: a larger request is refused rather than taken as another number.
constexpr int64_t kMaxTrainEpisodes = 10000000;

/// Swap rule (docs/ros_api.md): the test success a new model on `target` must reach to be served. On the served
/// model's own map (`same_map`) it is the served model's success there (a retrain swaps when it tests at least as
/// well). On another map it is also at least the served model's own success on its own map, capped at
/// kSwapFloorCap: a model that the served one's low score on an unrelated map would let through is not served.
constexpr double kSwapFloorCap = 0.99;
double swapFloor(bool same_map, double served_on_target, double served_own);

/// The robot's node name once `next` replaces `previous` as the served map: the node of `next` nearest to the robot's
/// pose within `tolerance` m when the pose is known (`pose` non-null); else `last_node` when `next` has a node of that
/// name within `tolerance` of where `previous` had it; else "" (unknown: a navigate goal then needs a start).
std::string nodeAfterSwap(const TopoMap& previous, const TopoMap& next, const std::string& last_node,
                          const Point2* pose, double tolerance);

/// A training or transfer job of the planner node's `train` action.
struct TrainJob
{
  std::string map_path;     ///< the map to train for (a resolved, checked path)
  std::string profile = kServedProfile;
  int64_t episodes = 0;     ///< 0: the profile's; at most kMaxTrainEpisodes
  std::string variant;      ///< "" or "none": from scratch; otherwise a transfer from the served model
  uint64_t seed = 0;
  ConfigOverrides options;  ///< training and transfer options (configOptions(), transferOptions())
  std::string output_dir;   ///< existing folder for model.model, episodes.csv, evaluations.csv
  int max_nodes = kMaxTrainNodes;                     ///< larger maps are refused up front
  double max_eval_steps = kMaxTrainEvalSteps;         ///< maps whose evaluationSteps() exceed it are refused up front
  double memory_limit_bytes = kDefaultTrainMemoryBytes;  ///< the estimate's cap (besides the free memory)
};

/// Progress of a job, every `TrainJobCallbacks::every` episodes.
struct TrainProgress
{
  int episode = 0;
  int episodes = 0;  ///< the run's cap
  double epsilon = 0.0;
  double beta = 0.0;
  double moving_success = 0.0;       ///< over the last 100 episodes
  double test_success_rate = -1.0;   ///< at the last evaluation, -1 before the first
};

struct TrainJobCallbacks
{
  int every = 50;                                   ///< episodes between progress calls
  std::function<void(const TrainProgress&)> progress;
  std::function<bool()> should_stop;                ///< polled after every episode: a cancelled goal
};

struct TrainJobResult
{
  bool success = false;  ///< the job ran to its end (not cancelled, no error)
  std::string message;
  double test_success_rate = 0.0;
  double optimal_path_rate = 0.0;
  double served_success_rate = 0.0;  ///< of the model served before, on the same map
  double swap_floor = 0.0;           ///< swapFloor() of this job
  double beta0 = 0.0;                ///< of the transfer; 0 when training from scratch
  bool swap = false;                 ///< test_success_rate >= swap_floor: serve it
  std::string model_path, episodes_csv, evaluations_csv;
  std::shared_ptr<const RoutePlanner> planner;  ///< the new model on its map (set when the job ran to its end)
};

/// Train (or transfer-train from `served`) as `job` says, write the model and the logs atomically into
/// job.output_dir, and compare with the served model. Errors (bad map, option or value) end in success = false with
/// a message; a cancelled job writes nothing and returns success = false.
TrainJobResult runTrainJob(const TrainJob& job, const std::shared_ptr<const RoutePlanner>& served,
                           const TrainJobCallbacks& callbacks);

/// Resolve a map named by a request: a bare name ("house_obstacle") is `maps_dir`/name.yaml; a relative path without
/// ".." is under `maps_dir`; an absolute path must lie in `maps_dir` or one of `extra_dirs`. The file must be a regular
/// file. Throws ArgumentError naming the request otherwise; nothing outside those folders is ever opened.
std::string resolveMapName(const std::string& name, const std::string& maps_dir,
                           const std::vector<std::string>& extra_dirs = {});

/// What a planner node serves, as recorded for its own restart.
struct ServedRecord
{
  std::string run;         ///< the launch it belongs to (/run_id)
  std::string map_path;
  std::string model_path;
  std::string launch_map;    ///< the node's ~map when the record was written
  std::string launch_model;  ///< the node's ~model when the record was written
};
/// Restore rule (docs/ros_api.md): a node restores `record` only when it belongs to the same roscore run and the same
/// launch map and model; a roslaunch of another map against the same roscore keeps /run_id but not ~map.
bool recordRestores(const ServedRecord& record, const std::string& run, const std::string& launch_map,
                    const std::string& launch_model);
/// Write `record` to `path` atomically. Throws ArgumentError naming the path.
void writeServedRecord(const std::string& path, const ServedRecord& record);
/// Read a record; false when there is none or it cannot be read (then nothing is restored).
bool readServedRecord(const std::string& path, ServedRecord& record);
}  // namespace lifelong_nav
