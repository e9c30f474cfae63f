// Loop breaking (`--break-loops 1`, docs/dqn.md "Large maps"): where the greedy move of a training walk is one this
// run has seen lead to a state the walk has already visited (or into U; moves are deterministic), the walk takes the
// best-valued move not known to, if there is one. Flat values towards a rarely reached goal otherwise make its walks
// swing between two states until truncation and teach nothing.
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exploration.h"

namespace lifelong_nav
{
namespace
{
class LoopBreaking : public ExplorationRule
{
public:
  explicit LoopBreaking(const ExplorationView& view)
    : agent_(view.agent), run_(view.run), unknown_(view.mdp->map().unknownState()), actions_(view.mdp->numActions())
  {}
  Action greedyMove(const Episode& walk, Action greedy) const override
  {
    const int s = walk.state();
    // A move is known to close a loop (or to end in U) when this run has made it and it led there.
    auto closesLoop = [&](int a) {
      const int next = run_->movedTo(s, a);
      return next >= 0 && (next == unknown_ || walk.visited(next));
    };
    if (!closesLoop(static_cast<int>(greedy)))
      return greedy;
    float q[kMaxActions];
    agent_->qValues(s, walk.goal(), q);
    int best = -1;
    for (int a = 0; a < actions_; ++a)  // ties to the lowest index, as greedy()
      if (!closesLoop(a) && (best < 0 || q[a] > q[best]))
        best = a;
    return best < 0 ? greedy : static_cast<Action>(best);
  }

private:
  const DqnAgent* agent_;
  const RunMemory* run_;
  int unknown_;
  int actions_;
};
}  // namespace

std::unique_ptr<ExplorationRule> makeLoopBreaking(const ExplorationView& view)
{
  return std::unique_ptr<ExplorationRule>(new LoopBreaking(view));
}
}  // namespace lifelong_nav
