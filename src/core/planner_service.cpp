#include "lifelong_nav/planner_service.h"

#include <sys/stat.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/goal_routes.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/training.h"
#include "lifelong_nav/training_log.h"
#include "lifelong_nav/training_memory.h"
#include "lifelong_nav/transfer.h"
#include "lifelong_nav/transfer_trainer.h"

namespace lifelong_nav
{
namespace
{
std::string joined(const TopoMap& map, const std::vector<int>& path)
{
  std::string s;
  for (const std::string& n : stateNames(map, path))
    s += (s.empty() ? "" : " ") + n;
  return s;
}

PlannedRoute refused(const std::string& message)
{
  PlannedRoute r;
  r.message = message;
  return r;
}

/// A node of the request by name: U and unknown names are refused.
int namedNode(const TopoMap& map, const std::string& name, const char* role, std::string& error)
{
  const int s = map.find(name);
  if (name == "U" || s == map.unknownState())
    error = std::string(role) + " 'U' is the virtual unknown state of the MDP, not a place of map " + map.name();
  else if (s < 0)
    error = std::string("unknown ") + role + " '" + name + "': map " + map.name() + " has no such node";
  return error.empty() ? s : -1;
}
}  // namespace

PlannedRoute planRoute(const RoutePlanner& planner, const RouteRequest& request)
{
  const TopoMap& map = planner.map();
  std::string error;
  const int goal = namedNode(map, request.goal, "goal", error);
  if (goal < 0)
    return refused(request.goal.empty() ? "empty goal: name a node of map " + map.name() + " (a destination, Home or a waypoint)" : error);
  const bool home = goal == map.home();
  const bool waypoint = !home && map.goalIndex(goal) < 0;  // routed by waypointRoute (goal_routes.h)
  int start = request.robot_state;
  if (!request.start.empty())
    start = namedNode(map, request.start, "start", error);
  if (start < 0 || start >= map.numNodes())
    return refused(!error.empty() ? error
                                  : "the robot's node is unknown (no pose within the node tolerance and no node "
                                    "reached yet): give a start");

  PlannedRoute r;
  if (start == goal)
  {
    r.node_path = { start };
    r.message = "already at " + map.stateName(goal);
  }
  else if (home)
  {
    r.node_path = map.isGraph() ? planner.distances().path(start, map.home()) : pathToHome(map, start);
    r.by_parent_chain = true;
    r.message = std::string(map.isGraph() ? "Home by the shortest route" : "Home by the parent chain") +
                " (the one route that needs no learning): " + joined(map, r.node_path);
  }
  else if (waypoint)
  {
    WaypointRoute w = waypointRoute(planner, start, goal);
    r.node_path = std::move(w.node_path);
    r.message = w.message;
  }
  else
  {
    const Rollout ro = planner.route(start, goal);
    const std::string what = "the model's route from " + map.stateName(start) + " to " + map.stateName(goal);
    switch (ro.end)
    {
      case RolloutEnd::Goal:
        r.message = what + ": " + joined(map, ro.path);
        break;
      case RolloutEnd::Loop:
        return refused(what + " loops (" + joined(map, ro.path) + "): not driven");
      case RolloutEnd::Unknown:
        return refused(what + " leaves the map into U after " + std::to_string(ro.steps) + " steps (" +
                       joined(map, ro.path) + "): not driven");
      case RolloutEnd::StepLimit:
      case RolloutEnd::NoAction:
        return refused(what + " runs past |S| = " + std::to_string(map.numStates()) + " steps: not driven");
    }
    r.node_path = ro.path;
  }
  if (request.from_robot && !request.start.empty() && request.robot_state >= 0 &&
      request.robot_state < map.numNodes() && request.robot_state != start)
  {
    // The robot is elsewhere: it drives to the named start by the shortest route first, then the route from there.
    std::vector<int> lead = planner.distances().path(request.robot_state, start);
    r.message = "from " + map.stateName(request.robot_state) + " to the start " + map.stateName(start) +
                " by the shortest route, then " + r.message;
    lead.insert(lead.end(), r.node_path.begin() + 1, r.node_path.end());
    r.node_path = std::move(lead);
  }
  r.poses = routePoses(map, r.node_path, &r.pose_leg);
  r.success = true;
  return r;
}

int nearestNode(const TopoMap& map, double x, double y, double tolerance)
{
  int best = -1;
  double best_d = tolerance;
  for (int s = 0; s < map.numNodes(); ++s)
  {
    const double d = std::hypot(map.node(s).x - x, map.node(s).y - y);
    if (d <= best_d)
    {
      best = s;
      best_d = d;
    }
  }
  return best;
}

std::vector<Point2> retraceToLastNode(const PlannedRoute& route, size_t target)
{
  std::vector<Point2> back;
  if (target == 0 || target >= route.poses.size() || route.pose_leg.size() != route.poses.size())
    return back;
  const size_t leg = route.pose_leg[target];
  for (size_t i = target; i-- > 0;)
  {
    back.push_back(route.poses[i]);
    if (route.pose_leg[i] < leg)
      break;  // the pose of the node before the leg
  }
  return back;
}

int nearestDestination(const TopoMap& map, double x, double y)
{
  int best = -1;
  double best_d = 0.0;
  for (int s : map.goals())
  {
    const double d = std::hypot(map.node(s).x - x, map.node(s).y - y);
    if (best < 0 || d < best_d)
    {
      best = s;
      best_d = d;
    }
  }
  return best;
}

double successOnMap(const RoutePlanner& served, const TopoMap& map)
{
  if (served.map().fingerprint() == map.fingerprint())
    return served.evaluate().testSuccessRate();
  const StateMatching matching(served.map(), map);
  return sourceSuccessOnTarget(map, matching, served.policy(), ActionMapping(served.map(), map));
}

double swapFloor(bool same_map, double served_on_target, double served_own)
{
  if (same_map)
    return served_on_target;
  return std::max(served_on_target, std::min(kSwapFloorCap, served_own));
}

std::string nodeAfterSwap(const TopoMap& previous, const TopoMap& next, const std::string& last_node,
                          const Point2* pose, double tolerance)
{
  if (pose)
  {
    const int s = nearestNode(next, pose->x, pose->y, tolerance);
    if (s >= 0)
      return next.stateName(s);
  }
  const int was = previous.find(last_node);
  const int is = next.find(last_node);
  if (was < 0 || is < 0 || was >= previous.numNodes() || is >= next.numNodes())
    return "";
  const TopoNode& a = previous.node(was);
  const TopoNode& b = next.node(is);
  return std::hypot(a.x - b.x, a.y - b.y) <= tolerance ? last_node : std::string();
}

double evaluationSteps(const TopoMap& map)
{
  const double goals = map.numGoals();
  return (1.0 + goals) * goals * map.numStates();
}

namespace
{
/// Bounded work: a train goal's map is refused before anything is allocated or trained (docs/ros_api.md).
void checkTrainBounds(const TrainJob& job, const TopoMap& map)
{
  if (map.numNodes() > job.max_nodes)
    throw ArgumentError("map '" + map.name() + "' (" + job.map_path + ") has " + std::to_string(map.numNodes()) +
                        " nodes, more than the " + std::to_string(job.max_nodes) +
                        " a train goal may have (its evaluations would not be bounded); train it with the train "
                        "tool");
  if (evaluationSteps(map) > job.max_eval_steps)
  {
    char steps[160];
    std::snprintf(steps, sizeof steps, "%.0f rollout steps in the worst case ((1 + %d goals) x %d goals x %d states)",
                  evaluationSteps(map), map.numGoals(), map.numGoals(), map.numStates());
    throw ArgumentError("map '" + map.name() + "' (" + job.map_path + "): one test evaluation would take up to " +
                        steps + ", more than the " + std::to_string(static_cast<long>(job.max_eval_steps)) +
                        " a train goal may take (its cancel and its time would not be bounded); train it with the "
                        "train tool");
  }
}

/// The training's memory against what is free now (MemAvailable) or the goal's limit, whichever is smaller.
void checkTrainMemory(const TrainJob& job, const TopoMap& map, const DqnConfig& config, bool transfer)
{
  const double free_bytes = freeMemoryBytes();
  const bool free_smaller = free_bytes > 0.0 && free_bytes < job.memory_limit_bytes;
  const TrainingMemory need = estimateTrainingMemory(map, config, transfer ? 1 : 0);
  if (need.total() > (free_smaller ? free_bytes : job.memory_limit_bytes))
  {
    char limit[96];
    std::snprintf(limit, sizeof limit, free_smaller ? "%.2f GB free now (MemAvailable)" :
                                                      "%.2f GB a train goal may use (~train_memory_limit_mb)",
                  (free_smaller ? free_bytes : job.memory_limit_bytes) / 1e9);
    throw ArgumentError("training map '" + map.name() + "' would need at least " + need.describe() +
                        ", more than the " + limit + "; use a smaller replay or hidden");
  }
}

/// What a training or a transfer leaves: the model, its run, its logs and its final evaluation.
struct TrainOutcome
{
  Model model{ ModelInfo(), Mlp(MlpShape{ 1, 1, 1 }) };
  TrainingRun result;
  std::vector<EpisodeRecord> log;
  std::vector<EvalRecord> evals;
  EvaluationResult evaluation;
  double beta0 = 0.0;
};

/// Progress every `callbacks.every` episodes, with the moving success and the last test.
class ProgressReporter
{
public:
  ProgressReporter(const TrainJobCallbacks& callbacks, int episodes) : callbacks_(callbacks), window_(100)
  {
    progress_.episodes = episodes;
  }
  void episode(const EpisodeRecord& r)
  {
    window_.add(r.success);
    progress_.episode = r.episode;
    progress_.epsilon = r.epsilon;
    progress_.beta = r.beta;
    progress_.moving_success = window_.rate();
    if (callbacks_.progress && callbacks_.every > 0 && r.episode % callbacks_.every == 0)
      callbacks_.progress(progress_);
  }
  void evaluation(const EvalRecord& e)
  {
    progress_.test_success_rate = e.test_success_rate;
  }

private:
  const TrainJobCallbacks& callbacks_;
  MovingSuccess window_;
  TrainProgress progress_;
};

TrainOutcome transferFrom(const RoutePlanner& served, const std::shared_ptr<const TopoMap>& map,
                          const DqnConfig& config, const TransferConfig& tc, const TrainJob& job,
                          ProgressReporter& reporter, const TrainJobCallbacks& callbacks)
{
  TransferTrainer trainer(served.map(), served.network(), *map, config, tc, job.seed);
  trainer.setEpisodeCallback([&](const EpisodeRecord& r) { reporter.episode(r); });
  trainer.setEvalCallback([&](const EvalRecord& e) { reporter.evaluation(e); });
  if (callbacks.should_stop)
    trainer.setStopCondition(callbacks.should_stop);
  TransferResult res = trainer.run();
  TrainOutcome o;
  o.beta0 = trainer.beta0();
  o.result = res.train;
  o.log = std::move(res.log);
  o.evals = std::move(res.evals);
  o.evaluation = std::move(res.final_evaluation);
  o.model.network = trainer.agent().network();
  o.model.info = trainedModelInfo(*map, o.model.network, trainer.targetConfig(), job.seed, o.result,
                                  o.evaluation.testSuccessRate());
  return o;
}

TrainOutcome trainFromScratch(const TopoMap& map, const DqnConfig& config, const TrainJob& job,
                              ProgressReporter& reporter, const TrainJobCallbacks& callbacks)
{
  TrainingCallbacks cb;
  cb.on_episode = [&](const EpisodeRecord& r) { reporter.episode(r); };
  cb.on_eval = [&](const EvalRecord& e) { reporter.evaluation(e); };
  cb.should_stop = callbacks.should_stop;
  TrainedModel t = trainModel(map, config, job.seed, cb);
  TrainOutcome o;
  o.result = t.result;
  o.log = o.result.episodes_log;
  o.evals = o.result.evals;
  o.evaluation = std::move(t.evaluation);
  o.model = std::move(t.model);
  return o;
}

/// The model and its two logs into job.output_dir, all three or none (atomic files).
void writeTrainOutputs(const TrainJob& job, const TopoMap& map, const TrainOutcome& o, TrainJobResult& out)
{
  out.model_path = job.output_dir + "/model.model";
  out.episodes_csv = job.output_dir + "/episodes.csv";
  out.evaluations_csv = job.output_dir + "/evaluations.csv";
  AtomicFile episodes_file(out.episodes_csv, "episode log"), evals_file(out.evaluations_csv, "evaluation log"),
      model_file(out.model_path, "model");
  episodes_file.write(episodeCsv(map, o.log));
  evals_file.write(evaluationCsv(o.evals));
  model_file.write(serializeModel(o.model.info, o.model.network));
  commitAll({ &episodes_file, &evals_file, &model_file });
}

/// Whether the new model replaces the served one: its test success against the swap floor (swapFloor).
void judgeSwap(const std::shared_ptr<const RoutePlanner>& served, const TopoMap& map, TrainJobResult& out)
{
  out.served_success_rate = served ? successOnMap(*served, map) : 0.0;
  const bool same_map = served && served->map().fingerprint() == map.fingerprint();
  const double served_own = served && !same_map ? successOnMap(*served, served->map()) : out.served_success_rate;
  out.swap_floor = served ? swapFloor(same_map, out.served_success_rate, served_own) : 0.0;
  out.swap = out.test_success_rate >= out.swap_floor;
}

/// runTrainJob's work; what it throws ends the job with the message, keeping what `out` holds by then.
void runTrainJobInto(const TrainJob& job, const std::shared_ptr<const RoutePlanner>& served,
                     const TrainJobCallbacks& callbacks, TrainJobResult& out)
{
  if (job.episodes < 0 || job.episodes > kMaxTrainEpisodes)
    throw ArgumentError("episodes " + std::to_string(job.episodes) + " is out of range (0: the profile's, at most " +
                        std::to_string(kMaxTrainEpisodes) + ")");
  const auto map = std::make_shared<const TopoMap>(TopoMap::load(job.map_path));
  checkTrainBounds(job, *map);
  ConfigOverrides options = job.options;
  if (job.episodes > 0)
    options["episodes"] = std::to_string(job.episodes);
  const bool transfer = !job.variant.empty() && job.variant != "none";
  const TransferConfig tc = resolveTransferConfig(transfer ? job.variant : "none", options);
  const DqnConfig config =
      resolveConfig(job.profile.empty() ? kServedProfile : job.profile, *map, trainingOptions(options));
  if (transfer && !served)
    throw ArgumentError("a transfer (variant " + job.variant + ") needs a served model to transfer from");
  checkTrainMemory(job, *map, config, transfer);

  ProgressReporter reporter(callbacks, config.episodes);
  TrainOutcome o = transfer ? transferFrom(*served, map, config, tc, job, reporter, callbacks) :
                              trainFromScratch(*map, config, job, reporter, callbacks);
  out.beta0 = o.beta0;
  if (o.result.stopped)
  {
    out.message = "cancelled after " + std::to_string(o.result.episodes) + " episodes; the served model is unchanged";
    return;
  }
  writeTrainOutputs(job, *map, o, out);
  out.test_success_rate = o.evaluation.testSuccessRate();
  out.optimal_path_rate = o.evaluation.optimalPathRate();
  judgeSwap(served, *map, out);
  out.planner = std::make_shared<const RoutePlanner>(map, std::move(o.model), out.model_path);
  std::ostringstream msg;
  msg.precision(4);
  msg << (transfer ? "transfer (" + job.variant + ") " : std::string("training ")) << "on map " << map->name()
      << ": " << o.result.episodes << " episodes, " << o.result.wall_s << " s; test success " << out.test_success_rate
      << " (served model on this map: " << out.served_success_rate << ", swap floor " << out.swap_floor << ") -> "
      << (out.swap ? "swapped in" : "not swapped (below the swap floor)");
  out.message = msg.str();
  out.success = true;
}
}  // namespace

TrainJobResult runTrainJob(const TrainJob& job, const std::shared_ptr<const RoutePlanner>& served,
                           const TrainJobCallbacks& callbacks)
{
  TrainJobResult out;
  try
  {
    runTrainJobInto(job, served, callbacks, out);
  }
  catch (const std::exception& e)
  {
    out.success = false;
    out.planner.reset();
    out.message = e.what();
  }
  return out;
}

std::string resolveMapName(const std::string& name, const std::string& maps_dir,
                           const std::vector<std::string>& extra_dirs)
{
  if (name.empty())
    throw ArgumentError("empty map name");
  if (name.find('\0') != std::string::npos || name.size() > 4096)
    throw ArgumentError("map name is not a file name");
  auto real = [](const std::string& p) -> std::string {
    char buf[PATH_MAX];
    return ::realpath(p.c_str(), buf) ? std::string(buf) : std::string();
  };
  auto inside = [](const std::string& file, const std::string& dir) {
    return !dir.empty() && file.size() > dir.size() && file.compare(0, dir.size(), dir) == 0 && file[dir.size()] == '/';
  };
  std::string path;
  if (name[0] == '/')
    path = name;
  else
  {
    if (name == ".." || name.find("../") != std::string::npos || name.compare(0, 2, "..") == 0 ||
        name.find("/..") != std::string::npos)
      throw ArgumentError("map name '" + name + "' leaves the maps folder");
    path = maps_dir + "/" + name;
    if (name.size() < 5 || name.compare(name.size() - 5, 5, ".yaml") != 0)
      path += ".yaml";
  }
  const std::string resolved = real(path);
  bool allowed = inside(resolved, real(maps_dir));
  for (const std::string& d : extra_dirs)
    allowed = allowed || inside(resolved, real(d));
  struct stat st;
  if (resolved.empty() || ::stat(resolved.c_str(), &st) != 0)
    throw ArgumentError("no map '" + name + "' (looked for " + path + ")");
  if (!allowed)
    throw ArgumentError("map '" + name + "' is not in the maps folder " + maps_dir);
  if (!S_ISREG(st.st_mode))
    throw ArgumentError("map '" + name + "' is not a regular file");
  return resolved;
}

void writeServedRecord(const std::string& path, const ServedRecord& record)
{
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "run" << YAML::Value << record.run << YAML::Key << "map" << YAML::Value
    << record.map_path << YAML::Key << "model" << YAML::Value << record.model_path << YAML::Key << "launch_map"
    << YAML::Value << record.launch_map << YAML::Key << "launch_model" << YAML::Value << record.launch_model
    << YAML::EndMap;
  writeFileAtomically(path, std::string("# what dqn_planner serves (written before each swap is announced)\n") +
                                e.c_str() + "\n",
                      "served record");
}

bool recordRestores(const ServedRecord& record, const std::string& run, const std::string& launch_map,
                    const std::string& launch_model)
{
  return !run.empty() && record.run == run && record.launch_map == launch_map && record.launch_model == launch_model;
}

bool readServedRecord(const std::string& path, ServedRecord& record)
{
  try
  {
    const YAML::Node n = YAML::LoadFile(path);
    if (!n.IsMap() || !n["run"] || !n["map"] || !n["model"] || !n["launch_map"] || !n["launch_model"])
      return false;  // a record without its launch (an older one) is not restored
    record.run = n["run"].as<std::string>();
    record.map_path = n["map"].as<std::string>();
    record.model_path = n["model"].as<std::string>();
    record.launch_map = n["launch_map"].as<std::string>();
    record.launch_model = n["launch_model"].as<std::string>();
    return true;
  }
  catch (const std::exception&)
  {
    return false;
  }
}
}  // namespace lifelong_nav
