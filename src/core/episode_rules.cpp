// The trainer's episode rules: starts, rewards of stored moves, hindsight copies, schedules (episode_rules.h).
#include "lifelong_nav/episode_rules.h"

#include <algorithm>
#include <cmath>

#include "lifelong_nav/dqn.h"

namespace lifelong_nav
{
float stepReward(const NavMdp& mdp, int state, int action)
{
  return static_cast<float>(mdp.stepReward(state, static_cast<Action>(action), false));
}

Transition relabelled(const NavMdp& mdp, const Transition& t, int goal, bool revisit)
{
  const Rewards& R = mdp.rewards();
  Transition h = t;
  h.goal = goal;
  if (t.next == goal)
  {
    h.reward = static_cast<float>(mdp.goalReward(t.state, static_cast<Action>(t.action)));
    h.done = 1;
  }
  else if (t.next == mdp.map().unknownState())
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

Transition storedMove(const NavMdp& mdp, const DqnConfig& c, int state, int goal, Action a, const StepResult& r,
                      bool& revisit)
{
  Transition t;
  t.state = state;
  t.goal = goal;
  t.next = r.next;
  t.reward = static_cast<float>(r.reward);
  t.action = static_cast<uint8_t>(a);
  t.done = r.terminal ? 1 : 0;  // truncation bootstraps
  revisit = r.revisit;
  if (revisit && c.markov_rewards)
  {
    t.reward = stepReward(mdp, state, static_cast<int>(a));
    revisit = false;
  }
  return t;
}

void hindsightGoals(const NavMdp& mdp, const DqnConfig& c, const Transition& t, Rng& rng, std::vector<int>& goals)
{
  goals.clear();
  if (c.her_goals == 0 || c.fixed_goal >= 0)
    return;
  const std::vector<int>& all = mdp.map().goals();
  auto keep = [&](int g) {
    if (g != t.goal && g != t.state)
      goals.push_back(g);
  };
  if (c.her_goals < 0)
    for (int g : all)
      keep(g);
  else
    for (int k = 0; k < c.her_goals; ++k)
      keep(all[rng.below(static_cast<uint32_t>(all.size()))]);
}

EpisodeSchedule::EpisodeSchedule(const DqnConfig& c)
  : epsilon_min_(c.epsilon_min), lr0_(c.adam.learning_rate), lr_decay_episodes_(c.lr_decay_episodes)
{
  epsilon_end_ = c.epsilon_decay_episodes > 0 ? c.epsilon_decay_episodes : c.episodes;
  decay_ = c.epsilon_decay > 0.0 ? c.epsilon_decay : epsilonDecayFactor(c.epsilon_initial, c.epsilon_min, epsilon_end_);
}

double EpisodeSchedule::next(double epsilon) const
{
  return std::max(epsilon_min_, epsilon * decay_);
}

double EpisodeSchedule::learningRate(int episode) const
{
  if (lr_decay_episodes_ <= 0)
    return lr0_;
  const double past = std::max(0, episode - epsilon_end_);
  return lr0_ / (1.0 + past / lr_decay_episodes_);
}

EpisodeStarts::EpisodeStarts(const NavMdp& mdp, const DqnConfig& c) : mdp_(&mdp), fixed_goal_(c.fixed_goal)
{
  if (fixed_goal_ >= 0)
    for (int s : mdp.startStates())
      if (s != fixed_goal_)
        single_starts_.push_back(s);
}

std::pair<int, int> EpisodeStarts::draw(Rng& rng) const
{
  if (fixed_goal_ < 0)
    return mdp_->sampleStartGoal(rng);
  return { single_starts_[rng.below(static_cast<uint32_t>(single_starts_.size()))], fixed_goal_ };
}

MoveStore::MoveStore(const NavMdp& mdp, const DqnConfig& c, DqnAgent& agent)
  : mdp_(&mdp), config_(&c), agent_(&agent), defer_(c.return_bound), horizons_(mdp, c.bound_shortcuts)
{}

void MoveStore::add(const Transition& t, bool revisit, Rng& rng)
{
  if (defer_)
    walk_.push_back(t);  // stored when the episode ends, with its horizons (markov rewards: no revisit penalty)
  else
    store(t, revisit, -1, rng);
}

void MoveStore::endEpisode(Rng& rng)
{
  if (!defer_)
    return;
  horizons_.compute(walk_);
  for (size_t t = 0; t < walk_.size(); ++t)
    store(walk_[t], false, static_cast<int>(t), rng);
  walk_.clear();
}

void MoveStore::store(const Transition& t, bool revisit, int step, Rng& rng)
{
  Transition own = t;
  if (step >= 0)
    own.horizon = horizons_.of(static_cast<size_t>(step), t.goal);
  agent_->remember(own);
  hindsightGoals(*mdp_, *config_, t, rng, goals_);
  for (int g : goals_)
  {
    Transition h = relabelled(*mdp_, t, g, revisit);
    h.horizon = step >= 0 ? horizons_.of(static_cast<size_t>(step), g) : 0;
    agent_->remember(h);
  }
}
}  // namespace lifelong_nav
