/// @file profiles.h
/// The training profiles: `paper` (docs/profiles.md, the paper's Tables 2 and 4) and `fast` (ours).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// h of Table 4 for the paper's maps (house 48, hospital 128, maze 190, recognised by |S| and |G|),
/// ceil(1.5 · n) for any other map.
int paperHiddenSize(const TopoMap& map);
/// Training episodes of the paper (house 2200, hospital 12000, maze 56000); for other maps interpolated
/// as 2200 · (|S| / 15)^1.64 (the power law through the paper's house and maze), rounded up to 100, at least 2200.
int paperEpisodes(const TopoMap& map);

/// The fast profile's largest default episode cap below kFastLargeMapStates (max(1000, paperEpisodes / 4) up to
/// it); ε decays over a tenth of it. Pass --episodes for more.
constexpr int kFastEpisodeCap = 15000;
/// The fast profile's episode cap on maps of kFastLargeMapStates or more, ε still over kFastEpisodeCap / 10: on the
/// 1097-state maze 20-55 min on one core, were a run to reach it (docs/dqn.md, "Scale" under "Limits").
constexpr int kFastLargeMapEpisodeCap = 30000;

/// Maps with at least this many states get the fast profile's large-map options (fastProfile): markov rewards,
/// dead-end samples, the return bound with shortcuts, the value cap, exploration towards unreached goals, loop
/// breaking, h = 256, γ = 0.98, a learning-rate decay and kFastLargeMapEpisodeCap. The paper's maps (at most 108
/// states) and every shipped map are below it; sizes between 108 and 333 states are untried (docs/dqn.md).
constexpr int kFastLargeMapStates = 200;

/// The paper's profile for a map.
DqnConfig paperProfile(const TopoMap& map);
/// Our profile: hindsight relabelling with every goal, lazy sparse Adam for W1, α = 0.002, batch 64, a short ε
/// schedule, periodic evaluation and stop at 100 % optimal paths (docs/dqn.md); on maps of kFastLargeMapStates
/// states or more also the large-map options.
DqnConfig fastProfile(const TopoMap& map);
/// "paper" or "fast"; throws ArgumentError naming the profile otherwise.
DqnConfig profileByName(const std::string& name, const TopoMap& map);

/// Overrides of a profile: option names as the tools spell them (without "--") mapped to their values as text.
using ConfigOverrides = std::map<std::string, std::string>;

/// An option resolveConfig() accepts, for usage texts and for tools that forward their arguments.
struct ConfigOption
{
  const char* name;
  const char* help;
  bool flag = false;  ///< takes no value on the command line (`--name` alone means 1)
};
/// One entry of a table of options (resolveConfig's, resolveTransferConfig's): the option and how it sets its
/// configuration. `Apply` is the setter's function type.
template <typename Apply>
struct OptionRule
{
  ConfigOption option;
  Apply apply;
};
/// The options of a table, in its order.
template <typename Apply>
std::vector<ConfigOption> optionsOf(const std::vector<OptionRule<Apply>>& rules)
{
  std::vector<ConfigOption> out;
  for (const OptionRule<Apply>& r : rules)
    out.push_back(r.option);
  return out;
}
/// The entry named `name`, or nullptr.
template <typename Apply>
const OptionRule<Apply>* findOption(const std::vector<OptionRule<Apply>>& rules, const std::string& name)
{
  for (const OptionRule<Apply>& r : rules)
    if (name == r.option.name)
      return &r;
  return nullptr;
}

/// Every option resolveConfig() knows, in a stable order.
const std::vector<ConfigOption>& configOptions();
/// The entries of `options` that resolveConfig() knows (the others belong to a tool or to a transfer).
ConfigOverrides trainingOptions(const ConfigOverrides& options);

/// The one resolution of a training configuration (docs/profiles.md): the profile `profile` ("paper" or "fast") for
/// `map`, then every override applied and checked. Rules that tie options together live here too: an explicit
/// `episodes` caps the ε decay at that many episodes unless `epsilon-episodes` is given; `double-dqn` needs a target
/// network; `fixed-goal` (a destination name) trains the single-goal network of Table 1 without relabelling or
/// evaluations. Throws ArgumentError naming the profile, the option and the value.
DqnConfig resolveConfig(const std::string& profile, const TopoMap& map, const ConfigOverrides& overrides = {});

/// Every field of a configuration as "key:value" pairs separated by commas (model files, JSON), stable order.
std::string describeConfig(const DqnConfig& config);

/// Integer / real option values with their ranges, for resolveConfig() and the tools' own options. Throw
/// ArgumentError naming the option ("--name") and the value.
long long parseIntegerOption(const std::string& name, const std::string& text, long long min, long long max);
double parseRealOption(const std::string& name, const std::string& text, double min, double max);
}  // namespace lifelong_nav
