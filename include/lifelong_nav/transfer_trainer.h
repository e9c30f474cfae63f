/// @file transfer_trainer.h
/// A β-decay transfer run (docs/transfer.md): a new DQN agent sized for the target map, trained by the DQN trainer with the
/// EEE step choice plugged into its action hook, logged per episode (ε, β, step choices) and evaluated periodically,
/// plus the Taylor & Stone metrics (jumpstart, time-to-threshold, time-to-converge).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/mlp.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/transfer.h"

namespace lifelong_nav
{
/// Transfer options. Defaults are the paper's (`paper` profile): name matching, fresh target network.
struct TransferConfig
{
  TransferVariant variant = TransferVariant::BetaDecay;
  /// Episodes over which β decays from β₀ to β_min (0: like ε — the profile's ε decay episodes, else the run's).
  int beta_decay_episodes = 0;
  double beta_min = -1.0;  ///< negative: 0.1 · β₀
  MatchOptions matching;   ///< by_position is beyond the paper
  /// Beyond the paper: start the target network from the source weights — the first-layer columns of matched
  /// states and goals and all deeper layers (the target hidden size is then the source's). Unmatched columns keep
  /// their random initialisation.
  bool warm_start = false;
  /// Beyond the paper: explore only as much as the map is new — ε from max(0.05, 1 − β₀) down to a tenth of that
  /// (the paper's 1.0 → 0.1 ratio), instead of the profile's ε schedule. Meant for use with warm_start: a warm
  /// network already knows the shared part, and ε = 1 would spend hundreds of episodes unlearning it.
  bool epsilon_from_beta = false;
  /// Beyond the paper: β₀ = the source agent's testing success on the target map (sourceSuccessOnTarget) instead
  /// of eq. 7's share of surviving names; it sets the β schedule and, with epsilon_from_beta, ε.
  bool beta0_from_source_success = false;
  double threshold = 0.425;  ///< training success threshold of time-to-threshold
  int window = 100;          ///< episodes of the jumpstart and of the moving training success
};

/// The transfer options resolveTransferConfig() knows, by the transfer tool's names (docs/transfer.md).
const std::vector<ConfigOption>& transferOptions();

/// The one resolution of a transfer's own options: `variant` ("none", "no-beta", "constant-beta", "beta-decay") and
/// the transfer options among `options` (flags as "1"/"0"); the training options among them (configOptions(),
/// profiles.h) are left to resolveConfig(). Throws ArgumentError on an unknown option or value, and when
/// `epsilon-from-beta` meets an explicit `epsilon-init`/`epsilon-min` (it sets ε itself).
TransferConfig resolveTransferConfig(const std::string& variant, const ConfigOverrides& options);

/// Counts of step choices over a run: experience (the source action), exploration (ε-random), exploitation.
struct StepChoiceCounts
{
  int64_t experience = 0;
  int64_t exploration = 0;
  int64_t exploitation = 0;
  /// Add one episode's steps, as the trainer recorded them.
  void add(const EpisodeRecord& episode);
  int64_t total() const
  {
    return experience + exploration + exploitation;
  }
};

/// Taylor & Stone metrics; a negative value means "never reached" (null in JSON, None in Python).
struct TransferMetrics
{
  double jumpstart = -1.0;     ///< mean training success over the first `window` episodes
  int time_to_threshold = -1;  ///< first episode k ≥ window whose `window`-episode moving success ≥ threshold
  int time_to_converge = -1;   ///< first evaluation episode with 100 % testing success
};

/// Mean of the first `window` successes (fewer if the run is shorter); -1 when empty.
double jumpstart(const std::vector<int>& success, int window = 100);
/// First 1-based episode k ≥ window at which the mean success of episodes k−window+1..k ≥ threshold; -1 if never.
int timeToThreshold(const std::vector<int>& success, double threshold = 0.425, int window = 100);
/// First evaluation episode with testing success 100 %; -1 if never.
int timeToConverge(const std::vector<EvalRecord>& evals);

struct TransferResult
{
  TrainingRun train;                          ///< the trainer's result (its evals exclude episode 0)
  std::vector<EpisodeRecord> log;             ///< one per episode, with β and the step choices
  std::vector<EvalRecord> evals;              ///< episode 0 first, then every eval_every, then the last
  StepChoiceCounts choices;                   ///< over the whole run
  TransferMetrics metrics;
  EvaluationResult final_evaluation;
};

/// The share of the matched nodes at which every action slot of `target_map` leads to the node of the same name as
/// the source's slot of that index, between two graph maps (0 when either is a tree map or the numbers of actions
/// differ). 1 between a map and the
/// same map with a corridor cut out, except at the corridor's two ends (docs/lifelong.md).
double sameSlotLayout(const TopoMap& source_map, const TopoMap& target_map, const StateMatching& matching);

/// Warm start copies a graph map's output layer when sameSlotLayout() is at least this: the slots then mean the same
/// moves at nearly every node, and only the nodes where they differ are relearned.
constexpr double kWarmOutputLayerShare = 0.75;

/// Warm start: a target network of `target_shape` (hidden must equal the source's) with the source's weights copied
/// for matched states and goals and for the hidden layers; the output layer too between two tree maps, and between
/// graph maps whose slots mean the same moves (kWarmOutputLayerShare); other weights from `rng` (Glorot).
Mlp warmStartNetwork(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                     const StateMatching& matching, Rng& rng);

class TransferTrainer
{
public:
  /// Throws MapError when the maps share no node, ModelError when the source network does not fit the source
  /// map, ArgumentError on a bad configuration. The maps and the network must outlive the trainer.
  TransferTrainer(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                  DqnConfig target_config, TransferConfig config, uint64_t seed);
  ~TransferTrainer();

