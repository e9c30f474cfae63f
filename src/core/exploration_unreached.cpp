// Unreached-goal exploration (`--explore-unreached 1`, docs/dqn.md "Large maps"): an episode whose goal no move of
// this run has reached yet explores at every step (ε = 1): the network has never been told where that goal is, so
// its greedy walk carries no information.
#include "lifelong_nav/exploration.h"

namespace lifelong_nav
{
namespace
{
class UnreachedExploration : public ExplorationRule
{
public:
  explicit UnreachedExploration(const ExplorationView& view) : run_(view.run)
  {}
  double episodeEpsilon(int goal, double epsilon) const override
  {
    return run_->reached(goal) ? epsilon : 1.0;
  }

private:
  const RunMemory* run_;
};
}  // namespace

std::unique_ptr<ExplorationRule> makeUnreachedExploration(const ExplorationView& view)
{
  return std::unique_ptr<ExplorationRule>(new UnreachedExploration(view));
}
}  // namespace lifelong_nav
