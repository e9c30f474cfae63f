// The DQN agent and the training loop, each a loop over the trainer's parts (docs/dqn.md, "The trainer's parts").
// The batch update stacks s and s' into one forward pass when the target rule reads the online network, so the
// hidden-layer GEMM runs once on B + K columns instead of twice.
#include "lifelong_nav/dqn.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "lifelong_nav/exceptions.h"

#if defined(__SSE__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

namespace lifelong_nav
{
namespace
{
MlpShape shapeFor(const NavMdp& mdp, const DqnConfig& c)
{
  MlpShape s;
  s.inputs = c.fixed_goal >= 0 ? mdp.numStates() : mdp.inputSize();
  s.hidden = c.hidden;
  s.outputs = mdp.numActions();
  return s;
}

void checkConfig(const NavMdp& mdp, const DqnConfig& c)
{
  if (c.hidden <= 0)
    throw ArgumentError("DQN: hidden size must be positive, got " + std::to_string(c.hidden));
  if (c.batch_size <= 0)
    throw ArgumentError("DQN: batch size must be positive, got " + std::to_string(c.batch_size));
  if (c.replay_capacity == 0)
    throw ArgumentError("DQN: replay capacity must be positive");
  if (c.updates_per_step < 0)
    throw ArgumentError("DQN: updates per step must be >= 0");
  if (!(c.gamma >= 0.0 && c.gamma <= 1.0))
    throw ArgumentError("DQN: gamma must be in [0, 1], got " + std::to_string(c.gamma));
  if (!(c.epsilon_initial > 0.0 && c.epsilon_min > 0.0 && c.epsilon_min <= c.epsilon_initial &&
        c.epsilon_initial <= 1.0))
    throw ArgumentError("DQN: need 0 < epsilon_min <= epsilon_initial <= 1");
  if (!(c.epsilon_decay >= 0.0 && c.epsilon_decay <= 1.0))
    throw ArgumentError("DQN: epsilon decay factor must be in (0, 1], got " + std::to_string(c.epsilon_decay));
  if (c.dead_end_samples < 0 || c.lr_decay_episodes < 0)
    throw ArgumentError("DQN: dead-end samples and learning-rate decay episodes must be >= 0");
  if (c.fixed_goal >= mdp.numStates())
    throw ArgumentError("DQN: fixed goal " + std::to_string(c.fixed_goal) + " is not a state");
  for (const std::string& key : c.exploration)
    if (std::none_of(explorationRules().begin(), explorationRules().end(),
                     [&](const ExplorationEntry& e) { return key == e.key; }))
      throw ArgumentError("DQN: unknown exploration rule '" + key + "'");
  if (mdp.metric() && c.gamma != mdp.gamma())
    throw ArgumentError("DQN: the MDP of graph map '" + mdp.map().name() + "' weighs its steps for gamma " +
                        std::to_string(mdp.gamma()) + " but the configuration has " + std::to_string(c.gamma) +
                        " (build NavMdp with the configuration's gamma)");
  if (c.bound_shortcuts && !c.return_bound)
    throw ArgumentError("DQN: --bound-shortcuts shortens the return bound's horizons and needs --return-bound 1");
  if (c.return_bound && !c.markov_rewards)
    throw ArgumentError("DQN: the return bound (--return-bound) needs --markov-rewards 1: with the revisit penalty "
                        "in the targets a walk's return is no bound");
}

// Adam's first moment of a W1 column decays by β1 every step the column is not sampled and reaches the denormal
// range after ~800 steps; denormal arithmetic is ~100x slower on x86, which made Adam half of the update time.
// Updates therefore run with flush-to-zero / denormals-are-zero (as TensorFlow does), restored afterwards.
class FlushDenormals
{
public:
  FlushDenormals()
  {
#if defined(__SSE__)
    saved_ = _mm_getcsr();
    _mm_setcsr(saved_ | 0x8040);  // FTZ | DAZ
#endif
  }
  ~FlushDenormals()
  {
#if defined(__SSE__)
    _mm_setcsr(saved_);
#endif
  }

private:
  unsigned saved_ = 0;
};
}  // namespace

Action greedyAction(const float* q, int num_actions)
{
  int best = 0;
  for (int a = 1; a < num_actions; ++a)
    if (q[a] > q[best])
      best = a;
  return static_cast<Action>(best);
}

Action greedyAction(const Mlp& network, int hot0, int hot1)
{
  float q[kMaxActions];
  network.predict(hot0, hot1, q);
  return greedyAction(q, network.shape().outputs);
}

Policy greedyPolicy(const TopoMap& map, const Mlp& network)
{
  const int want = map.numStates() + map.numGoals();
  if (network.shape().inputs != want || network.shape().outputs != map.numActions())
    throw ModelError("model has " + std::to_string(network.shape().inputs) + " inputs and " +
                     std::to_string(network.shape().outputs) + " outputs; map '" + map.name() + "' (" + map.source() +
                     ") needs " + std::to_string(want) + " inputs (|S| + |G|) and " +
                     std::to_string(map.numActions()) + " (its actions)");
  auto net = std::make_shared<const Mlp>(network);
  const int num_states = map.numStates();
  std::vector<int> goal_index(static_cast<size_t>(num_states), -1);
  for (int s = 0; s < num_states; ++s)
    goal_index[static_cast<size_t>(s)] = map.goalIndex(s);
  return [net, num_states, goal_index](int s, int g) {
    return greedyAction(*net, s, num_states + goal_index.at(static_cast<size_t>(g)));
  };
}

double epsilonDecayFactor(double epsilon_initial, double epsilon_min, int episodes)
{
  if (episodes <= 0)
    return 1.0;
  return std::pow(epsilon_min / epsilon_initial, 1.0 / episodes);
}

DqnAgent::DqnAgent(const NavMdp& mdp, const DqnConfig& config, uint64_t seed)
  : DqnAgent(mdp, config, Mlp(shapeFor(mdp, (checkConfig(mdp, config), config))))
{
  // Weights come from their own stream so that changing how the trainer draws does not change the init.
  Rng init(seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
  online_.initialize(init);
  syncTarget();
}

DqnAgent::DqnAgent(const NavMdp& mdp, const DqnConfig& config, const Mlp& network)
  : mdp_(&mdp), config_(config), online_(network), adam_(network.numParams(), config.adam), dead_ends_(mdp)
{
  checkConfig(mdp, config);
  const MlpShape want = shapeFor(mdp, config);
  if (network.shape().inputs != want.inputs || network.shape().outputs != want.outputs)
    throw ArgumentError("DQN: network has " + std::to_string(network.shape().inputs) + " inputs, the map needs " +
                        std::to_string(want.inputs));
  config_.hidden = network.shape().hidden;
  sampler_ = makeReplaySampler(config_, mdp, dead_ends_);
  target_rule_ = makeTargetRule(config_, online_);
  if (config_.return_bound)
    bound_.reset(new ReturnBound(mdp, config_.gamma));
}

DqnAgent::~DqnAgent() = default;

void DqnAgent::remember(const Transition& t)
{
  dead_ends_.note(t);
  sampler_->add(t);
}

void DqnAgent::syncTarget()
{
  target_rule_->sync(online_);
}

void DqnAgent::hotIndices(int state, int goal_state, int& hot0, int& hot1) const
{
  if (config_.fixed_goal >= 0)
  {
    hot0 = state;
    hot1 = -1;
    return;
  }
  const auto idx = mdp_->inputIndices(state, goal_state);
  hot0 = idx.first;
  hot1 = idx.second;
}

void DqnAgent::qValues(int state, int goal_state, float* q) const
{
  int h0, h1;
  hotIndices(state, goal_state, h0, h1);
  online_.predict(h0, h1, q);
}

Action DqnAgent::greedy(int state, int goal_state) const
{
  int h0, h1;
  hotIndices(state, goal_state, h0, h1);
  return greedyAction(online_, h0, h1);
}

Policy DqnAgent::policy() const
{
  return [this](int s, int g) { return greedy(s, g); };
}

bool DqnAgent::ready() const
{
  return static_cast<int64_t>(replay().size()) >= std::max(config_.learning_starts, 1) && config_.updates_per_step > 0;
}

double DqnAgent::update(Rng& rng)
{
  const FlushDenormals ftz;
  sampler_->sample(rng, config_.batch_size, batch_);
  encodeBatch();
  forwardBatch();
  bootstrapTargets();
  const double loss = backwardBatch();
  const MlpLayout& L = online_.layout();
  if (config_.sparse_adam)
    adam_.stepSparse(online_.params().data(), online_.grads().data(), L.w1, static_cast<size_t>(config_.hidden),
                     online_.touchedInputs(), L.b1);
  else
    adam_.step(online_.params().data(), online_.grads().data());
  ++updates_;
  target_rule_->afterUpdate(online_, updates_);
  return loss;
}

void DqnAgent::encodeBatch()
{
  // Columns 0..B-1: s; the bootstrapped (not done) samples' s' in thot*, in batch order, with their discounts.
  const int B = config_.batch_size;
  hot0_.resize(static_cast<size_t>(2 * B));
  hot1_.resize(static_cast<size_t>(2 * B));
  thot0_.clear();
  thot1_.clear();
  boot_.clear();
  discount_.clear();
  for (int b = 0; b < B; ++b)
  {
    const Transition& t = batch_[static_cast<size_t>(b)];
    hotIndices(t.state, t.goal, hot0_[static_cast<size_t>(b)], hot1_[static_cast<size_t>(b)]);
    if (!t.done)
    {
      int h0, h1;
      hotIndices(t.next, t.goal, h0, h1);
      boot_.push_back(b);
      thot0_.push_back(h0);
      thot1_.push_back(h1);
      discount_.push_back(bootstrapDiscount(*mdp_, config_, t));
    }
  }
}

void DqnAgent::forwardBatch()
{
  // When the target rule reads the online network, the s' columns follow s in the same forward pass.
  const int B = config_.batch_size, K = static_cast<int>(boot_.size());
  int cols = B;
  if (target_rule_->usesOnlineNext())
  {
    std::copy(thot0_.begin(), thot0_.end(), hot0_.begin() + B);
    std::copy(thot1_.begin(), thot1_.end(), hot1_.begin() + B);
    cols += K;
  }
  q_.resize(static_cast<size_t>(mdp_->numActions() * cols));
  online_.forward(hot0_.data(), config_.fixed_goal >= 0 ? nullptr : hot1_.data(), cols, q_.data());
}

void DqnAgent::bootstrapTargets()
{
  // y = r, plus d · V(s') for the bootstrapped samples, then no lower than the return bound.
  const int B = config_.batch_size, K = static_cast<int>(boot_.size());
  y_.resize(static_cast<size_t>(B));
  for (int b = 0; b < B; ++b)
    y_[static_cast<size_t>(b)] = batch_[static_cast<size_t>(b)].reward;
  if (K == 0)
    return;
  next_value_.resize(static_cast<size_t>(K));
  const int A = mdp_->numActions();
  const float* online_next = target_rule_->usesOnlineNext() ? &q_[static_cast<size_t>(A * B)] : nullptr;
  target_rule_->values(online_next, thot0_.data(), config_.fixed_goal >= 0 ? nullptr : thot1_.data(), K,
                       next_value_.data());
  for (int k = 0; k < K; ++k)
  {
    const size_t b = static_cast<size_t>(boot_[static_cast<size_t>(k)]);
    y_[b] += discount_[static_cast<size_t>(k)] * next_value_[static_cast<size_t>(k)];
    if (bound_)
      bound_->apply(batch_[b].horizon, y_[b]);
  }
}

double DqnAgent::backwardBatch()
{
  // Eq. 4 averaged over the batch: L = 1/B Σ (Q(s,a) − y)²; dL/dQ(s,a) = 2 (Q − y) / B, zero elsewhere.
  const int B = config_.batch_size, A = mdp_->numActions();
  dq_.assign(static_cast<size_t>(A * B), 0.f);
  double loss = 0.0;
  for (int b = 0; b < B; ++b)
  {
    const int a = batch_[static_cast<size_t>(b)].action;
    const float err = q_[static_cast<size_t>(A * b + a)] - y_[static_cast<size_t>(b)];
    loss += static_cast<double>(err) * err;
    dq_[static_cast<size_t>(A * b + a)] = 2.f * err / static_cast<float>(B);
  }
  online_.backward(dq_.data(), B);
  return loss / B;
}

// ---------------------------------------------------------------------------------------------------------

Trainer::Trainer(const NavMdp& mdp, DqnAgent& agent, uint64_t seed)
  : mdp_(&mdp),
    agent_(&agent),
    distances_(mdp.map()),
    rng_(seed),
    schedule_(agent.config()),
    starts_(mdp, agent.config()),
    run_memory_(mdp.map()),
    exploration_(agent.config(), ExplorationView{ &mdp, &agent, &run_memory_ }),
    store_(mdp, agent.config(), agent),
    epsilon_(agent.config().epsilon_initial)
{}

EpisodeRecord Trainer::runEpisode()
{
  ++episode_;
  const std::pair<int, int> start_goal = starts_.draw(rng_);
  if (schedule_.decaysLearningRate())
    agent_->setLearningRate(schedule_.learningRate(episode_));
  Episode walk(*mdp_, start_goal.first, start_goal.second);
  EpisodeRecord rec;
  rec.episode = episode_;
  rec.epsilon = exploration_.episodeEpsilon(start_goal.second, epsilon_);
  rec.start = start_goal.first;
  rec.goal = start_goal.second;
  StepContext ctx;
  ctx.episode = episode_;
  ctx.goal = rec.goal;
  ctx.epsilon = rec.epsilon;
  while (!walk.done())
    step(walk, ctx, rec);
  store_.endEpisode(rng_);
  rec.reward = walk.totalReward();
  rec.success = walk.reachedGoal();
  rec.steps = walk.steps();
  epsilon_ = schedule_.next(epsilon_);
  return rec;
}

void Trainer::step(Episode& walk, StepContext& ctx, EpisodeRecord& rec)
{
  const int s = walk.state();
  ctx.state = s;
  ctx.step = walk.steps();
  Action a;
  if (hook_ && hook_(ctx, rng_, a))
    ++rec.hook_steps;
  else
  {
    bool explored = false;
    a = exploration_.choose(walk, ctx.epsilon, rng_, explored);
    rec.random_steps += explored;
  }
  const StepResult r = walk.step(a);
  ++env_steps_;
  run_memory_.record(s, a, r.next);
  bool revisit = false;
  const Transition t = storedMove(*mdp_, agent_->config(), s, ctx.goal, a, r, revisit);
  store_.add(t, revisit, rng_);
  if (agent_->ready())
    for (int k = 0; k < agent_->config().updates_per_step; ++k)
      agent_->update(rng_);
}

bool Trainer::evaluateNow(int e, TrainingRun& res, const std::function<double()>& seconds)
{
  const DqnConfig& c = agent_->config();
  if (c.eval_every <= 0 || c.fixed_goal >= 0 || (episode_ % c.eval_every != 0 && e + 1 != c.episodes))
    return false;
  // The stop condition is polled at every greedy step of the evaluation too, so that a cancel is honoured within
  // one rollout step however large the map (docs/ros_api.md, "Bounded work"); a cut evaluation is not recorded.
  bool cut = false;
  const Policy greedy = agent_->policy();
  const PartialPolicy stoppable = [&](int s, int g, Action* a) {
    if (cut || (should_stop_ && should_stop_()))  // once cut, every remaining pair ends at its first step
      return !(cut = true);
    *a = greedy(s, g);
    return true;
  };
  const EvaluationResult ev = evaluate(*mdp_, distances_, stoppable);
  if (cut)
  {
    res.stopped = true;
    return true;
  }
  EvalRecord er;
  er.episode = episode_;
  er.test_success_rate = ev.testSuccessRate();
  er.optimal_path_rate = ev.optimalPathRate();
  er.wall_s = seconds();
  er.goals_reached = goalsReached();
  res.evals.push_back(er);
  if (c.keep_best)
    noteForKeepBest(er, res.evals.size() == 1);
  if (on_eval_)
    on_eval_(er, ev);
  if (ev.optimal != ev.pairs || ev.pairs == 0)
    return false;
  if (res.converged_episode < 0)
    res.converged_episode = episode_;
  return c.stop_when_optimal;
}

void Trainer::noteForKeepBest(const EvalRecord& er, bool first)
{
  // Better: more optimal routes, then more test successes. A tie keeps the earlier network.
  if (first || er.optimal_path_rate > best_eval_.optimal_path_rate ||
      (er.optimal_path_rate == best_eval_.optimal_path_rate && er.test_success_rate > best_eval_.test_success_rate))
  {
    best_eval_ = er;
    best_.reset(new Mlp(agent_->network()));
  }
}

void Trainer::restoreBest(TrainingRun& res)
{
  // Only where the last evaluation was worse: a run that ended at its best, or was stopped, keeps its network.
  if (!best_ || res.stopped || best_eval_.episode == res.evals.back().episode)
    return;
  agent_->network() = *best_;
  res.kept_episode = best_eval_.episode;
}

TrainingRun Trainer::run()
{
  const DqnConfig& c = agent_->config();
  const auto t0 = std::chrono::steady_clock::now();
  const std::function<double()> seconds = [&t0]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  TrainingRun res;
  best_.reset();
  const int64_t steps0 = env_steps_, updates0 = agent_->updates();
  for (int e = 0; e < c.episodes; ++e)
  {
    EpisodeRecord rec = runEpisode();
    res.episodes_log.push_back(rec);
    if (on_episode_)
      on_episode_(rec);
    if (evaluateNow(e, res, seconds) || res.stopped)
      break;
    if (should_stop_ && should_stop_())
    {
      res.stopped = true;
      break;
    }
  }
  restoreBest(res);
  res.episodes = static_cast<int>(res.episodes_log.size());
  res.env_steps = env_steps_ - steps0;
  res.updates = agent_->updates() - updates0;
  res.wall_s = seconds();
  return res;
}
}  // namespace lifelong_nav
