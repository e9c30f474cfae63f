// DQN agent and training loop. The batch update stacks s and s' into one forward pass when the online network
// provides the bootstrap values, so the hidden-layer GEMM runs once on 2·B columns instead of twice on B.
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
  const Rewards& R = mdp.rewards();
  if (c.value_cap && (R.step > 0.0 || R.revisit > 0.0 || R.unknown > 0.0))
    throw ArgumentError("DQN: the value cap (--value-cap) needs every reward but the goal's to be <= 0");
  if (c.bound_shortcuts && !c.return_bound)
    throw ArgumentError("DQN: --bound-shortcuts shortens the return bound's horizons and needs --return-bound 1");
  if (mdp.metric() && c.gamma != mdp.gamma())
    throw ArgumentError("DQN: the MDP of graph map '" + mdp.map().name() + "' weighs its steps for gamma " +
                        std::to_string(mdp.gamma()) + " but the configuration has " + std::to_string(c.gamma) +
                        " (build NavMdp with the configuration's gamma)");
  if (mdp.metric() && c.return_bound)
    throw ArgumentError("DQN: the return bound (--return-bound) counts unit steps and does not hold on graph map '" +
                        mdp.map().name() + "', whose steps last their edge's length (docs/mdp.md)");
  if (c.return_bound && (!c.markov_rewards || c.replay_distinct))
    throw ArgumentError("DQN: the return bound (--return-bound) needs --markov-rewards 1 and the time-ordered replay "
                        "(--replay-distinct 0): with the revisit penalty in the targets a walk's return is no bound");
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

// A transition relabelled for another goal: reward and done follow from s' (eq. 8), the revisit penalty only
// when the episode paid it and the caller keeps it; on a graph map the step's cost is weighted by its length.
Transition relabelled(const Transition& t, int goal, const NavMdp& mdp, bool revisit)
{
  const Rewards& R = mdp.rewards();
  const int unknown = mdp.map().unknownState();
  Transition h = t;
  h.goal = goal;
  if (t.next == goal)
  {
    h.reward = static_cast<float>(mdp.goalReward(t.state, static_cast<Action>(t.action)));
    h.done = 1;
  }
  else if (t.next == unknown)
  {
    h.reward = static_cast<float>(R.unknown);
    h.done = 1;
  }
  else
  {
    h.reward = static_cast<float>(mdp.stepReward(t.state, static_cast<Action>(t.action), revisit));
    h.done = 0;
  }
  return h;
}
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
  : mdp_(&mdp),
    config_(config),
    online_(network),
    adam_(network.numParams(), config.adam),
    replay_(config.replay_distinct ? 1 : config.replay_capacity)
{
  checkConfig(mdp, config);
  const MlpShape want = shapeFor(mdp, config);
  if (network.shape().inputs != want.inputs || network.shape().outputs != want.outputs)
    throw ArgumentError("DQN: network has " + std::to_string(network.shape().inputs) + " inputs, the map needs " +
                        std::to_string(want.inputs));
  config_.hidden = network.shape().hidden;
  if (config_.target_update_period > 0)
    target_.reset(new Mlp(online_));
  if (config_.replay_distinct)
    edge_next_.assign(static_cast<size_t>(mdp.numActions() * mdp.numStates()), -1);
  dead_end_seen_.assign(static_cast<size_t>(mdp.numActions() * mdp.numStates()), 0);
  if (config_.return_bound)
  {
    // bound_[1] = R_goal, bound_[n] = R_step + γ bound_[n - 1]: every step of the walk pays the step reward.
    const Rewards& R = mdp.rewards();
    bound_.assign(static_cast<size_t>(mdp.maxSteps()) + 1, 0.f);
    double b = R.goal;
    for (size_t n = 1; n < bound_.size(); ++n)
    {
      bound_[n] = static_cast<float>(b);
      b = R.step + config_.gamma * b;
    }
  }
}

void DqnAgent::remember(const Transition& t)
{
  ++remembered_;
  if (t.next == mdp_->map().unknownState())
  {
    const size_t key = static_cast<size_t>(mdp_->numActions() * t.state + t.action);
    if (!dead_end_seen_[key])
    {
      dead_end_seen_[key] = 1;
      dead_ends_.push_back(static_cast<uint32_t>(key));
    }
  }
  if (!config_.replay_distinct)
  {
    replay_.add(t);
    return;
  }
  const size_t key = static_cast<size_t>(mdp_->numActions() * t.state + t.action);
  if (edge_next_[key] < 0)
  {
    edge_next_[key] = t.next;
    edges_.push_back(static_cast<uint32_t>(key));
  }
}

