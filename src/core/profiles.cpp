#include "lifelong_nav/profiles.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>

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
  // Our measurement schedule, not part of the algorithm: evaluations do not change what is learned (no stop).
  c.eval_every = 100;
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
  // An upper bound; the run stops at the first evaluation with every test pair optimal. The paper-derived count
  // grows as |S|^1.64 (paperEpisodes): beyond the paper's maze it would be days of training on a 1000-state map
  // (and would stretch ε's schedule with it), so it stops at kFastEpisodeCap (docs/dqn.md).
  c.episodes = std::min(kFastEpisodeCap, std::max(1000, c.episodes / 4));
  c.epsilon_decay_episodes = std::max(200, c.episodes / 10);
  c.eval_every = std::max(20, map.numStates());
  c.stop_when_optimal = true;
  // Large maps (docs/dqn.md, "Large maps"): on the 333-state maze the options above alone peak at 77 % optimal and
  // swing. Step rewards in the replay instead of the revisit penalty the (s, g) input cannot see, the known dead
  // ends replayed in every batch, the return the walk itself got to each goal it reached (its loops cut) as a
  // lower bound of the target and R_goal as the ceiling of the bootstrap, exploring throughout while a goal has
  // never been reached, training walks that do not take a move known to lead back, narrower layers than 1.5 n,
  // γ 0.98 and α decaying once ε is at its minimum.
  if (map.numStates() >= kFastLargeMapStates)
  {
    c.markov_rewards = true;
    c.dead_end_samples = 8;
    c.return_bound = true;
    c.bound_shortcuts = true;
    c.value_cap = true;
    c.explore_unreached = true;
    c.break_loops = true;
    c.hidden = 256;
    c.gamma = 0.98;
    c.lr_decay_episodes = 1000;
    // Room for harder mazes than ours: seeds 0-2 of the 1097-state maze reach 100 % at episode 6582, and needed up
    // to 21 940 before loop breaking. ε keeps the schedule set above from the smaller cap.
    c.episodes = std::max(c.episodes, kFastLargeMapEpisodeCap);
  }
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

// ---------------------------------------------------------------------------------------------------------
// resolveConfig

long long parseIntegerOption(const std::string& name, const std::string& text, long long min, long long max)
{
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw ArgumentError("option '--" + name + "' needs an integer, got '" + text + "'");
  if (v < min || v > max)
    throw ArgumentError("option '--" + name + "' must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                        "], got " + text);
  return v;
}

double parseRealOption(const std::string& name, const std::string& text, double min, double max)
{
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw ArgumentError("option '--" + name + "' needs a number, got '" + text + "'");
  if (v < min || v > max)
  {
    std::ostringstream range;
    range << "[" << min << ", " << max << "]";
    throw ArgumentError("option '--" + name + "' must be in " + range.str() + ", got " + text);
  }
  return v;
}

