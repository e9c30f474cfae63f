/// @file dqn.h
/// Deep Q-learning over the navigation MDP (docs/mdp.md, docs/profiles.md): the configuration of a training run, the agent
/// (online network, optional target network, Adam, replay) and a reusable training loop with hooks, so the
/// transfer learner can inject its "experience" action and follow every episode.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/adam.h"
#include "lifelong_nav/aligned_buffer.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/mlp.h"
#include "lifelong_nav/replay_buffer.h"
#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
/// Everything a training run depends on. profiles.h fills it for `paper` and `fast`.
struct DqnConfig
{
  std::string profile = "paper";
  int hidden = 0;       ///< h of both hidden layers
  int episodes = 0;     ///< training episodes
  double gamma = 0.95;  ///< discount
  AdamConfig adam;      ///< α = 0.001
  int batch_size = 32;
  size_t replay_capacity = 50000;  ///< transitions kept
  int learning_starts = 32;        ///< transitions in the buffer before the first update
  int updates_per_step = 1;        ///< gradient steps per environment step
  double epsilon_initial = 1.0;
  double epsilon_min = 0.1;
  /// Episodes over which ε decays from initial to min by eq. 5 (0: `episodes`). ε then stays at min.
  int epsilon_decay_episodes = 0;
  /// Per-episode ε factor given directly (Fig. 9's exponent sweep); 0: from eq. 5 as above.
  double epsilon_decay = 0.0;

  // Beyond the paper (all off in `paper`).
  bool double_dqn = false;         ///< a* from the online net, its value from the target net
  int target_update_period = 0;    ///< updates between hard target-network copies; 0: bootstrap from the online net
  int her_goals = 0;               ///< hindsight relabelling: extra goals per transition (-1: every goal)
  bool sparse_adam = false;        ///< lazy Adam for the W1 columns (moments of untouched columns not decayed)
  bool stop_when_optimal = false;  ///< stop at the first evaluation with 100 % success and optimal paths
  int eval_every = 0;              ///< evaluate the greedy policy every N episodes (0: never during training)
  /// Safe exploration (`--explore-safe`): ε-random actions skip the (state, action) pairs this run has already seen lead to U (transitions are
  /// deterministic, so one sighting is proof); greedy actions are unchanged. Uniform when every action is known bad.
  bool explore_safe = false;
  /// Markov rewards (`--markov-rewards`): stored transitions carry eq. 8's step reward where the episode paid the
  /// revisit penalty. The network's input (s, g) cannot tell a revisit from a first visit, so with the penalty in its
  /// targets it learns the values of a history it cannot see (docs/dqn.md, "Scale"). The episode's own reward is
  /// unchanged.
  bool markov_rewards = false;
  /// Distinct-transition replay (`--replay-distinct`): the memory is the set of distinct (s, a, s') this run has
  /// experienced (transitions are deterministic, so each is kept once and never forgotten), and a batch draws a
  /// transition uniformly from it and a goal uniformly from G, with eq. 8's reward for that goal, the revisit
  /// penalty left out (as markov_rewards). Replaces the time-ordered buffer and hindsight relabelling.
  bool replay_distinct = false;
  /// Dead-end replay (`--dead-end-samples K`): K samples of every batch are a (state, action) this run has seen lead
  /// to U, with a goal drawn uniformly from G (reward −100, done). Safe exploration stops walking into known dead
  /// ends, so without this their transitions leave the buffer and their Q-values drift (docs/dqn.md, "Scale").
  int dead_end_samples = 0;
  /// Learning-rate decay (`--lr-decay-episodes T`): once ε has reached its minimum (episode E),
  /// α = α0 / (1 + (episode − E) / T). 0: α stays α0.
  int lr_decay_episodes = 0;
  /// Return bound (`--return-bound`): the target of a stored move is at least the discounted return the episode
  /// itself got from that move to the move's goal, when it reached that goal later (Transition::horizon). Moves are
  /// deterministic and, with markov_rewards, every step pays the same, so that return is a lower bound of Q*: far
  /// goals get a value from one walk instead of one TD step per update (docs/dqn.md, "Scale"). An episode's moves
  /// enter the replay when it ends. Needs markov_rewards and the time-ordered replay.
  bool return_bound = false;
  /// Shortcut bound (`--bound-shortcuts`, with return_bound): a move's horizon is the fewest steps from it to the
  /// goal through the moves its episode made later, not the steps the walk took: where the walk came back to a
  /// state, its loop is cut. Every later move is an experienced deterministic transition, so the shorter way
  /// exists and its return is still a lower bound of Q*; on a tree it is the exact distance (docs/dqn.md,
  /// "Large maps").
  bool bound_shortcuts = false;
  /// Value cap (`--value-cap`): the bootstrap value max Q(s′, ·) is taken no higher than R_goal, the largest return
  /// any move can have (every other reward of eq. 8 is negative). With the online network bootstrapping itself
  /// over a long horizon its positive errors feed back through the max: on the 1097-state maze the values beside a
  /// goal rose above 100 and the last move into it lost to a move away (docs/dqn.md, "Large maps").
  bool value_cap = false;
  /// Unreached-goal exploration (`--explore-unreached`): an episode whose goal no move of this run has reached yet
  /// explores at every step (ε = 1): the network has never been told where that goal is, so its greedy walk
  /// carries no information (docs/dqn.md, "Large maps").
  bool explore_unreached = false;
  /// Loop breaking (`--break-loops`): where the greedy move of a training walk is one this run has seen lead to a
  /// state the walk has already visited (moves are deterministic), the walk takes the best-valued move not known
  /// to, if there is one. Flat values towards a rarely reached goal otherwise make its walks swing between two
  /// states until truncation and teach nothing (docs/dqn.md, "Large maps"). Evaluation stays plain greedy.
  bool break_loops = false;