void DqnAgent::syncTarget()
{
  if (target_)
    target_->params() = online_.params();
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

Action DqnAgent::epsilonGreedy(int state, int goal_state, double epsilon, Rng& rng, const uint8_t* excluded,
                               bool* explored) const
{
  const bool random = rng.uniform() < epsilon;
  if (explored)
    *explored = random;
  if (!random)
    return greedy(state, goal_state);
  if (excluded)
  {
    Action open[kMaxActions];
    uint32_t n = 0;
    for (int a = 0; a < mdp_->numActions(); ++a)
      if (!excluded[a])
        open[n++] = static_cast<Action>(a);
    if (n > 0)
      return open[rng.below(n)];
  }
  return static_cast<Action>(rng.below(static_cast<uint32_t>(mdp_->numActions())));
}

Policy DqnAgent::policy() const
{
  return [this](int s, int g) { return greedy(s, g); };
}

bool DqnAgent::ready() const
{
  const int64_t stored = config_.replay_distinct ? remembered_ : static_cast<int64_t>(replay_.size());
  return stored >= std::max(config_.learning_starts, 1) && config_.updates_per_step > 0;
}

double DqnAgent::update(Rng& rng)
{
  const FlushDenormals ftz;
  const int B = config_.batch_size;
  const int A = mdp_->numActions();
  const bool single = config_.fixed_goal >= 0;
  batch_.resize(static_cast<size_t>(B));
  // A remembered (s, a) with a goal drawn uniformly from G other than s, rewarded for that goal (eq. 8, no revisit).
  const TopoMap& map = mdp_->map();
  auto fromMemory = [&](uint32_t key, int next, Transition& t) {
    t.state = static_cast<int32_t>(key / static_cast<uint32_t>(A));
    t.action = static_cast<uint8_t>(key % static_cast<uint32_t>(A));
    t.next = next;
    t.horizon = 0;
    int goal = config_.fixed_goal;
    if (!single)
    {
      const std::vector<int>& goals = map.goals();
      const uint32_t G = static_cast<uint32_t>(goals.size());
      const int own = map.goalIndex(t.state);
      if (own >= 0 && G > 1)
      {
        const uint32_t k = rng.below(G - 1);
        goal = goals[k >= static_cast<uint32_t>(own) ? k + 1 : k];
      }
      else
        goal = goals[rng.below(G)];
    }
    t = relabelled(t, goal, *mdp_, false);
  };
  if (config_.replay_distinct)
  {
    for (Transition& t : batch_)
    {
      const uint32_t key = edges_[rng.below(static_cast<uint32_t>(edges_.size()))];
      fromMemory(key, edge_next_[key], t);
    }
  }
  else
  {
    const int from_dead_ends = dead_ends_.empty() ? 0 : std::min(config_.dead_end_samples, B);
    replay_.sample(rng, B - from_dead_ends, idx_);
    for (int b = 0; b < B - from_dead_ends; ++b)
      batch_[static_cast<size_t>(b)] = replay_[idx_[static_cast<size_t>(b)]];
    for (int b = B - from_dead_ends; b < B; ++b)
      fromMemory(dead_ends_[rng.below(static_cast<uint32_t>(dead_ends_.size()))], map.unknownState(),
                 batch_[static_cast<size_t>(b)]);
  }

  // Columns 0..B-1: s. When the online net bootstraps (no target net) or selects (double DQN), the
  // non-terminal s' follow in columns B.. of the same forward.
  const bool online_next = !target_ || config_.double_dqn;
  hot0_.resize(static_cast<size_t>(2 * B));
  hot1_.resize(static_cast<size_t>(2 * B));
  thot0_.clear();
  thot1_.clear();
  boot_.clear();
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
    }
  }
  const int K = static_cast<int>(boot_.size());
  int cols = B;
  if (online_next)
  {
    std::copy(thot0_.begin(), thot0_.end(), hot0_.begin() + B);
    std::copy(thot1_.begin(), thot1_.end(), hot1_.begin() + B);
    cols += K;
  }
  q_.resize(static_cast<size_t>(A * cols));
  online_.forward(hot0_.data(), single ? nullptr : hot1_.data(), cols, q_.data());

  // Bootstrap values max_a' Q'(s', a') for the non-terminal samples.
  y_.resize(static_cast<size_t>(B));
  for (int b = 0; b < B; ++b)
    y_[static_cast<size_t>(b)] = batch_[static_cast<size_t>(b)].reward;
  if (K > 0)
  {
    const float gamma = static_cast<float>(config_.gamma);
    const bool metric = mdp_->metric();
    const float ceiling = static_cast<float>(mdp_->rewards().goal);
    if (target_)
    {
      tq_.resize(static_cast<size_t>(A * K));
      target_->forward(thot0_.data(), single ? nullptr : thot1_.data(), K, tq_.data());
    }
    for (int k = 0; k < K; ++k)
    {
      float next;
      if (!target_)
      {
        const float* q = &q_[static_cast<size_t>(A * (B + k))];
        next = q[static_cast<int>(greedyAction(q, A))];
      }
      else if (config_.double_dqn)
      {
        const int a = static_cast<int>(greedyAction(&q_[static_cast<size_t>(A * (B + k))], A));
        next = tq_[static_cast<size_t>(A * k + a)];
      }
      else
      {
        const float* q = &tq_[static_cast<size_t>(A * k)];
        next = q[static_cast<int>(greedyAction(q, A))];
      }
      if (config_.value_cap)
        next = std::min(next, ceiling);
      const size_t b = static_cast<size_t>(boot_[static_cast<size_t>(k)]);
      // A graph map's step lasts its edge's length: its discount is γ^ρ (NavMdp::discount, docs/mdp.md).
      const float discount =
          metric ? static_cast<float>(mdp_->discount(batch_[b].state, static_cast<Action>(batch_[b].action))) : gamma;
      y_[b] += discount * next;
      if (!bound_.empty())  // return_bound: no lower than the walk's own return to the goal
      {
        const size_t n = std::min<size_t>(batch_[b].horizon, bound_.size() - 1);
        if (n >= 2)
          y_[b] = std::max(y_[b], bound_[n]);
      }
    }
  }

  // Eq. 4 averaged over the batch: L = 1/B Σ (Q(s,a) − y)²; dL/dQ(s,a) = 2 (Q − y) / B, zero elsewhere.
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

  const MlpLayout& L = online_.layout();
  if (config_.sparse_adam)
    adam_.stepSparse(online_.params().data(), online_.grads().data(), L.w1, static_cast<size_t>(config_.hidden),
                     online_.touchedInputs(), L.b1);
  else
    adam_.step(online_.params().data(), online_.grads().data());

  ++updates_;
  if (target_ && updates_ % config_.target_update_period == 0)
    syncTarget();
  return loss / B;
}

