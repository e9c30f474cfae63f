/// @file planner_train.cpp
/// The planner's served model (docs/ros_api.md): loaded, or trained, at start-up; the ~train action, whose job runs
/// on a thread of its own and is polled by the timer; and the swap of a trained model under the swap rule.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cmath>

#include "dqn_planner_ros.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/training.h"
#include "ros_params.h"

namespace lifelong_nav
{
namespace
{
const char* kNode = "dqn_planner";
}  // namespace

bool DqnPlannerRos::loadOrTrain()
{
  launch_model_ = model_path_;
  try
  {
    if (restoreServed())
      return true;
    const auto map = loadLaunchMap();
    if (launchModelNamed())
      loadLaunchModel(map);
    else
      trainAtStart(map);
    if (!run_id_.empty())
      writeServedRecord(record_path_, { run_id_, served_->map().source(), model_path_, map_path_, launch_model_ });
    return true;
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("%s: %s", kNode, printable(e.what(), 2000).c_str());
    return false;
  }
}

bool DqnPlannerRos::restoreServed()
{
  // A restart within the same launch (respawn) serves what was last swapped in; the restore rule
  // (recordRestores) also asks for the same ~map and ~model, since a roslaunch against a running roscore keeps
  // /run_id.
  ServedRecord record;
  if (!readServedRecord(record_path_, record) || !recordRestores(record, run_id_, map_path_, model_path_))
    return false;
  try
  {
    auto map = std::make_shared<const TopoMap>(TopoMap::load(record.map_path));
    served_ = RoutePlanner::load(map, record.model_path);
    ROS_INFO("%s: restored the served model %s on map %s (%s)", kNode, record.model_path.c_str(),
             map->name().c_str(), record_path_.c_str());
    restored_ = true;
    return true;
  }
  catch (const LifelongNavError& e)
  {
    ROS_WARN("%s: the served record %s cannot be restored (%s); starting from ~map and ~model", kNode,
             record_path_.c_str(), e.what());
    return false;
  }
}

std::shared_ptr<const TopoMap> DqnPlannerRos::loadLaunchMap() const
{
  try
  {
    return std::make_shared<const TopoMap>(TopoMap::load(map_path_));
  }
  catch (const LifelongNavError& e)
  {
    throw ArgumentError(std::string(e.what()) +
                        " (set map:= to a topological map file, docs/map_format.md, e.g. maps/house.yaml)");
  }
}

bool DqnPlannerRos::launchModelNamed() const
{
  struct stat model_st;
  const bool model_named = !model_path_.empty() && ::stat(model_path_.c_str(), &model_st) == 0;
  if (model_named && !S_ISREG(model_st.st_mode))
    throw ArgumentError("~model " + printable(model_path_) + " is " +
                        (S_ISDIR(model_st.st_mode)    ? "a folder"
                         : S_ISFIFO(model_st.st_mode) ? "a FIFO"
                                                      : "not a regular file") +
                        ", not a model file: set model:= to a model trained for this map, or leave it empty to "
                        "train one");
  return model_named;
}

void DqnPlannerRos::loadLaunchModel(const std::shared_ptr<const TopoMap>& map)
{
  try
  {
    served_ = RoutePlanner::load(map, model_path_);
  }
  catch (const LifelongNavError& e)
  {
    throw ArgumentError(std::string(e.what()) + " (set model:= to a model trained for map " + printable(map_path_) +
                        ", or leave it empty to train one)");
  }
  ROS_INFO("%s: serving model %s on map %s (%d states, %d destinations)", kNode, model_path_.c_str(),
           map->name().c_str(), map->numStates(), map->numGoals());
}

void DqnPlannerRos::trainAtStart(const std::shared_ptr<const TopoMap>& map)
{
  if (!model_path_.empty())
    ROS_WARN("%s: ~model %s does not exist: training one", kNode, model_path_.c_str());
  const DqnConfig config = resolveConfig(profile_, *map);
  if (model_out_.empty())
    model_out_ = train_dir_ + "/" + map->name().substr(0, 200) + "_" + profile_.substr(0, 20) + "_s" +
                 std::to_string(seed_) + ".model";  // within NAME_MAX for a 255-character map name
  ROS_INFO("%s: training the %s profile on map %s (%d states, %d destinations, at most %d episodes) ...", kNode,
           profile_.c_str(), map->name().c_str(), map->numStates(), map->numGoals(), config.episodes);
  TrainingCallbacks cb;
  cb.on_eval = [](const EvalRecord& e) {
    ROS_INFO("%s: episode %d: test success %.3f, optimal %.3f (%.1f s)", kNode, e.episode, e.test_success_rate,
             e.optimal_path_rate, e.wall_s);
  };
  const TrainedModel t = trainModel(*map, config, static_cast<uint64_t>(seed_), cb);
  saveModel(model_out_, t.model.info, t.model.network);
  ROS_INFO("%s: trained in %.2f s (%d episodes): test success %.3f, optimal %.3f; model written to %s", kNode,
           t.result.wall_s, t.result.episodes, t.evaluation.testSuccessRate(), t.evaluation.optimalPathRate(),
           model_out_.c_str());
  model_path_ = model_out_;
  served_ = RoutePlanner::load(map, model_path_);
}

// ---- train ----------------------------------------------------------------------------------------------------

void DqnPlannerRos::onTrainGoal()
{
  const TrainGoalConstPtr goal = train_server_->acceptNewGoal();
  if (train_thread_.joinable())
  {
    // The running job belonged to the goal this one preempted: stop it; the timer starts this one after it.
    train_cancel_->store(true);
    pending_train_ = goal;
    return;
  }
  startTrainJob(goal);
}

void DqnPlannerRos::onTrainPreempt()
{
  if (train_server_->isNewGoalAvailable())
    return;
  // A cancel is honoured at once (docs/ros_api.md, "Bounded work"): the goal ends now and the job, told to stop,
  // ends at its next poll; whatever it would have produced is dropped (finishTrainJob), so nothing is swapped.
  if (train_thread_.joinable())
    train_cancel_->store(true);
  if (train_server_->isActive())
  {
    TrainResult result;
    result.message = "cancelled; the served model is unchanged";
    train_server_->setPreempted(result, result.message);
  }
}

void DqnPlannerRos::startTrainJob(const TrainGoalConstPtr& goal)
{
  const auto planner = served();
  TrainJob job;
  TrainResult refused;
  try
  {
    job.map_path = goal->map.empty() ? planner->map().source() : resolveMapName(goal->map, maps_dir_, extra_map_dirs_);
    job.profile = goal->profile.empty() ? kServedProfile : goal->profile;
    job.episodes = static_cast<int64_t>(goal->episodes);  // runTrainJob refuses what it cannot run
    job.memory_limit_bytes = train_memory_limit_mb_ * 1e6;
    job.variant = goal->variant;
    job.seed = goal->seed;
    for (const std::string& o : goal->options)
    {
      const size_t eq = o.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ArgumentError("option " + quoted(o) + " is not name=value");
      job.options[o.substr(o.compare(0, 2, "--") == 0 ? 2 : 0, eq - (o.compare(0, 2, "--") == 0 ? 2 : 0))] =
          o.substr(eq + 1);
    }
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    job.output_dir = train_dir_ + "/train_" +
                     std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now).count()) + "_" +
                     std::to_string(++train_jobs_);
    if (!makeDirectories(job.output_dir))
      throw ArgumentError("cannot create " + job.output_dir);
  }
  catch (const std::exception& e)
  {
    refused.message = e.what();
    ROS_WARN("%s: train goal refused: %s", kNode, printable(refused.message, 2000).c_str());
    train_server_->setAborted(refused, refused.message);
    return;
  }
  ROS_INFO("%s: train: map %s, profile %s, variant %s, seed %u -> %s", kNode, printable(job.map_path).c_str(),
           printable(job.profile).c_str(), job.variant.empty() ? "none" : printable(job.variant).c_str(), goal->seed,
           job.output_dir.c_str());
  train_output_dir_ = job.output_dir;
  train_shared_ = std::make_shared<TrainShared>();
  train_cancel_ = std::make_shared<std::atomic<bool>>(false);
  auto shared = train_shared_;
  auto cancel = train_cancel_;
  const int every = train_feedback_every_;
  const int nice = train_nice_;
  train_thread_ = std::thread([job, planner, shared, cancel, every, nice] {
    // Training runs beside navigation: on a busy machine the drive's control loop must not wait for it.
    if (nice > 0 && ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice) != 0)
      ROS_WARN("%s: could not lower the training thread's priority", kNode);
    TrainJobCallbacks cb;
    cb.every = every;
    cb.progress = [shared](const TrainProgress& p) {
      std::lock_guard<std::mutex> lock(shared->mutex);
      shared->progress = p;
      shared->has_progress = true;
    };
    cb.should_stop = [cancel] { return cancel->load(); };
    TrainJobResult r = runTrainJob(job, planner, cb);
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->result = std::move(r);
    shared->done = true;
  });
}

