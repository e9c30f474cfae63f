// The trainer's replay sampler: plain, and with dead-end samples (replay_sampler.h).
#include "lifelong_nav/replay_sampler.h"

#include <algorithm>

#include "lifelong_nav/episode_rules.h"

namespace lifelong_nav
{
DeadEndMemory::DeadEndMemory(const NavMdp& mdp)
  : unknown_(mdp.map().unknownState())
  , actions_(mdp.numActions())
  , seen_(static_cast<size_t>(mdp.numActions()) * mdp.numStates(), 0)
{}

void DeadEndMemory::note(const Transition& t)
{
  if (t.next != unknown_)
    return;
  const size_t key = static_cast<size_t>(actions_) * static_cast<size_t>(t.state) + t.action;
  if (!seen_[key])
  {
    seen_[key] = 1;
    moves_.push_back(static_cast<uint32_t>(key));
  }
}

void ReplaySampler::sample(Rng& rng, int batch, std::vector<Transition>& out)
{
  out.resize(static_cast<size_t>(batch));
  buffer_.sample(rng, batch, idx_);
  for (size_t b = 0; b < idx_.size(); ++b)
    out[b] = buffer_[idx_[b]];
}

DeadEndReplay::DeadEndReplay(size_t capacity, const NavMdp& mdp, const DeadEndMemory& dead_ends, int per_batch,
                             int fixed_goal)
  : ReplaySampler(capacity), mdp_(&mdp), dead_ends_(&dead_ends), per_batch_(per_batch), fixed_goal_(fixed_goal)
{}

void DeadEndReplay::sample(Rng& rng, int batch, std::vector<Transition>& out)
{
  const int from_dead_ends = dead_ends_->size() == 0 ? 0 : std::min(per_batch_, batch);
  ReplaySampler::sample(rng, batch - from_dead_ends, out);
  out.resize(static_cast<size_t>(batch));
  const TopoMap& map = mdp_->map();
  const std::vector<int>& goals = map.goals();
  const uint32_t G = static_cast<uint32_t>(goals.size());
  for (int b = batch - from_dead_ends; b < batch; ++b)
  {
    const uint32_t key = dead_ends_->at(rng.below(static_cast<uint32_t>(dead_ends_->size())));
    Transition t;
    t.state = static_cast<int32_t>(key / static_cast<uint32_t>(dead_ends_->actions()));
    t.action = static_cast<uint8_t>(key % static_cast<uint32_t>(dead_ends_->actions()));
    t.next = map.unknownState();
    int goal = fixed_goal_;
    if (fixed_goal_ < 0)
    {
      const int own = map.goalIndex(t.state);
      if (own >= 0 && G > 1)
      {
        const uint32_t k = rng.below(G - 1);
        goal = goals[k >= static_cast<uint32_t>(own) ? k + 1 : k];
      }
      else
        goal = goals[rng.below(G)];
    }
    out[static_cast<size_t>(b)] = relabelled(*mdp_, t, goal, false);
  }
}

std::unique_ptr<ReplaySampler> makeReplaySampler(const DqnConfig& c, const NavMdp& mdp, const DeadEndMemory& dead_ends)
{
  if (c.dead_end_samples > 0)
    return std::unique_ptr<ReplaySampler>(
        new DeadEndReplay(c.replay_capacity, mdp, dead_ends, c.dead_end_samples, c.fixed_goal));
  return std::unique_ptr<ReplaySampler>(new ReplaySampler(c.replay_capacity));
}
}  // namespace lifelong_nav
