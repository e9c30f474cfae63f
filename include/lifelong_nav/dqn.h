/// @file dqn.h
/// Deep Q-learning over the navigation MDP (docs/mdp.md, docs/dqn.md): the agent (online network, Adam, a replay
/// sampler and a target rule) and a training loop with hooks, so the transfer learner can inject its "experience"
/// action and follow every episode. Both are loops over the trainer's parts (docs/dqn.md, "The trainer's parts"):
/// replay_sampler.h, target_rule.h with return_bound.h, exploration.h and episode_rules.h.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/adam.h"
#include "lifelong_nav/aligned_buffer.h"
#include "lifelong_nav/dqn_config.h"
#include "lifelong_nav/episode_rules.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/exploration.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/mlp.h"
#include "lifelong_nav/replay_buffer.h"
#include "lifelong_nav/replay_sampler.h"
#include "lifelong_nav/return_bound.h"
#include "lifelong_nav/rng.h"
#include "lifelong_nav/target_rule.h"

namespace lifelong_nav
{
/// argmax over the Q-values, ties to the lowest action index: the greedy choice of every policy in the package.
Action greedyAction(const float* q, int num_actions = kNumActions);
/// greedyAction() of the network's Q-values for the input with ones at `hot0` and `hot1` (hot1 < 0: one block).
Action greedyAction(const Mlp& network, int hot0, int hot1);

/// The greedy policy of a goal-conditioned network trained on `map`: argmax_a Q(one-hot(s) ‖ one-hot(goal), a) over
/// `map`'s state indices. The returned policy holds its own copy of the network. Throws ModelError when the network
/// does not fit the map (input width ≠ |S| + |G| or not the map's numActions() outputs).
Policy greedyPolicy(const TopoMap& map, const Mlp& network);

/// The learner: online network, Adam, the replay sampler and the target rule (with the return bound when on).
class DqnAgent
{
public:
  /// Initialises the network from `seed` (Glorot uniform). Throws ArgumentError on a bad configuration.
  DqnAgent(const NavMdp& mdp, const DqnConfig& config, uint64_t seed);
  /// An agent around existing weights (e.g. loaded from a model file); shape must match the MDP.
  DqnAgent(const NavMdp& mdp, const DqnConfig& config, const Mlp& network);
  ~DqnAgent();

  const NavMdp& mdp() const
  {
    return *mdp_;
  }
  const DqnConfig& config() const
  {
    return config_;
  }
  const Mlp& network() const
  {
    return online_;
  }
  Mlp& network()
  {
    return online_;
  }
  /// The time-ordered buffer the sampler draws from.
  const ReplayBuffer& replay() const
  {
    return sampler_->buffer();
  }
  /// Gradient steps taken.
  int64_t updates() const
  {
    return updates_;
  }

  /// Q(s, g, ·) of the online network; `goal_state` is a state index.
  void qValues(int state, int goal_state, float* q) const;  ///< q: mdp().numActions() values
  /// argmax_a Q(s, g, a), ties to the lowest action index.
  Action greedy(int state, int goal_state) const;
  /// The greedy policy, for evaluate(). It refers to this agent.
  Policy policy() const;