bool DqnPlannerRos::swapIn(const TrainJobResult& result, std::string& problem)
{
  try
  {
    // Persisted first: a node restarted after the announcement serves this model again.
    if (!run_id_.empty())
      writeServedRecord(record_path_,
                        { run_id_, result.planner->map().source(), result.model_path, map_path_, launch_model_ });
  }
  catch (const LifelongNavError& e)
  {
    problem = e.what();
    return false;
  }
  const auto previous = served();
  {
    std::lock_guard<std::mutex> lock(served_mutex_);
    served_ = result.planner;
  }
  // The robot's node on the new map: by its pose, else the old name only where the new map has it at the same place.
  double x = 0.0, y = 0.0;
  const bool have_pose = robotPose(x, y);
  const Point2 at{ x, y };
  last_node_ = nodeAfterSwap(previous->map(), result.planner->map(), last_node_, have_pose ? &at : nullptr,
                             node_tolerance_);
  retrace_.clear();
  ROS_INFO("%s: now serving %s on map %s; the robot's node there: %s", kNode, result.model_path.c_str(),
           printable(result.planner->map().name()).c_str(),
           last_node_.empty() ? "unknown (a navigate goal needs a start)" : printable(last_node_).c_str());
  afterSwap();
  publishMarkers();
  publishServed();
  return true;
}