// ---------------------------------------------------------------------------------------------------------

Trainer::Trainer(const NavMdp& mdp, DqnAgent& agent, uint64_t seed)
  : mdp_(&mdp), agent_(&agent), distances_(mdp.map()), rng_(seed)
{
  const DqnConfig& c = agent.config();
  epsilon_ = c.epsilon_initial;
  decay_ = c.epsilon_decay > 0.0
               ? c.epsilon_decay
               : epsilonDecayFactor(c.epsilon_initial, c.epsilon_min,
                                    c.epsilon_decay_episodes > 0 ? c.epsilon_decay_episodes : c.episodes);
  if (c.fixed_goal >= 0)
    for (int s : mdp.startStates())
      if (s != c.fixed_goal)
        single_starts_.push_back(s);
  reached_.assign(mdp.map().goals().size(), 0);
  if (c.break_loops)
    seen_next_.assign(static_cast<size_t>(mdp.numStates()) * static_cast<size_t>(mdp.numActions()), -1);
}

void Trainer::storeWithHindsight(const Transition& t, bool revisit, int step)
{
  if (step >= 0)
  {
    Transition own = t;
    own.horizon = horizon(step, t.goal);
    agent_->remember(own);
  }
  else
    agent_->remember(t);
  const DqnConfig& c = agent_->config();
  if (c.her_goals == 0 || c.fixed_goal >= 0 || c.replay_distinct)
    return;
  const std::vector<int>& goals = mdp_->map().goals();
  auto relabel = [&](int g) {
    if (g == t.goal || g == t.state)
      return;
    Transition h = relabelled(t, g, *mdp_, revisit);
    h.horizon = step >= 0 ? horizon(step, g) : 0;
    agent_->remember(h);
  };
  if (c.her_goals < 0)
  {
    for (int g : goals)
      relabel(g);
  }
  else
  {
    for (int k = 0; k < c.her_goals; ++k)
      relabel(goals[rng_.below(static_cast<uint32_t>(goals.size()))]);
  }
}

