// Untried-first exploration (`--explore-untried 1`, in no profile; docs/dqn.md "Adding an exploration rule" uses it
// as the example): an ε-random action is drawn among the moves from its state that this run has never made, when
// one of them is not excluded by an earlier rule; otherwise the draw is left as it was.
#include "lifelong_nav/exploration.h"

namespace lifelong_nav
{
namespace
{
class UntriedExploration : public ExplorationRule
{
public:
  explicit UntriedExploration(const ExplorationView& view) : run_(view.run), actions_(view.mdp->numActions())
  {}
  void excludeRandom(int state, uint8_t* excluded) const override
  {
    bool untried = false;
    for (int a = 0; a < actions_; ++a)
      untried = untried || (!excluded[a] && run_->movedTo(state, a) < 0);
    if (untried)
      for (int a = 0; a < actions_; ++a)
        excluded[a] |= run_->movedTo(state, a) >= 0 ? 1 : 0;
  }

private:
  const RunMemory* run_;
  int actions_;
};
}  // namespace

std::unique_ptr<ExplorationRule> makeUntriedExploration(const ExplorationView& view)
{
  return std::unique_ptr<ExplorationRule>(new UntriedExploration(view));
}
}  // namespace lifelong_nav