  /// Single-goal network of Table 1 (input one-hot(s) only, n = |S|, every episode heads for this state). -1: off.
  int fixed_goal = -1;
};

/// argmax over the Q-values of `num_actions` actions, ties to the lowest action index: the greedy choice of every
/// policy in the package.
Action greedyAction(const float* q, int num_actions = kNumActions);
/// greedyAction() of the network's Q-values for the input with ones at `hot0` and `hot1` (hot1 < 0: one block).
Action greedyAction(const Mlp& network, int hot0, int hot1);

/// The greedy policy of a goal-conditioned network trained on `map`: argmax_a Q(one-hot(s) ‖ one-hot(goal), a) over
/// `map`'s state indices. The returned policy holds its own copy of the network. Throws ModelError when the network
/// does not fit the map (input width ≠ |S| + |G| or not 4 outputs).
Policy greedyPolicy(const TopoMap& map, const Mlp& network);

/// The learner: online network, target network when configured, Adam, replay buffer.
class DqnAgent
{
public:
  /// Initialises the network from `seed` (Glorot uniform). Throws ArgumentError on a bad configuration.
  DqnAgent(const NavMdp& mdp, const DqnConfig& config, uint64_t seed);
  /// An agent around existing weights (e.g. loaded from a model file); shape must match the MDP.
  DqnAgent(const NavMdp& mdp, const DqnConfig& config, const Mlp& network);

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
  ReplayBuffer& replay()
  {
    return replay_;
  }
  const ReplayBuffer& replay() const
  {
    return replay_;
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
  /// Random action with probability ε, else greedy: the one ε-greedy choice of training and transfer.
  /// `excluded` (optional, mdp().numActions() flags): actions a random draw skips; uniform over all when every one is.
  /// `explored` (optional) is set to whether the action was the random one.
  Action epsilonGreedy(int state, int goal_state, double epsilon, Rng& rng, const uint8_t* excluded = nullptr,
                       bool* explored = nullptr) const;
  /// The greedy policy, for evaluate(). It refers to this agent.
  Policy policy() const;

  /// Store an experienced transition (in the distinct-transition memory when replay_distinct is on).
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
    return &dead_end_seen_[static_cast<size_t>(mdp_->numActions() * state)];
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
  /// Distinct (state, action) pairs remembered (replay_distinct only).
  size_t distinctTransitions() const
  {
    return edges_.size();
  }
  /// Whether the buffer holds enough transitions to learn.
  bool ready() const;
  /// One gradient step on a uniformly sampled batch (eq. 4). Returns the batch loss.
  double update(Rng& rng);
  /// Copy the online weights into the target network (no-op without one).
  void syncTarget();

private:
  void hotIndices(int state, int goal_state, int& hot0, int& hot1) const;
  const NavMdp* mdp_;
  DqnConfig config_;
  Mlp online_;
  std::unique_ptr<Mlp> target_;
  Adam adam_;
  ReplayBuffer replay_;
  std::vector<int32_t> edge_next_;  ///< |S| x 4: s' of a remembered (s, a), -1 if never seen (replay_distinct)
  std::vector<uint32_t> edges_;     ///< remembered (s, a) as 4 s + a, in the order first seen
  int64_t remembered_ = 0;
  std::vector<uint8_t> dead_end_seen_;  ///< |S| x 4
  std::vector<uint32_t> dead_ends_;     ///< (s, a) seen to reach U, as 4 s + a, in the order first seen
  int64_t updates_ = 0;
  std::vector<Transition> batch_;
  // Batch scratch.
  std::vector<uint32_t> idx_;
  std::vector<int> hot0_, hot1_, thot0_, thot1_;
  FloatBuffer q_, tq_, dq_, y_;  // batch scratch, 64-byte aligned
  std::vector<int> boot_;
  std::vector<float> bound_;  ///< bound_[n]: return of reaching the goal n steps on (return_bound)
};

/// One training episode as logged.
struct EpisodeRecord
{
  int episode = 0;  ///< 1-based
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
  double wall_s = 0.0;  ///< seconds since the run started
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
  bool stopped = false;        ///< ended early by the stop condition
};

/// The ε-greedy training loop of docs/mdp.md–4 over a DqnAgent.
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
    return decay_;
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
    return goals_reached_;
  }
  Rng& rng()
  {
    return rng_;
  }