  /// Store an experienced (or relabelled) transition; one into U is also noted as a dead end.
  void remember(const Transition& t);
  /// (state, action) pairs remembered to lead to U.
  size_t deadEnds() const
  {
    return dead_ends_.size();
  }
  /// mdp().numActions() flags: whether each action from `state` was remembered to lead to U (safe exploration skips
  /// them).
  const uint8_t* knownDeadEnds(int state) const
  {
    return dead_ends_.known(state);
  }
  /// α of the following updates.
  void setLearningRate(double alpha)
  {
    adam_.setLearningRate(alpha);
  }
  double learningRate() const
  {
    return adam_.config().learning_rate;
  }
  /// Whether the buffer holds enough transitions to learn.
  bool ready() const;
  /// One gradient step on a sampled batch (eq. 4). Returns the batch loss.
  double update(Rng& rng);
  /// Copy the online weights into the target network (no-op without one).
  void syncTarget();

private:
  void hotIndices(int state, int goal_state, int& hot0, int& hot1) const;
  void encodeBatch();
  void forwardBatch();
  void bootstrapTargets();
  double backwardBatch();
  const NavMdp* mdp_;
  DqnConfig config_;
  Mlp online_;
  Adam adam_;
  DeadEndMemory dead_ends_;
  std::unique_ptr<ReplaySampler> sampler_;
  std::unique_ptr<TargetRule> target_rule_;
  std::unique_ptr<ReturnBound> bound_;
  int64_t updates_ = 0;
  // Batch scratch: the samples, their inputs (s in columns 0..B-1, the bootstrapped s′ after them when the target
  // rule reads the online network), Q, targets, gradients, and per bootstrapped sample its index, discount and V.
  std::vector<Transition> batch_;
  std::vector<int> hot0_, hot1_, thot0_, thot1_;
  FloatBuffer q_, dq_, y_;  // 64-byte aligned
  std::vector<int> boot_;
  std::vector<float> discount_, next_value_;
};

/// One training episode as logged.
struct EpisodeRecord
{
  int episode = 0;       ///< 1-based
  double epsilon = 0.0;  ///< the ε this episode used (1 for a goal not yet reached, with explore_unreached)
  double reward = 0.0;
  bool success = false;
  int steps = 0;
  int start = -1;
  int goal = -1;
  int random_steps = 0;  ///< steps whose action was the ε-random one ("exploration")
  int hook_steps = 0;    ///< steps whose action the action hook chose (transfer "experience")
  double beta = 0.0;     ///< β of a transfer run in this episode (0 when training from scratch)
};

/// One periodic test evaluation.
struct EvalRecord
{
  int episode = 0;
  double test_success_rate = 0.0;
  double optimal_path_rate = 0.0;
  double wall_s = 0.0;    ///< seconds since the run started
  int goals_reached = 0;  ///< destinations some move of this run has reached so far (its experience, not the map)
};

/// What an action hook sees before each step.
struct StepContext
{
  int episode = 0;  ///< 1-based
  int state = -1;
  int goal = -1;  ///< goal state index
  int step = 0;   ///< steps taken so far in this episode
  double epsilon = 0.0;
};

/// Decides the action instead of ε-greedy when it returns true (the transfer "experience" step).
using ActionHook = std::function<bool(const StepContext&, Rng&, Action&)>;

struct TrainingRun
{
  int episodes = 0;
  int64_t env_steps = 0;
  int64_t updates = 0;
  double wall_s = 0.0;
  std::vector<EpisodeRecord> episodes_log;
  std::vector<EvalRecord> evals;
  int converged_episode = -1;  ///< first evaluation with 100 % success and optimal paths, -1 if none
  int kept_episode = -1;       ///< keep_best: the evaluation whose network the run ended with, when not the last
  bool stopped = false;        ///< ended early by the stop condition
};

/// The ε-greedy training loop of docs/mdp.md over a DqnAgent: per episode the episode rules draw its start and
/// goal and set α, the exploration policy chooses each move, the move store hands the moves to the agent's replay.
class Trainer
{
public:
  Trainer(const NavMdp& mdp, DqnAgent& agent, uint64_t seed);

  void setActionHook(ActionHook hook)
  {
    hook_ = std::move(hook);
  }
  /// Called after every episode.
  void setEpisodeCallback(std::function<void(const EpisodeRecord&)> cb)
  {
    on_episode_ = std::move(cb);
  }
  /// Called after every periodic evaluation.
  void setEvalCallback(std::function<void(const EvalRecord&, const EvaluationResult&)> cb)
  {
    on_eval_ = std::move(cb);
  }

  /// Polled after every episode; the run ends early (TrainingRun::stopped) when it returns true (a cancelled goal).
  void setStopCondition(std::function<bool()> stop)
  {
    should_stop_ = std::move(stop);
  }

  /// Run config.episodes episodes (fewer when stop_when_optimal fires or the stop condition holds).
  TrainingRun run();
  /// Run one episode with the current ε, then decay ε (eq. 5).
  EpisodeRecord runEpisode();

  double epsilon() const
  {
    return epsilon_;
  }
  /// Per-episode factor of eq. 5: (ε_min / ε_init)^(1 / N).
  double epsilonDecay() const
  {
    return schedule_.decay();
  }
  int episode() const
  {
    return episode_;
  }
  int64_t envSteps() const
  {
    return env_steps_;
  }
  /// Destinations that some move of this run has reached (as s').
  int goalsReached() const
  {
    return run_memory_.goalsReached();
  }
  Rng& rng()
  {
    return rng_;
  }

private:
  /// One step of `walk`; counts it in `rec` (random or hook step).
  void step(Episode& walk, StepContext& ctx, EpisodeRecord& rec);
  /// The periodic evaluation after episode `e` (0-based) of run(); returns whether the run should stop there.
  bool evaluateNow(int e, TrainingRun& res, const std::function<double()>& seconds);
  /// keep_best: remember the network at an evaluation better than every earlier one, and put it back at the end.
  void noteForKeepBest(const EvalRecord& er, bool first);
  void restoreBest(TrainingRun& res);
  const NavMdp* mdp_;
  DqnAgent* agent_;
  ShortestPaths distances_;
  Rng rng_;
  ActionHook hook_;
  std::function<void(const EpisodeRecord&)> on_episode_;
  std::function<void(const EvalRecord&, const EvaluationResult&)> on_eval_;
  std::function<bool()> should_stop_;
  EpisodeSchedule schedule_;
  EpisodeStarts starts_;
  RunMemory run_memory_;
  ExplorationPolicy exploration_;
  MoveStore store_;
  double epsilon_ = 1.0;
  int episode_ = 0;
  int64_t env_steps_ = 0;
  std::unique_ptr<Mlp> best_;  ///< keep_best: the network of the best evaluation so far
  EvalRecord best_eval_;
};

/// Per-episode ε factor of eq. 5.
double epsilonDecayFactor(double epsilon_initial, double epsilon_min, int episodes);
}  // namespace lifelong_nav
