// Safe exploration (`--explore-safe 1`, docs/dqn.md): ε-random actions skip the (state, action) pairs this run's
// replay has seen lead to U (transitions are deterministic, so one sighting is proof); greedy actions unchanged.
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exploration.h"

namespace lifelong_nav
{
namespace
{
class SafeExploration : public ExplorationRule
{
public:
  explicit SafeExploration(const ExplorationView& view) : agent_(view.agent), actions_(view.mdp->numActions())
  {}
  void excludeRandom(int state, uint8_t* excluded) const override
  {
    const uint8_t* known = agent_->knownDeadEnds(state);
    for (int a = 0; a < actions_; ++a)
      excluded[a] |= known[a];
  }

private:
  const DqnAgent* agent_;
  int actions_;
};
}  // namespace

std::unique_ptr<ExplorationRule> makeSafeExploration(const ExplorationView& view)
{
  return std::unique_ptr<ExplorationRule>(new SafeExploration(view));
}
}  // namespace lifelong_nav
