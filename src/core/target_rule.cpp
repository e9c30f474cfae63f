// The trainer's target rules: online bootstrap, target network, double DQN (target_rule.h).
#include "lifelong_nav/target_rule.h"

namespace lifelong_nav
{
float maxValue(const float* q, int num_actions)
{
  int best = 0;
  for (int a = 1; a < num_actions; ++a)
    if (q[a] > q[best])
      best = a;
  return q[best];
}

namespace
{
int argmax(const float* q, int num_actions)
{
  int best = 0;
  for (int a = 1; a < num_actions; ++a)
    if (q[a] > q[best])
      best = a;
  return best;
}

/// V(s′) = max_a′ Q(s′, a′) of the network being trained (the paper's reading of eq. 4).
class OnlineBootstrap : public TargetRule
{
public:
  explicit OnlineBootstrap(int actions) : actions_(actions)
  {}
  bool usesOnlineNext() const override
  {
    return true;
  }
  void values(const float* online_q, const int*, const int*, int count, float* out) override
  {
    for (int k = 0; k < count; ++k)
      out[k] = maxValue(online_q + static_cast<size_t>(actions_) * k, actions_);
  }

private:
  int actions_;
};

/// V(s′) = max_a′ Q_target(s′, a′), the target a hard copy of the online network every `period` updates.
class TargetNetwork : public TargetRule
{
public:
  TargetNetwork(const Mlp& online, int period) : target_(online), period_(period), actions_(online.shape().outputs)
  {}
  bool usesOnlineNext() const override
  {
    return false;
  }
  void values(const float*, const int* hot0, const int* hot1, int count, float* out) override
  {
    const float* q = forward(hot0, hot1, count);
    for (int k = 0; k < count; ++k)
      out[k] = maxValue(q + static_cast<size_t>(actions_) * k, actions_);
  }
  void afterUpdate(const Mlp& online, int64_t updates) override
  {
    if (updates % period_ == 0)
      sync(online);
  }
  void sync(const Mlp& online) override
  {
    target_.params() = online.params();
  }

protected:
  const float* forward(const int* hot0, const int* hot1, int count)
  {
    q_.resize(static_cast<size_t>(actions_) * count);
    target_.forward(hot0, hot1, count, q_.data());
    return q_.data();
  }

  Mlp target_;
  int period_;
  int actions_;
  FloatBuffer q_;
};

/// Double DQN: a* = argmax_a′ Q(s′, a′) of the online network, V(s′) = Q_target(s′, a*).
class DoubleDqn : public TargetNetwork
{
public:
  using TargetNetwork::TargetNetwork;
  bool usesOnlineNext() const override
  {
    return true;
  }
  void values(const float* online_q, const int* hot0, const int* hot1, int count, float* out) override
  {
    const float* q = forward(hot0, hot1, count);
    for (int k = 0; k < count; ++k)
    {
      const int a = argmax(online_q + static_cast<size_t>(actions_) * k, actions_);
      out[k] = q[static_cast<size_t>(actions_) * k + a];
    }
  }
};
}  // namespace

std::unique_ptr<TargetRule> makeTargetRule(const DqnConfig& c, const Mlp& online)
{
  if (c.target_update_period > 0 && c.double_dqn)
    return std::unique_ptr<TargetRule>(new DoubleDqn(online, c.target_update_period));
  if (c.target_update_period > 0)
    return std::unique_ptr<TargetRule>(new TargetNetwork(online, c.target_update_period));
  return std::unique_ptr<TargetRule>(new OnlineBootstrap(online.shape().outputs));
}

float bootstrapDiscount(const NavMdp& mdp, const DqnConfig& c, const Transition& t)
{
  if (mdp.metric())
    return static_cast<float>(mdp.discount(t.state, static_cast<Action>(t.action)));
  return static_cast<float>(c.gamma);
}
}  // namespace lifelong_nav