void DqnPlannerRos::finishTrainJob()
{
  if (!train_thread_.joinable())
    return;
  TrainFeedback fb;
  bool feedback = false, done = false;
  TrainJobResult r;
  {
    std::lock_guard<std::mutex> lock(train_shared_->mutex);
    if (train_shared_->has_progress)
    {
      const TrainProgress& p = train_shared_->progress;
      fb.episode = static_cast<uint32_t>(p.episode);
      fb.episodes = static_cast<uint32_t>(p.episodes);
      fb.epsilon = p.epsilon;
      fb.beta = p.beta;
      fb.success_rate = p.moving_success;
      fb.test_success_rate = p.test_success_rate;
      train_shared_->has_progress = false;
      feedback = true;
      last_train_feedback_ = fb;
    }
    if (train_shared_->done)
    {
      done = true;
      r = train_shared_->result;
    }
  }
  if (feedback && !pending_train_ && train_server_->isActive())
    train_server_->publishFeedback(fb);
  if (!done)
    return;
  train_thread_.join();
  const bool cancelled = train_cancel_->load();
  if (!r.success || cancelled)
    ::rmdir(train_output_dir_.c_str());  // a job that wrote nothing leaves no folder (rmdir keeps a non-empty one)
  if (pending_train_)
  {
    const TrainGoalConstPtr next = pending_train_;
    pending_train_.reset();
    startTrainJob(next);
    return;
  }
  if (!train_server_->isActive())
    return;
  TrainResult result;
  result.message = r.message;
  result.test_success_rate = r.test_success_rate;
  result.optimal_path_rate = r.optimal_path_rate;
  result.served_success_rate = r.served_success_rate;
  result.beta0 = r.beta0;
  result.model_path = r.model_path;
  result.episodes_csv = r.episodes_csv;
  result.evaluations_csv = r.evaluations_csv;
  if (cancelled)
  {
    result.message = "cancelled; the served model is unchanged";
    train_server_->setPreempted(result, result.message);
    return;
  }
  if (!r.success)
  {
    ROS_WARN("%s: train failed: %s", kNode, printable(r.message, 2000).c_str());
    train_server_->setAborted(result, r.message);
    return;
  }
  std::string problem;
  result.swapped = r.swap && swapIn(r, problem);
  if (r.swap && !result.swapped)
    result.message += "; not swapped: " + problem;
  result.success = true;
  ROS_INFO("%s: %s", kNode, printable(result.message, 2000).c_str());
  train_server_->setSucceeded(result, result.message);
}
}  // namespace lifelong_nav
