#include "lifelong_nav/transfer_trainer.h"

#include <algorithm>
#include <functional>
#include <cstdio>
#include <memory>
#include <sstream>
#include <utility>

#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/training_memory.h"

namespace lifelong_nav
{
double jumpstart(const std::vector<int>& success, int window)
{
  const size_t n = std::min(success.size(), static_cast<size_t>(window > 0 ? window : 0));
  if (n == 0)
    return -1.0;
  double sum = 0.0;
  for (size_t k = 0; k < n; ++k)
    sum += success[k];
  return sum / static_cast<double>(n);
}

int timeToThreshold(const std::vector<int>& success, double threshold, int window)
{
  if (window <= 0)
    return -1;
  // Integer window sums, so that 42.5 % of 100 is exactly 42.5 and the comparison is not a rounding accident.
  long sum = 0;
  for (size_t k = 0; k < success.size(); ++k)
  {
    sum += success[k];
    if (k >= static_cast<size_t>(window))
      sum -= success[k - static_cast<size_t>(window)];
    if (k + 1 >= static_cast<size_t>(window) && static_cast<double>(sum) >= threshold * window - 1e-9)
      return static_cast<int>(k + 1);
  }
  return -1;
}

int timeToConverge(const std::vector<EvalRecord>& evals)
{
  for (const EvalRecord& e : evals)
    if (e.test_success_rate >= 1.0 - 1e-12)
      return e.episode;
  return -1;
}

double sameSlotLayout(const TopoMap& source_map, const TopoMap& target_map, const StateMatching& matching)
{
  if (!source_map.isGraph() || !target_map.isGraph() || source_map.numActions() != target_map.numActions())
    return 0.0;
  int matched = 0, same = 0;
  for (int t = 0; t < target_map.numNodes(); ++t)
  {
    const int s = matching.sourceState(t);
    if (s < 0 || s >= source_map.numNodes())
      continue;
    ++matched;
    const std::vector<int>& ts = target_map.slots(t);
    const std::vector<int>& ss = source_map.slots(s);
    bool equal = ts.size() == ss.size();
    for (size_t k = 0; equal && k < ts.size(); ++k)
    {
      if ((ts[k] < 0) != (ss[k] < 0))
        equal = false;
      else if (ts[k] >= 0)
        equal = target_map.stateName(target_map.edges()[static_cast<size_t>(ts[k])].other(t)) ==
                source_map.stateName(source_map.edges()[static_cast<size_t>(ss[k])].other(s));
    }
    same += equal ? 1 : 0;
  }
  return matched > 0 ? static_cast<double>(same) / matched : 0.0;
}

Mlp warmStartNetwork(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                     const StateMatching& matching, Rng& rng)
{
  MlpShape shape = source_network.shape();
  shape.inputs = target_map.numStates() + target_map.numGoals();
  shape.outputs = target_map.numActions();
  Mlp net(shape);
  net.initialize(rng);
  const MlpLayout& sl = source_network.layout();
  const MlpLayout& tl = net.layout();
  const auto& sp = source_network.params();
  auto& tp = net.params();
  const size_t h = static_cast<size_t>(shape.hidden);
  // W1 is h × n column-major: input column j lives at w1 + j·h.
  auto copy_column = [&](int from, int to) {
    std::copy(sp.begin() + static_cast<long>(sl.w1 + static_cast<size_t>(from) * h),
              sp.begin() + static_cast<long>(sl.w1 + static_cast<size_t>(from + 1) * h),
              tp.begin() + static_cast<long>(tl.w1 + static_cast<size_t>(to) * h));
  };
  for (int t = 0; t < target_map.numStates(); ++t)
  {
    const int s = matching.sourceState(t);
    if (s >= 0)
      copy_column(s, t);
  }
  for (int gi = 0; gi < target_map.numGoals(); ++gi)
  {
    const int tg = target_map.goals()[static_cast<size_t>(gi)];
    const int sg = matching.sourceGoalState(tg);
    if (sg >= 0)
      copy_column(source_map.numStates() + source_map.goalIndex(sg), target_map.numStates() + gi);
  }
  // b1, W2 and b2 have the same shape in both networks. W3 and b3 too between two tree maps, whose actions share
  // their names. A graph map's outputs are its edge slots (docs/mdp.md): the output layer is copied only where the
  // slots mean the same moves at most matched nodes (sameSlotLayout), as on a map with a corridor cut out
  // (docs/lifelong.md); elsewhere it starts from its own initialisation.
  const bool same_actions = (!source_map.isGraph() && !target_map.isGraph()) ||
                            sameSlotLayout(source_map, target_map, matching) >= kWarmOutputLayerShare;
  std::copy(sp.begin() + static_cast<long>(sl.b1), same_actions ? sp.end() : sp.begin() + static_cast<long>(sl.w3),
            tp.begin() + static_cast<long>(tl.b1));
  return net;
}

TransferTrainer::TransferTrainer(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                                 DqnConfig target_config, TransferConfig config, uint64_t seed)
  : source_map_(&source_map)
  , target_map_(&target_map)
  , config_(std::move(config))
  , seed_(seed)
  , matching_(source_map, target_map, config_.matching)
  , mdp_(target_map, Rewards(), target_config.gamma)
{
  requireSharedStates(matching_, source_map, target_map);
  source_policy_ = greedyPolicy(source_map, source_network);
  beta0_ = config_.beta0_from_source_success ? sourceSuccessOnTarget(target_map, matching_, source_policy_,
                                                                    ActionMapping(source_map, target_map))
                                             : matching_.beta0();
  if (target_config.episodes <= 0)
    throw ArgumentError("transfer: episodes must be > 0, got " + std::to_string(target_config.episodes));
  checkTrainingFits(target_map, target_config, 1);  // the source network is held beside the trained one
  if (config_.epsilon_from_beta)
  {
    target_config.epsilon_initial = std::max(0.05, 1.0 - beta0_);
    target_config.epsilon_min = 0.1 * target_config.epsilon_initial;
  }
  if (config_.warm_start)
  {
    target_config.hidden = source_network.shape().hidden;
    Rng init(seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
    agent_.reset(new DqnAgent(mdp_, target_config,
                              warmStartNetwork(source_map, source_network, target_map, matching_, init)));
  }
  else
  {
    agent_.reset(new DqnAgent(mdp_, target_config, seed));
  }
  const int decay = config_.beta_decay_episodes > 0      ? config_.beta_decay_episodes
                    : target_config.epsilon_decay_episodes > 0 ? target_config.epsilon_decay_episodes
                                                               : target_config.episodes;
  chooser_.reset(new EeeStepChooser(matching_, source_policy_,
                                    makeBetaSchedule(config_.variant, beta0_, decay, config_.beta_min),
                                    ActionMapping(source_map, target_map)));
}

TransferTrainer::~TransferTrainer() = default;

TransferResult TransferTrainer::run()
{
  TransferResult res;
  const ShortestPaths distances(*target_map_);
  auto record_eval = [&](const EvalRecord& e) {
    res.evals.push_back(e);
    if (on_eval_)
      on_eval_(e);
  };
  if (agent_->config().eval_every > 0)
  {
    const EvaluationResult ev = evaluate(mdp_, distances, agent_->policy());
    EvalRecord e;
    e.episode = 0;
    e.test_success_rate = ev.testSuccessRate();
    e.optimal_path_rate = ev.optimalPathRate();
    record_eval(e);
  }

  Trainer trainer(mdp_, *agent_, seed_);
  EeeStepChooser* chooser = chooser_.get();
  // Experience comes from the chooser; every other step is the trainer's own ε-greedy step (with its exploration
  // options), so that variant `none` is exactly `train` with the same profile and seed.
  trainer.setActionHook([chooser](const StepContext& ctx, Rng& rng, Action& a) {
    if (ctx.step == 0)
      chooser->beginEpisode(ctx.episode - 1);
    return chooser->experience(ctx.state, ctx.goal, rng, &a);
  });
  trainer.setEpisodeCallback([&](const EpisodeRecord& rec) {
    EpisodeRecord r = rec;
    r.beta = chooser->beta();
    res.choices.add(r);
    res.log.push_back(r);
    if (on_episode_)
      on_episode_(r);
  });
  trainer.setEvalCallback([&](const EvalRecord& e, const EvaluationResult&) { record_eval(e); });
  if (should_stop_)
    trainer.setStopCondition(should_stop_);
  res.train = trainer.run();

  std::vector<int> success;
  success.reserve(res.log.size());
  for (const EpisodeRecord& r : res.log)
    success.push_back(r.success ? 1 : 0);
  res.metrics.jumpstart = jumpstart(success, config_.window);
  res.metrics.time_to_threshold = timeToThreshold(success, config_.threshold, config_.window);
  res.metrics.time_to_converge = timeToConverge(res.evals);
  res.final_evaluation = evaluate(mdp_, distances, agent_->policy());
  return res;
}

namespace
{
using TransferRule = OptionRule<std::function<void(TransferConfig&, const std::string&)>>;

const std::vector<TransferRule>& transferRules()
{
  static const std::vector<TransferRule> r = {
    { { "threshold", "training success threshold of time_to_threshold (default 0.425, the paper's)" },
      [](TransferConfig& c, const std::string& v) { c.threshold = parseRealOption("threshold", v, 0.0, 1.0); } },
    { { "window", "episodes of the jumpstart and of the moving training success (default 100)" },
      [](TransferConfig& c, const std::string& v) {
        c.window = static_cast<int>(parseIntegerOption("window", v, 1, 100000000));
      } },
    { { "beta-episodes", "episodes over which beta decays to beta_min (default: epsilon's)" },
      [](TransferConfig& c, const std::string& v) {
        c.beta_decay_episodes = static_cast<int>(parseIntegerOption("beta-episodes", v, 1, 100000000));
      } },
    { { "beta-min", "final beta (default 0.1 * beta0)" },
      [](TransferConfig& c, const std::string& v) { c.beta_min = parseRealOption("beta-min", v, 0.0, 1.0); } },
    { { "warm-start", "0|1: beyond the paper: start from the source weights of shared states and goals", true },
      [](TransferConfig& c, const std::string& v) { c.warm_start = parseFlagOption("warm-start", v); } },
    { { "epsilon-from-beta", "0|1: beyond the paper: epsilon from max(0.05, 1 - beta0) down to a tenth of that", true },
      [](TransferConfig& c, const std::string& v) { c.epsilon_from_beta = parseFlagOption("epsilon-from-beta", v); } },
    { { "match-position", "0|1: beyond the paper: also match renamed nodes by position", true },
      [](TransferConfig& c, const std::string& v) { c.matching.by_position = parseFlagOption("match-position", v); } },
    { { "position-tolerance", "metres within which --match-position matches (default 0.05)" },
      [](TransferConfig& c, const std::string& v) {
        c.matching.position_tolerance = parseRealOption("position-tolerance", v, 0.0, 1e6);
      } },
    { { "beta0-from", "names: eq. 7 (default); source-success, beyond the paper: the source's success on the target" },
      [](TransferConfig& c, const std::string& v) {
        if (v != "names" && v != "source-success")
          throw ArgumentError("option '--beta0-from' must be names or source-success, got '" + v + "'");
        c.beta0_from_source_success = v == "source-success";
      } },
  };
  return r;
}
}  // namespace

const std::vector<ConfigOption>& transferOptions()
{
  static const std::vector<ConfigOption> options = optionsOf(transferRules());
  return options;
}

TransferConfig resolveTransferConfig(const std::string& variant, const ConfigOverrides& options)
{
  TransferConfig c;
  c.variant = transferVariantFromString(variant);
  const ConfigOverrides training = trainingOptions(options);
  for (const auto& kv : options)
  {
    if (const TransferRule* rule = findOption(transferRules(), kv.first))
      rule->apply(c, kv.second);
    else if (!training.count(kv.first))
      throw ArgumentError("unknown transfer option '--" + kv.first + "'");
  }
  if (c.epsilon_from_beta && (training.count("epsilon-init") || training.count("epsilon-min")))
    throw ArgumentError("option '--epsilon-from-beta' sets epsilon itself; do not combine it with "
                        "'--epsilon-init'/'--epsilon-min'");
  if (training.count("fixed-goal"))
    throw ArgumentError("option '--fixed-goal' trains a single-goal network; a transfer needs a goal-conditioned one");
  return c;
}

void StepChoiceCounts::add(const EpisodeRecord& episode)
{
  experience += episode.hook_steps;
  exploration += episode.random_steps;
  exploitation += episode.steps - episode.hook_steps - episode.random_steps;
}
}  // namespace lifelong_nav