uint16_t Trainer::horizon(int step, int goal_state) const
{
  const TopoMap& map = mdp_->map();
  const int j = map.goalIndex(goal_state);
  if (j < 0)
    return 0;
  const int h = horizons_[static_cast<size_t>(step) * map.goals().size() + static_cast<size_t>(j)];
  return static_cast<uint16_t>(std::min(h, 65535));
}

void Trainer::storeEpisodeWithHorizons()
{
  // Backwards over the episode, for every goal j, the horizon of move t: 1 when its s' is g_j, else 1 + the
  // horizon from s': the walk's own (that of move t + 1) or, with shortcuts, the fewest over every later move out
  // of s' (best_). 0 (kNever) when no later move reached g_j.
  const TopoMap& map = mdp_->map();
  const bool shortcuts = agent_->config().bound_shortcuts;
  const size_t T = walk_.size(), G = map.goals().size();
  constexpr int32_t kNever = 0;
  horizons_.assign(T * G, kNever);
  if (shortcuts && best_.empty())
    best_.assign(static_cast<size_t>(mdp_->numStates()) * G, kNever);
  for (size_t t = T; t-- > 0;)
  {
    const Transition& m = walk_[t];
    int32_t* h = &horizons_[t * G];
    const int arrived = map.goalIndex(m.next);
    for (size_t j = 0; j < G; ++j)
    {
      int32_t from_next = kNever;  // steps from s' to g_j through the moves after t
      if (shortcuts)
        from_next = best_[static_cast<size_t>(m.next) * G + j];
      else if (t + 1 < T)  // move t + 1 leaves s'
        from_next = horizons_[(t + 1) * G + j];
      h[j] = static_cast<int>(j) == arrived ? 1 : (from_next == kNever ? kNever : from_next + 1);
    }
    if (shortcuts)
    {
      int32_t* best = &best_[static_cast<size_t>(m.state) * G];
      for (size_t j = 0; j < G; ++j)
        if (h[j] != kNever && (best[j] == kNever || h[j] < best[j]))
          best[j] = h[j];
    }
  }
  for (size_t t = 0; t < T; ++t)
    storeWithHindsight(walk_[t], false, static_cast<int>(t));
  if (shortcuts)  // only the rows of states the walk left were set
    for (const Transition& m : walk_)
      std::fill_n(best_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(m.state) * G), G, kNever);
  walk_.clear();
}

Action Trainer::breakLoop(const Episode& ep, int goal, Action greedy_action) const
{
  const int s = ep.state();
  const int A = mdp_->numActions();
  const int32_t* seen = &seen_next_[static_cast<size_t>(s) * static_cast<size_t>(A)];
  const int unknown = mdp_->map().unknownState();
  // A move is known to close a loop (or to end in U) when this run has made it and it led there.
  auto closesLoop = [&](int a) { return seen[a] >= 0 && (seen[a] == unknown || ep.visited(seen[a])); };
  if (!closesLoop(static_cast<int>(greedy_action)))
    return greedy_action;
  float q[kMaxActions];
  agent_->qValues(s, goal, q);
  int best = -1;
  for (int a = 0; a < A; ++a)  // ties to the lowest index, as greedy()
    if (!closesLoop(a) && (best < 0 || q[a] > q[best]))
      best = a;
  return best < 0 ? greedy_action : static_cast<Action>(best);
}

