#include "lifelong_nav/profiles.h"

#include <algorithm>
#include <cmath>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
namespace
{
// The paper's three maps, recognised by their sizes (names vary between copies).
struct PaperMap
{
  int states, goals, hidden, episodes;
};
constexpr PaperMap kPaperMaps[] = {{15, 8, 48, 2200}, {53, 28, 128, 12000}, {108, 18, 190, 56000}};

const PaperMap* paperMap(const TopoMap& map)
{
  for (const PaperMap& p : kPaperMaps)
    if (p.states == map.numStates() && p.goals == map.numGoals())
      return &p;
  return nullptr;
}
}  // namespace

int paperHiddenSize(const TopoMap& map)
{
  if (const PaperMap* p = paperMap(map))
    return p->hidden;
  return static_cast<int>(std::ceil(1.5 * (map.numStates() + map.numGoals())));
}

int paperEpisodes(const TopoMap& map)
{
  if (const PaperMap* p = paperMap(map))
    return p->episodes;
  const double e = 2200.0 * std::pow(map.numStates() / 15.0, 1.64);
  return std::max(2200, static_cast<int>(std::ceil(e / 100.0)) * 100);
}

DqnConfig paperProfile(const TopoMap& map)
{
  DqnConfig c;
  c.profile = "paper";
  c.hidden = paperHiddenSize(map);
  c.episodes = paperEpisodes(map);
  c.gamma = 0.95;
  c.adam.learning_rate = 0.001;
  c.batch_size = 32;
  c.replay_capacity = 50000;  // not given in the paper
  c.learning_starts = 32;
  c.updates_per_step = 1;
  c.epsilon_initial = 1.0;
  c.epsilon_min = 0.1;
  return c;
}

DqnConfig fastProfile(const TopoMap& map)
{
  DqnConfig c = paperProfile(map);
  c.profile = "fast";
  // Hindsight relabelling with every goal is what makes this profile work (docs/dqn.md, ablation). A target
  // network (with or without double DQN) was part of the first design; the ablation showed it only slows
  // convergence here, so the online network bootstraps as in the paper.
  c.double_dqn = false;
  c.target_update_period = 0;
  c.her_goals = -1;
  // Random actions skip moves already seen to end in U, so exploring walks last instead of dying in a few steps
  // and reach the far destinations (docs/dqn.md, ablation). Greedy actions and the MDP are unchanged.
  c.explore_safe = true;
  c.sparse_adam = true;
  c.adam.learning_rate = 0.002;
  c.batch_size = 64;
  // Every env step stores |G| + 1 transitions, and an exploring episode can now last |S| steps: keep at least
  // 64 such episodes. On the paper's maps 200 000 is the larger; on a 333-state maze a 200 000 buffer forgot
  // the far destinations again (docs/dqn.md).
  const size_t per_step = static_cast<size_t>(map.numGoals()) + 1;
  c.replay_capacity = std::max<size_t>(200000, 64 * static_cast<size_t>(map.numStates()) * per_step);
  c.learning_starts = 256;
  // An upper bound; the run stops at the first evaluation with every test pair optimal.
  c.episodes = std::max(1000, c.episodes / 4);
  c.epsilon_decay_episodes = std::max(200, c.episodes / 10);
  c.eval_every = std::max(20, map.numStates());
  c.stop_when_optimal = true;
  return c;
}

DqnConfig profileByName(const std::string& name, const TopoMap& map)
{
  if (name == "paper")
    return paperProfile(map);
  if (name == "fast")
    return fastProfile(map);
  throw ArgumentError("unknown profile '" + name + "' (expected paper or fast)");
}
}  // namespace lifelong_nav
