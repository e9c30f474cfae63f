/// @file pacing.h
/// The simulator's clock rules, free of ROS (docs/sim.md, "Time"): how tb3_sim_node paces steps at a real-time
/// factor, spaces periodic outputs on the sim clock, caps /clock in wall time, waits for its controllers in lockstep,
/// and continues the clock of a simulator it replaces (~clock_resume). The node only reads the clocks and acts.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace lifelong_nav
{
namespace sim
{
/// An output due every `period_ns` of sim time. After it ran at `t`, the next is the first one after `t`: a loop
/// that fell behind skips what it missed instead of publishing a burst.
class Periodic
{
public:
  Periodic(int64_t period_ns, int64_t first_ns) : period_ns_(period_ns), next_ns_(first_ns) {}
  bool due(int64_t t_ns) const
  {
    return t_ns >= next_ns_;
  }
  void ran(int64_t t_ns);
  int64_t next() const
  {
    return next_ns_;
  }

private:
  int64_t period_ns_, next_ns_;
};

/// Pacing at a real-time factor > 0: sim time `anchor_sim` is due at wall time `anchor_wall`.
class Pacer
{
public:
  static constexpr double kMaxLag = 0.25;  ///< s (wall) behind the pace after which it re-anchors
  Pacer(double real_time_factor, int64_t sim_ns, double wall_s);
  struct Decision
  {
    double sleep_s = 0.0;  ///< wall seconds to sleep before the next step
    bool behind = false;   ///< more than kMaxLag behind: re-anchored here rather than racing to catch up in a burst
  };
  /// A step has reached `sim_ns` at wall time `wall_s`.
  Decision after(int64_t sim_ns, double wall_s);

private:
  double factor_;
  int64_t anchor_sim_;
  double anchor_wall_;
};

/// The least wall time between two /clock messages: 1 / clock_max_wall_rate where the configured pace would exceed
/// that rate (lockstep, factor 0, or factor x physics rate above it), else 0 (/clock every step).
double clockMinWallPeriod(double clock_max_wall_rate, double real_time_factor, double physics_rate);

/// Where a simulator that replaces one (a respawn under running nodes) starts its clock, in sim seconds: past
/// anything the old one can have reached since its last save, saved time + 2 x pace x wall time since the save
/// (at most 60 s of it, pace at most 1e5) + 1 s. Negative when there is nothing to continue.
double resumeStart(double saved_s, double saved_wall_s, double saved_pace, double now_wall_s);

/// The save of ~clock_resume: twice a second of wall time, with the pace since the last save.
class ResumeSaver
{
public:
  static constexpr double kPeriod = 0.5;  ///< s (wall)
  ResumeSaver(double sim_s, double wall_s) : sim_s_(sim_s), wall_s_(wall_s) {}
  bool due(double wall_s) const
  {
    return wall_s - wall_s_ >= kPeriod;
  }
  /// The pace (sim s per wall s) since the last save, and this save's time as the next one's start.
  double save(double sim_s, double wall_s);

private:
  double sim_s_, wall_s_;
};

/// Lockstep (real-time factor 0): the next step may not take sim time more than `period_ns` past the last command of
/// any controller (a cmd_vel publisher that has sent one) that is not quiet. A controller the node gave up on is
/// quiet until it commands again.
class Lockstep
{
public:
  void setPeriod(int64_t period_ns)
  {
    period_ns_ = period_ns;
  }
  /// A controller's command at sim time `sim_ns`: waited for again.
  void commanded(const std::string& who, int64_t sim_ns);
  /// The cmd_vel publisher count now. None: every controller is forgotten. True when there are more publishers than
  /// controllers and this count has not been waited for yet: newcomers to give time for their first command.
  bool newcomers(int publishers);
  /// Some controller that is not quiet would fall behind if the next step reached `next_ns`.
  bool lagging(int64_t next_ns) const;
  /// The lagging controllers become quiet; returns their names.
  std::vector<std::string> giveUp(int64_t next_ns);
  size_t controllers() const
  {
    return last_ns_.size();
  }

private:
  bool lags(const std::pair<const std::string, int64_t>& c, int64_t next_ns) const;
  int64_t period_ns_ = 60000000;
  std::map<std::string, int64_t> last_ns_;  ///< controller -> sim ns of its last command
  std::set<std::string> quiet_;
  int waited_for_ = 0;  ///< the publisher count whose newcomers were last waited for
};
}  // namespace sim
}  // namespace lifelong_nav