EpisodeRecord Trainer::runEpisode()
{
  const DqnConfig& c = agent_->config();
  ++episode_;
  int start, goal;
  if (c.fixed_goal >= 0)
  {
    goal = c.fixed_goal;
    start = single_starts_[rng_.below(static_cast<uint32_t>(single_starts_.size()))];
  }
  else
  {
    const auto sg = mdp_->sampleStartGoal(rng_);
    start = sg.first;
    goal = sg.second;
  }
  if (c.lr_decay_episodes > 0)
  {
    const int eps_end = c.epsilon_decay_episodes > 0 ? c.epsilon_decay_episodes : c.episodes;
    const double past = std::max(0, episode_ - eps_end);
    agent_->setLearningRate(c.adam.learning_rate / (1.0 + past / c.lr_decay_episodes));
  }
  Episode ep(*mdp_, start, goal);
  const TopoMap& map = mdp_->map();
  // explore_unreached: no move has reached this goal yet, so its greedy walk knows nothing; explore throughout.
  const double epsilon = c.explore_unreached && !reached_[static_cast<size_t>(map.goalIndex(goal))] ? 1.0 : epsilon_;
  int hook_steps = 0, random_steps = 0;
  StepContext ctx;
  ctx.episode = episode_;
  ctx.goal = goal;
  ctx.epsilon = epsilon;
  while (!ep.done())
  {
    const int s = ep.state();
    ctx.state = s;
    ctx.step = ep.steps();
    Action a;
    if (hook_ && hook_(ctx, rng_, a))
      ++hook_steps;
    else
    {
      const uint8_t* known_bad = c.explore_safe ? agent_->knownDeadEnds(s) : nullptr;
      bool explored = false;
      a = agent_->epsilonGreedy(s, goal, epsilon, rng_, known_bad, &explored);
      random_steps += explored;
      if (c.break_loops && !explored)
        a = breakLoop(ep, goal, a);
    }
    const StepResult r = ep.step(a);
    ++env_steps_;
    if (c.break_loops)
      seen_next_[static_cast<size_t>(s) * static_cast<size_t>(mdp_->numActions()) + static_cast<size_t>(a)] = r.next;
    const int reached = map.goalIndex(r.next);
    if (reached >= 0 && !reached_[static_cast<size_t>(reached)])
    {
      reached_[static_cast<size_t>(reached)] = 1;
      ++goals_reached_;
    }
    Transition t;
    t.state = s;
    t.goal = goal;
    t.next = r.next;
    t.reward = static_cast<float>(r.reward);
    t.action = static_cast<uint8_t>(a);
    t.done = r.terminal ? 1 : 0;  // truncation bootstraps
    bool revisit = r.revisit;
    if (revisit && c.markov_rewards)
    {
      t.reward = static_cast<float>(mdp_->stepReward(s, a, false));
      revisit = false;
    }
    if (c.return_bound)
      walk_.push_back(t);  // stored when the episode ends, with its horizons
    else
      storeWithHindsight(t, revisit);
    if (agent_->ready())
      for (int k = 0; k < c.updates_per_step; ++k)
        agent_->update(rng_);
  }
  if (c.return_bound)
    storeEpisodeWithHorizons();
  EpisodeRecord rec;
  rec.episode = episode_;
  rec.epsilon = epsilon;
  rec.reward = ep.totalReward();
  rec.success = ep.reachedGoal();
  rec.steps = ep.steps();
  rec.start = start;
  rec.goal = goal;
  rec.random_steps = random_steps;
  rec.hook_steps = hook_steps;
  epsilon_ = std::max(c.epsilon_min, epsilon_ * decay_);
  return rec;
}

TrainingRun Trainer::run()
{
  const DqnConfig& c = agent_->config();
  const auto t0 = std::chrono::steady_clock::now();
  TrainingRun res;
  const int64_t steps0 = env_steps_, updates0 = agent_->updates();
  for (int e = 0; e < c.episodes; ++e)
  {
    EpisodeRecord rec = runEpisode();
    res.episodes_log.push_back(rec);
    if (on_episode_)
      on_episode_(rec);
    if (c.eval_every > 0 && c.fixed_goal < 0 && (episode_ % c.eval_every == 0 || e + 1 == c.episodes))
    {
      const EvaluationResult ev = evaluate(*mdp_, distances_, agent_->policy());
      EvalRecord er;
      er.episode = episode_;
      er.test_success_rate = ev.testSuccessRate();
      er.optimal_path_rate = ev.optimalPathRate();
      er.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      er.goals_reached = goals_reached_;
      res.evals.push_back(er);
      if (on_eval_)
        on_eval_(er, ev);
      if (ev.optimal == ev.pairs && ev.pairs > 0)
      {
        if (res.converged_episode < 0)
          res.converged_episode = episode_;
        if (c.stop_when_optimal)
          break;
      }
    }
    if (should_stop_ && should_stop_())
    {
      res.stopped = true;
      break;
    }
  }
  res.episodes = static_cast<int>(res.episodes_log.size());
  res.env_steps = env_steps_ - steps0;
  res.updates = agent_->updates() - updates0;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}
}  // namespace lifelong_nav