  const StateMatching& matching() const
  {
    return matching_;
  }
  /// The β₀ the run uses: eq. 7 (names), or the source's success on the target with beta0_from_source_success.
  double beta0() const
  {
    return beta0_;
  }
  /// Eq. 7's β₀ from the names, whichever the run uses.
  double beta0Names() const
  {
    return matching_.beta0();
  }
  const DqnAgent& agent() const
  {
    return *agent_;
  }
  const DqnConfig& targetConfig() const
  {
    return agent_->config();
  }
  const TransferConfig& config() const
  {
    return config_;
  }
  /// The β schedule of the variant (β ≡ 0 for `none`, ≡ 1 for `no-beta`).
  const BetaDecaySchedule& schedule() const
  {
    return chooser_->schedule();
  }

  /// Called after every episode and after every evaluation (progress reporting, CSV writing).
  void setEpisodeCallback(std::function<void(const EpisodeRecord&)> cb)
  {
    on_episode_ = std::move(cb);
  }
  void setEvalCallback(std::function<void(const EvalRecord&)> cb)
  {
    on_eval_ = std::move(cb);
  }

  /// Polled after every episode; true ends the run early (a cancelled goal).
  void setStopCondition(std::function<bool()> stop)
  {
    should_stop_ = std::move(stop);
  }

  /// Train for the configured episodes (fewer when the profile stops at convergence or the stop condition holds).
  TransferResult run();

private:
  const TopoMap* source_map_;
  const TopoMap* target_map_;
  TransferConfig config_;
  uint64_t seed_;
  StateMatching matching_;
  double beta0_ = 0.0;
  NavMdp mdp_;
  Policy source_policy_;
  std::unique_ptr<DqnAgent> agent_;
  std::unique_ptr<EeeStepChooser> chooser_;
  std::function<void(const EpisodeRecord&)> on_episode_;
  std::function<void(const EvalRecord&)> on_eval_;
  std::function<bool()> should_stop_;
};

}  // namespace lifelong_nav