namespace
{
constexpr long long kMaxCount = 100000000;

using Rule = OptionRule<std::function<void(DqnConfig&, const std::string& value, const TopoMap& map)>>;

bool flagValue(const std::string& name, const std::string& v)
{
  return parseIntegerOption(name, v, 0, 1) != 0;
}

const std::vector<Rule>& rules()
{
  static const std::vector<Rule> r = {
    { { "episodes", "training episodes (an upper bound for profiles that stop at 100 % optimal)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.episodes = static_cast<int>(parseIntegerOption("episodes", v, 1, kMaxCount));
      } },
    { { "eval-every", "evaluate every test pair every N episodes (0: never during training)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.eval_every = static_cast<int>(parseIntegerOption("eval-every", v, 0, kMaxCount));
      } },
    { { "hidden", "width h of both hidden layers" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.hidden = static_cast<int>(parseIntegerOption("hidden", v, 1, 100000));
      } },
    { { "batch", "minibatch size" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.batch_size = static_cast<int>(parseIntegerOption("batch", v, 1, 1000000));
      } },
    { { "lr", "Adam learning rate" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.adam.learning_rate = parseRealOption("lr", v, 1e-9, 10.0);
      } },
    { { "gamma", "discount" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.gamma = parseRealOption("gamma", v, 0.0, 1.0); } },
    { { "replay", "replay buffer capacity, transitions" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.replay_capacity = static_cast<size_t>(parseIntegerOption("replay", v, 1, 1000000000));
      } },
    { { "epsilon-init", "initial epsilon (eq. 5)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.epsilon_initial = parseRealOption("epsilon-init", v, 1e-9, 1.0);
      } },
    { { "epsilon-min", "final epsilon (eq. 5)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.epsilon_min = parseRealOption("epsilon-min", v, 1e-9, 1.0);
      } },
    { { "epsilon-episodes", "episodes over which epsilon decays (0: all of them)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.epsilon_decay_episodes = static_cast<int>(parseIntegerOption("epsilon-episodes", v, 0, kMaxCount));
      } },
    { { "epsilon-decay", "per-episode epsilon factor given directly (0: from eq. 5)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.epsilon_decay = parseRealOption("epsilon-decay", v, 0.0, 1.0);
      } },
    { { "double-dqn", "0|1: double DQN (needs --target-period)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.double_dqn = flagValue("double-dqn", v); } },
    { { "target-period", "updates between target-network copies (0: bootstrap from the online network)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.target_update_period = static_cast<int>(parseIntegerOption("target-period", v, 0, kMaxCount));
      } },
    { { "her", "hindsight relabelling: extra goals per transition (-1: every goal)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.her_goals = static_cast<int>(parseIntegerOption("her", v, -1, 100000));
      } },
    { { "sparse-adam", "0|1: lazy Adam for the one-hot input layer" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.sparse_adam = flagValue("sparse-adam", v); } },
    { { "updates-per-step", "gradient steps per environment step" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.updates_per_step = static_cast<int>(parseIntegerOption("updates-per-step", v, 0, 1000));
      } },
    { { "stop-when-optimal", "0|1: stop at the first evaluation with every test pair optimal" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.stop_when_optimal = flagValue("stop-when-optimal", v);
      } },
    { { "explore-safe", "0|1: safe exploration, random actions skip moves already seen to end in U" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.explore_safe = flagValue("explore-safe", v); } },
    { { "markov-rewards", "0|1: learn from the step reward where the episode paid the revisit penalty" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.markov_rewards = flagValue("markov-rewards", v); } },
    { { "replay-distinct", "0|1: replay each experienced (s, a, s') once, with a uniform goal (replaces HER)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.replay_distinct = flagValue("replay-distinct", v);
      } },
    { { "dead-end-samples", "K samples of every batch from the moves this run has seen reach U" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.dead_end_samples = static_cast<int>(parseIntegerOption("dead-end-samples", v, 0, 100000));
      } },
    { { "lr-decay-episodes", "T: after the epsilon schedule (episode E), lr / (1 + (episode - E) / T) (0: off)" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.lr_decay_episodes = static_cast<int>(parseIntegerOption("lr-decay-episodes", v, 0, kMaxCount));
      } },
    { { "return-bound", "0|1: learn no lower than the return the episode got to each goal it reached later" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.return_bound = flagValue("return-bound", v); } },
    { { "bound-shortcuts", "0|1: the return bound takes the fewest steps through the episode's later moves" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.bound_shortcuts = flagValue("bound-shortcuts", v);
      } },
    { { "value-cap", "0|1: bootstrap values no higher than the goal reward, the largest return of any move" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.value_cap = flagValue("value-cap", v); } },
    { { "explore-unreached", "0|1: an episode whose goal no move has reached yet explores at every step" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.explore_unreached = flagValue("explore-unreached", v);
      } },
    { { "break-loops", "0|1: a training walk's greedy move known to lead back to where it was yields to the next" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) { c.break_loops = flagValue("break-loops", v); } },
    { { "fixed-goal", "NODE: the single-goal network of Table 1, every episode heads for this destination" },
      [](DqnConfig& c, const std::string& v, const TopoMap& map) {
        const int g = map.find(v);
        if (g < 0 || map.goalIndex(g) < 0)
          throw ArgumentError("option '--fixed-goal': '" + v + "' is not a destination of map " + map.source());
        c.fixed_goal = g;
      } },
  };
  return r;
}
}  // namespace

const std::vector<ConfigOption>& configOptions()
{
  static const std::vector<ConfigOption> options = optionsOf(rules());
  return options;
}

ConfigOverrides trainingOptions(const ConfigOverrides& options)
{
  ConfigOverrides out;
  for (const ConfigOption& o : configOptions())
  {
    const auto it = options.find(o.name);
    if (it != options.end())
      out.insert(*it);
  }
  return out;
}

DqnConfig resolveConfig(const std::string& profile, const TopoMap& map, const ConfigOverrides& overrides)
{
  DqnConfig c = profileByName(profile, map);
  for (const auto& kv : overrides)
  {
    const Rule* rule = findOption(rules(), kv.first);
    if (!rule)
      throw ArgumentError("unknown training option '--" + kv.first + "'");
    rule->apply(c, kv.second, map);
  }
  if (overrides.count("episodes") && !overrides.count("epsilon-episodes"))
    c.epsilon_decay_episodes = std::min(c.epsilon_decay_episodes, c.episodes);
  if (c.epsilon_min > c.epsilon_initial)
    throw ArgumentError("option '--epsilon-min' must not exceed '--epsilon-init'");
  if (c.double_dqn && c.target_update_period == 0)
    throw ArgumentError("option '--double-dqn 1' needs a target network ('--target-period' > 0)");
  if (c.fixed_goal >= 0)
  {
    // Table 1's network sees one goal: nothing to relabel and no (start, goal) pairs to evaluate.
    c.her_goals = 0;
    c.eval_every = 0;
    c.stop_when_optimal = false;
  }
  return c;
}

std::string describeConfig(const DqnConfig& c)
{
  std::ostringstream o;
  o.precision(17);
  o << "profile:" << c.profile << ",hidden:" << c.hidden << ",episodes:" << c.episodes << ",gamma:" << c.gamma
    << ",lr:" << c.adam.learning_rate << ",adam_beta1:" << c.adam.beta1 << ",adam_beta2:" << c.adam.beta2
    << ",adam_epsilon:" << c.adam.epsilon << ",batch:" << c.batch_size << ",replay:" << c.replay_capacity
    << ",learning_starts:" << c.learning_starts << ",updates_per_step:" << c.updates_per_step
    << ",epsilon_init:" << c.epsilon_initial << ",epsilon_min:" << c.epsilon_min
    << ",epsilon_episodes:" << c.epsilon_decay_episodes << ",epsilon_decay:" << c.epsilon_decay
    << ",double_dqn:" << c.double_dqn << ",target_period:" << c.target_update_period << ",her:" << c.her_goals
    << ",sparse_adam:" << c.sparse_adam << ",stop_when_optimal:" << c.stop_when_optimal
    << ",eval_every:" << c.eval_every << ",explore_safe:" << c.explore_safe << ",fixed_goal:" << c.fixed_goal;
  // The scale options only when on, so that a configuration without them is described as before they existed
  // (model files of the default profiles unchanged).
  if (c.markov_rewards)
    o << ",markov_rewards:" << c.markov_rewards;
  if (c.replay_distinct)
    o << ",replay_distinct:" << c.replay_distinct;
  if (c.dead_end_samples != 0)
    o << ",dead_end_samples:" << c.dead_end_samples;
  if (c.lr_decay_episodes != 0)
    o << ",lr_decay_episodes:" << c.lr_decay_episodes;
  if (c.return_bound)
    o << ",return_bound:" << c.return_bound;
  if (c.bound_shortcuts)
    o << ",bound_shortcuts:" << c.bound_shortcuts;
  if (c.value_cap)
    o << ",value_cap:" << c.value_cap;
  if (c.explore_unreached)
    o << ",explore_unreached:" << c.explore_unreached;
  if (c.break_loops)
    o << ",break_loops:" << c.break_loops;
  return o.str();
}
}  // namespace lifelong_nav
