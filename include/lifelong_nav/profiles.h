/// @file profiles.h
/// The training profiles as recipes (docs/profiles.md): YAML files of training options, config/profiles/paper.yaml
/// (the paper's Tables 2 and 4), fast.yaml and fast_large.yaml (ours), or a user's own file; and the one
/// resolveConfig() that turns a recipe, a map and the command line's overrides into a DqnConfig.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// h of Table 4 for the paper's maps (house 48, hospital 128, maze 190, recognised by |S| and |G|),
/// ceil(1.5 · n) for any other map. A recipe names it as `{of: paper_hidden}`.
int paperHiddenSize(const TopoMap& map);
/// Training episodes of the paper (house 2200, hospital 12000, maze 56000); for other maps interpolated
/// as 2200 · (|S| / 15)^1.64 (the power law through the paper's house and maze), rounded up to 100, at least 2200.
/// A recipe names it as `{of: paper_episodes}`.
int paperEpisodes(const TopoMap& map);

/// The profile the command-line tools (train, transfer) train with when --profile is not given: the paper's.
inline constexpr const char* kToolProfile = "paper";
/// The profile the planner node, its train goals and the transfer manager train with when none is named.
inline constexpr const char* kServedProfile = "fast";

/// The recipe `paper` for a map (resolveConfig("paper", map)).
DqnConfig paperProfile(const TopoMap& map);
/// The recipe `fast` for a map: on maps of 200 states or more it resolves to `fast_large` (fast.yaml's
/// `large-maps`).
DqnConfig fastProfile(const TopoMap& map);
/// resolveConfig(name, map) without overrides.
DqnConfig profileByName(const std::string& name, const TopoMap& map);

/// The file a profile names: itself when it contains a '/' or ends in ".yaml", else the first
/// <package dir>/config/profiles/<name>.yaml (package_paths.h). Throws ArgumentError for a name no package folder
/// holds.
std::string recipeFile(const std::string& profile);

/// Overrides of a profile: option names as the tools spell them (without "--") mapped to their values as text.
using ConfigOverrides = std::map<std::string, std::string>;

/// An option resolveConfig() accepts, for usage texts and for tools that forward their arguments.
struct ConfigOption
{
  const char* name;
  const char* help;
  /// A 0|1 option that, for one release, also accepts its old bare form (`--name` alone means 1, with a
  /// deprecation line on stderr).
  bool flag = false;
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

/// Every option resolveConfig() knows, in a stable order (also the keys of a recipe file).
const std::vector<ConfigOption>& configOptions();
/// The entries of `options` that resolveConfig() knows (the others belong to a tool or to a transfer).
ConfigOverrides trainingOptions(const ConfigOverrides& options);

/// The one resolution of a training configuration (docs/profiles.md): the recipe `profile` (a name of
/// config/profiles/ or a file, recipeFile()) for `map` — its base first, its options in file order, and the recipe
/// its `large-maps` names on a map of that many states or more — then every override applied and checked. Rules
/// that tie options together live here too: an explicit `episodes` caps the ε decay at that many episodes unless
/// `epsilon-episodes` is given; `double-dqn` needs a target network; `fixed-goal` (a destination name) trains the
/// single-goal network of Table 1 without relabelling or evaluations. Throws ArgumentError naming the recipe file,
/// the option and the value.
DqnConfig resolveConfig(const std::string& profile, const TopoMap& map, const ConfigOverrides& overrides = {});

/// Which recipe a configuration was resolved with and why, for a line on stderr ("profile fast: recipe fast_large
/// (333 states; at least 200)"); empty when the profile has no size rule and is its own recipe.
std::string recipeNote(const DqnConfig& config);

/// Every field of a configuration as "key:value" pairs separated by commas (model files, JSON), stable order.
std::string describeConfig(const DqnConfig& config);

/// Integer / real option values with their ranges, for resolveConfig() and the tools' own options. Throw
/// ArgumentError naming the option ("--name") and the value.
long long parseIntegerOption(const std::string& name, const std::string& text, long long min, long long max);
double parseRealOption(const std::string& name, const std::string& text, double min, double max);
/// A 0|1 option: "0" or "1" (anything else throws ArgumentError naming the option).
bool parseFlagOption(const std::string& name, const std::string& text);
}  // namespace lifelong_nav
