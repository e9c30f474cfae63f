/// @file training.h
/// A whole training run as the train tool, the planner node and the Python binding run it: a resolved configuration
/// (profiles.h) in, a trained model with its logs and its final test out, no file or terminal I/O.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// What a caller sees of a run while it goes on.
struct TrainingCallbacks
{
  std::function<void(const EpisodeRecord&)> on_episode;  ///< after every episode
  std::function<void(const EvalRecord&)> on_eval;        ///< after every periodic evaluation
  std::function<bool()> should_stop;                     ///< polled after every episode: true ends the run early
};

/// A finished run.
struct TrainedModel
{
  Model model;                 ///< the network and its ModelInfo (ready for saveModel)
  TrainingRun result;          ///< logs and counts of the run
  EvaluationResult evaluation; ///< every test pair at the end (empty for a single-goal network)
  double epsilon_decay = 1.0;  ///< the per-episode ε factor the run used (eq. 5)
  double final_epsilon = 0.0;
};

/// Train a new agent for `map` with `config` (resolveConfig) and `seed`; deterministic for a seed and build.
TrainedModel trainModel(const TopoMap& map, const DqnConfig& config, uint64_t seed,
                        const TrainingCallbacks& callbacks = TrainingCallbacks());

/// ModelInfo of a network trained on `map`: the map's identity, the resolved configuration and the run's counts.
ModelInfo trainedModelInfo(const TopoMap& map, const Mlp& network, const DqnConfig& config, uint64_t seed,
                           const TrainingRun& result, double test_success_rate);

/// Success rate over the last `window` episodes, for progress lines and feedback.
class MovingSuccess
{
public:
  explicit MovingSuccess(int window = 100) : window_(window > 0 ? window : 1)
  {
  }
  void add(bool success);
  /// 0 before the first episode.
  double rate() const
  {
    return recent_.empty() ? 0.0 : static_cast<double>(sum_) / static_cast<double>(recent_.size());
  }
  int window() const
  {
    return window_;
  }

private:
  int window_;
  std::deque<char> recent_;
  int sum_ = 0;
};
}  // namespace lifelong_nav