private:
  /// `step` >= 0: `t` is the episode's move number `step`; it and its relabelled copies take their horizons from
  /// horizons_.
  void storeWithHindsight(const Transition& t, bool revisit, int step = -1);
  void storeEpisodeWithHorizons();
  /// break_loops: `greedy_action`, or the best-valued move from ep's state not known to close a loop (or end in U).
  Action breakLoop(const Episode& ep, int goal, Action greedy_action) const;
  uint16_t horizon(int step, int goal_state) const;
  const NavMdp* mdp_;
  DqnAgent* agent_;
  ShortestPaths distances_;
  Rng rng_;
  ActionHook hook_;
  std::function<void(const EpisodeRecord&)> on_episode_;
  std::function<void(const EvalRecord&, const EvaluationResult&)> on_eval_;
  std::function<bool()> should_stop_;
  double epsilon_ = 1.0;
  double decay_ = 1.0;
  int episode_ = 0;
  int64_t env_steps_ = 0;
  std::vector<int> single_starts_;
  std::vector<Transition> walk_;   ///< this episode's moves, until it ends (return_bound)
  std::vector<int32_t> horizons_;  ///< steps x |G|: horizon of move t for goal j, 0 if the episode never got there
  std::vector<int32_t> best_;      ///< |S| x |G|: fewest steps from a state to goal j through later moves (shortcuts)
  std::vector<uint8_t> reached_;   ///< |G|: whether a move of this run has reached goal j
  /// |S| x 4: where each move led when this run made it, -1 never made (break_loops). Not DqnAgent's edge_next_:
  /// that one learns a move when the replay stores it, which with the return bound is at the end of its episode.
  std::vector<int32_t> seen_next_;
  int goals_reached_ = 0;
};

/// Per-episode ε factor of eq. 5.
double epsilonDecayFactor(double epsilon_initial, double epsilon_min, int episodes);
}  // namespace lifelong_nav
