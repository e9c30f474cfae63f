// The simulator's clock rules (include/lifelong_nav/sim/pacing.h, docs/sim.md "Time").
#include "lifelong_nav/sim/pacing.h"

#include <algorithm>
#include <cmath>

namespace lifelong_nav
{
namespace sim
{
void Periodic::ran(int64_t t_ns)
{
  if (period_ns_ <= 0)
  {
    next_ns_ = t_ns;
    return;
  }
  next_ns_ += period_ns_ * ((t_ns - next_ns_) / period_ns_ + 1);
}

Pacer::Pacer(double real_time_factor, int64_t sim_ns, double wall_s)
  : factor_(real_time_factor), anchor_sim_(sim_ns), anchor_wall_(wall_s)
{
}

Pacer::Decision Pacer::after(int64_t sim_ns, double wall_s)
{
  Decision d;
  if (!(factor_ > 0.0))
    return d;
  const double ahead = static_cast<double>(sim_ns - anchor_sim_) * 1e-9 / factor_ - (wall_s - anchor_wall_);
  if (ahead > 0.0)
    d.sleep_s = ahead;
  else if (ahead < -kMaxLag)
  {
    d.behind = true;
    anchor_wall_ = wall_s;
    anchor_sim_ = sim_ns;
  }
  return d;
}

double clockMinWallPeriod(double clock_max_wall_rate, double real_time_factor, double physics_rate)
{
  const bool cap = clock_max_wall_rate > 0.0 &&
                   (real_time_factor == 0.0 || real_time_factor * physics_rate > clock_max_wall_rate);
  return cap ? 1.0 / clock_max_wall_rate : 0.0;
}

double resumeStart(double saved_s, double saved_wall_s, double saved_pace, double now_wall_s)
{
  if (!std::isfinite(saved_s) || saved_s <= 0.0)
    return -1.0;
  const double since = std::max(0.0, now_wall_s - saved_wall_s);
  const double start = saved_s + 2.0 * std::min(since, 60.0) * std::max(0.0, std::min(saved_pace, 1e5)) + 1.0;
  return std::isfinite(start) ? start : -1.0;
}

double ResumeSaver::save(double sim_s, double wall_s)
{
  const double pace = (sim_s - sim_s_) / (wall_s - wall_s_);
  sim_s_ = sim_s;
  wall_s_ = wall_s;
  return pace;
}

void Lockstep::commanded(const std::string& who, int64_t sim_ns)
{
  last_ns_[who] = sim_ns;
  quiet_.erase(who);
}

bool Lockstep::newcomers(int publishers)
{
  if (publishers == 0)
    last_ns_.clear();
  if (publishers > static_cast<int>(last_ns_.size()) && publishers != waited_for_)
  {
    waited_for_ = publishers;
    return true;
  }
  return false;
}

bool Lockstep::lags(const std::pair<const std::string, int64_t>& c, int64_t next_ns) const
{
  return !quiet_.count(c.first) && next_ns - c.second > period_ns_;
}

bool Lockstep::lagging(int64_t next_ns) const
{
  for (const auto& c : last_ns_)
    if (lags(c, next_ns))
      return true;
  return false;
}

std::vector<std::string> Lockstep::giveUp(int64_t next_ns)
{
  std::vector<std::string> names;
  for (const auto& c : last_ns_)
    if (lags(c, next_ns))
      names.push_back(c.first);
  quiet_.insert(names.begin(), names.end());
  return names;
}
}  // namespace sim
}  // namespace lifelong_nav
