#include "lifelong_nav/transfer_trainer.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <utility>

#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/exceptions.h"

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

Policy sourceGreedyPolicy(const TopoMap& source_map, const Mlp& source_network)
{
  const int want = source_map.numStates() + source_map.numGoals();
  if (source_network.shape().inputs != want || source_network.shape().outputs != kNumActions)
    throw ModelError("source model has " + std::to_string(source_network.shape().inputs) + " inputs and " +
                     std::to_string(source_network.shape().outputs) + " outputs; source map '" + source_map.name() +
                     "' (" + source_map.source() + ") needs " + std::to_string(want) + " inputs (|S| + |G|) and " +
                     std::to_string(kNumActions));
  auto net = std::make_shared<const Mlp>(source_network);
  const int num_states = source_map.numStates();
  std::vector<int> goal_index(static_cast<size_t>(num_states), -1);
  for (int s = 0; s < num_states; ++s)
    goal_index[static_cast<size_t>(s)] = source_map.goalIndex(s);
  return [net, num_states, goal_index](int s, int g) {
    float q[kNumActions];
    net->predict(s, num_states + goal_index.at(static_cast<size_t>(g)), q);
    int best = 0;
    for (int a = 1; a < kNumActions; ++a)
      if (q[a] > q[best])
        best = a;
    return static_cast<Action>(best);
  };
}

Mlp warmStartNetwork(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                     const StateMatching& matching, Rng& rng)
{
  MlpShape shape = source_network.shape();
  shape.inputs = target_map.numStates() + target_map.numGoals();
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
  // Everything after W1 (b1, W2, b2, W3, b3) has the same shape in both networks.
  std::copy(sp.begin() + static_cast<long>(sl.b1), sp.end(), tp.begin() + static_cast<long>(tl.b1));
  return net;
}

TransferTrainer::TransferTrainer(const TopoMap& source_map, const Mlp& source_network, const TopoMap& target_map,
                                 DqnConfig target_config, TransferConfig config, uint64_t seed)
  : source_map_(&source_map)
  , target_map_(&target_map)
  , config_(std::move(config))
  , seed_(seed)
  , matching_(source_map, target_map, config_.matching)
  , mdp_(target_map)
{
  requireSharedStates(matching_, source_map, target_map);
  source_policy_ = sourceGreedyPolicy(source_map, source_network);
  beta0_ = config_.beta0_from_source_success ? sourceSuccessOnTarget(target_map, matching_, source_policy_)
                                             : matching_.beta0();
  if (target_config.episodes <= 0)
    throw ArgumentError("transfer: episodes must be > 0, got " + std::to_string(target_config.episodes));
  if (config_.eval_every < 0)
    throw ArgumentError("transfer: --eval-every must be >= 0, got " + std::to_string(config_.eval_every));
  target_config.eval_every = config_.eval_every;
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
                                    makeBetaSchedule(config_.variant, beta0_, decay, config_.beta_min)));
}

TransferTrainer::~TransferTrainer() = default;

TransferResult TransferTrainer::run()
{
  TransferResult res;
  const TreeDistances distances(*target_map_);
  auto record_eval = [&](const EvalRecord& e) {
    res.evals.push_back(e);
    if (on_eval_)
      on_eval_(e);
  };
  if (config_.eval_every > 0)
  {
    const EvaluationResult ev = evaluate(mdp_, distances, agent_->policy());
    EvalRecord e;
    e.episode = 0;
    e.test_success_rate = ev.testSuccessRate();
    e.optimal_path_rate = ev.optimalPathRate();
    record_eval(e);
  }

  Trainer trainer(mdp_, *agent_, seed_);
  const Policy target_greedy = agent_->policy();
  StepChoiceCounts current;
  EeeStepChooser* chooser = chooser_.get();
  trainer.setActionHook([&, chooser](const StepContext& ctx, Rng& rng, Action& a) {
    if (ctx.step == 0)
      chooser->beginEpisode(ctx.episode - 1);
    const StepDecision d = chooser->choose(ctx.state, ctx.goal, ctx.epsilon, rng, target_greedy);
    current.add(d.choice);
    res.choices.add(d.choice);
    a = d.action;
    return true;
  });
  trainer.setEpisodeCallback([&](const EpisodeRecord& rec) {
    TransferEpisodeRecord r;
    r.episode = rec;
    r.beta = chooser->beta();
    r.choices = current;
    current = StepChoiceCounts();
    res.log.push_back(r);
    if (on_episode_)
      on_episode_(r);
  });
  trainer.setEvalCallback([&](const EvalRecord& e, const EvaluationResult&) { record_eval(e); });
  res.train = trainer.run();

  std::vector<int> success;
  success.reserve(res.log.size());
  for (const TransferEpisodeRecord& r : res.log)
    success.push_back(r.episode.success ? 1 : 0);
  res.metrics.jumpstart = jumpstart(success, config_.window);
  res.metrics.time_to_threshold = timeToThreshold(success, config_.threshold, config_.window);
  res.metrics.time_to_converge = timeToConverge(res.evals);
  res.final_evaluation = evaluate(mdp_, distances, agent_->policy());
  return res;
}

namespace
{
std::string fmt(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}
}  // namespace

std::string trainingCsv(const std::vector<TransferEpisodeRecord>& log)
{
  std::ostringstream out;
  out << "episode,epsilon,beta,reward,success,steps,choice_experience,choice_explore,choice_exploit\n";
  for (const TransferEpisodeRecord& r : log)
    out << r.episode.episode << ',' << fmt(r.episode.epsilon) << ',' << fmt(r.beta) << ',' << fmt(r.episode.reward)
        << ',' << (r.episode.success ? 1 : 0) << ',' << r.episode.steps << ',' << r.choices.experience << ','
        << r.choices.exploration << ',' << r.choices.exploitation << '\n';
  return out.str();
}

std::string evaluationCsv(const std::vector<EvalRecord>& evals)
{
  std::ostringstream out;
  out << "episode,test_success_rate,optimal_path_rate\n";
  for (const EvalRecord& e : evals)
    out << e.episode << ',' << fmt(e.test_success_rate) << ',' << fmt(e.optimal_path_rate) << '\n';
  return out.str();
}
}  // namespace lifelong_nav
