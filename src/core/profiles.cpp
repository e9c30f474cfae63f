// The training recipes (config/profiles/*.yaml) and the one resolveConfig() (profiles.h, docs/profiles.md).
#include "lifelong_nav/profiles.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <set>
#include <sstream>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/yaml_rules.h"

namespace lifelong_nav
{
namespace
{
// The paper's three maps, recognised by their sizes (names vary between copies).
struct PaperMap
{
  int states, goals, hidden, episodes;
};
constexpr PaperMap kPaperMaps[] = { { 15, 8, 48, 2200 }, { 53, 28, 128, 12000 }, { 108, 18, 190, 56000 } };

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
  return resolveConfig(kToolProfile, map);
}

DqnConfig fastProfile(const TopoMap& map)
{
  return resolveConfig(kServedProfile, map);
}

DqnConfig profileByName(const std::string& name, const TopoMap& map)
{
  return resolveConfig(name, map);
}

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

bool parseFlagOption(const std::string& name, const std::string& text)
{
  return parseIntegerOption(name, text, 0, 1) != 0;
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

// ---------------------------------------------------------------------------------------------------------
// The option table: the command line's overrides and a recipe's keys.

namespace
{
constexpr long long kMaxCount = 100000000;

using Setter = std::function<void(DqnConfig&, const std::string& value, const TopoMap& map)>;
using Rule = OptionRule<Setter>;

/// An integer option in [min, max] stored in `field`.
template <typename Field>
Rule integerRule(const char* name, const char* help, Field DqnConfig::*field, long long min, long long max)
{
  return { { name, help }, [=](DqnConfig& c, const std::string& v, const TopoMap&) {
            c.*field = static_cast<Field>(parseIntegerOption(name, v, min, max));
          } };
}
Rule realRule(const char* name, const char* help, double DqnConfig::*field, double min, double max)
{
  return { { name, help },
           [=](DqnConfig& c, const std::string& v, const TopoMap&) { c.*field = parseRealOption(name, v, min, max); } };
}
Rule flagRule(const char* name, const char* help, bool DqnConfig::*field)
{
  return { { name, help },
           [=](DqnConfig& c, const std::string& v, const TopoMap&) { c.*field = parseFlagOption(name, v); } };
}

void addExplorationRules(std::vector<Rule>& r)
{
  // Each registered exploration rule is a 0|1 option (exploration.h).
  for (const ExplorationEntry& e : explorationRules())
  {
    const std::string key = e.key, name = e.option;
    r.push_back({ { e.option, e.help }, [key, name](DqnConfig& c, const std::string& v, const TopoMap&) {
                   if (parseFlagOption(name, v))
                     c.exploration.insert(key);
                   else
                     c.exploration.erase(key);
                 } });
  }
}

std::vector<Rule> makeRules()
{
  std::vector<Rule> r = {
    integerRule("episodes", "training episodes (an upper bound for profiles that stop at 100 % optimal)",
                &DqnConfig::episodes, 1, kMaxCount),
    integerRule("eval-every", "evaluate every test pair every N episodes (0: never during training)",
                &DqnConfig::eval_every, 0, kMaxCount),
    integerRule("hidden", "width h of both hidden layers", &DqnConfig::hidden, 1, 100000),
    integerRule("batch", "minibatch size", &DqnConfig::batch_size, 1, 1000000),
    { { "lr", "Adam learning rate" },
      [](DqnConfig& c, const std::string& v, const TopoMap&) {
        c.adam.learning_rate = parseRealOption("lr", v, 1e-9, 10.0);
      } },
    realRule("gamma", "discount", &DqnConfig::gamma, 0.0, 1.0),
    integerRule("replay", "replay buffer capacity, transitions", &DqnConfig::replay_capacity, 1,
                1000000000000LL),  // what fits is checked against the memory (training_memory.h)
    integerRule("learning-starts", "transitions in the buffer before the first update", &DqnConfig::learning_starts,
                0, 1000000000),
    realRule("epsilon-init", "initial epsilon (eq. 5)", &DqnConfig::epsilon_initial, 1e-9, 1.0),
    realRule("epsilon-min", "final epsilon (eq. 5)", &DqnConfig::epsilon_min, 1e-9, 1.0),
    integerRule("epsilon-episodes", "episodes over which epsilon decays (0: all of them)",
                &DqnConfig::epsilon_decay_episodes, 0, kMaxCount),
    realRule("epsilon-decay", "per-episode epsilon factor given directly (0: from eq. 5)", &DqnConfig::epsilon_decay,
             0.0, 1.0),
    flagRule("double-dqn", "0|1: double DQN (needs --target-period)", &DqnConfig::double_dqn),
    integerRule("target-period", "updates between target-network copies (0: bootstrap from the online network)",
                &DqnConfig::target_update_period, 0, kMaxCount),
    integerRule("her", "hindsight relabelling: extra goals per transition (-1: every goal)", &DqnConfig::her_goals,
                -1, 100000),
    flagRule("sparse-adam", "0|1: lazy Adam for the one-hot input layer", &DqnConfig::sparse_adam),
    integerRule("updates-per-step", "gradient steps per environment step", &DqnConfig::updates_per_step, 0, 1000),
    flagRule("stop-when-optimal", "0|1: stop at the first evaluation with every test pair optimal",
             &DqnConfig::stop_when_optimal),
  };
  addExplorationRules(r);
  const std::vector<Rule> more = {
    flagRule("markov-rewards", "0|1: learn from the step reward where the episode paid the revisit penalty",
             &DqnConfig::markov_rewards),
    integerRule("dead-end-samples", "K samples of every batch from the moves this run has seen reach U",
                &DqnConfig::dead_end_samples, 0, 100000),
    integerRule("lr-decay-episodes", "T: after the epsilon schedule (episode E), lr / (1 + (episode - E) / T) (0: off)",
                &DqnConfig::lr_decay_episodes, 0, kMaxCount),
    flagRule("return-bound", "0|1: learn no lower than the return the episode got to each goal it reached later",
             &DqnConfig::return_bound),
    flagRule("bound-shortcuts", "0|1: the return bound takes the fewest steps through the episode's later moves",
             &DqnConfig::bound_shortcuts),
    flagRule("keep-best", "0|1: end with the network of the best evaluation, not the last (most optimal, then success)",
             &DqnConfig::keep_best),
    { { "fixed-goal", "NODE: the single-goal network of Table 1, every episode heads for this destination" },
      [](DqnConfig& c, const std::string& v, const TopoMap& map) {
        const int g = map.find(v);
        if (g < 0 || map.goalIndex(g) < 0)
          throw ArgumentError("option '--fixed-goal': '" + v + "' is not a destination of map " + map.source());
        c.fixed_goal = g;
      } },
  };
  r.insert(r.end(), more.begin(), more.end());
  return r;
}

const std::vector<Rule>& rules()
{
  static const std::vector<Rule> r = makeRules();
  return r;
}

void applyOption(DqnConfig& c, const std::string& name, const std::string& value, const TopoMap& map)
{
  const Rule* rule = findOption(rules(), name);
  if (!rule)
    throw ArgumentError("unknown training option '--" + name + "'");
  rule->apply(c, value, map);
}

// ---------------------------------------------------------------------------------------------------------
// Recipe files.

bool isRegularFile(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool namesAFile(const std::string& profile)
{
  return profile.find('/') != std::string::npos ||
         (profile.size() > 5 && profile.compare(profile.size() - 5, 5, ".yaml") == 0);
}

/// A map-size quantity a recipe's formula names.
long long quantity(const std::string& name, const DqnConfig& c, const TopoMap& map, const yaml::Where& where)
{
  const long long S = map.numStates(), G = map.numGoals();
  if (name == "states")
    return S;
  if (name == "goals")
    return G;
  if (name == "paper_hidden")  // Table 4
    return paperHiddenSize(map);
  if (name == "paper_episodes")
    return paperEpisodes(map);
  if (name == "relabelled_episode")  // transitions a step-limit-long episode stores with every goal relabelled
    return S * (G + 1);
  if (name == "episodes")  // the recipe's episodes so far
    return c.episodes;
  where.fail("unknown quantity '" + name +
             "' (expected states, goals, paper_hidden, paper_episodes, relabelled_episode or episodes)");
}

/// A formula `{of: QUANTITY, times: K, divide: K, min: A, max: B}`: QUANTITY · K / K (integer division), then
/// clamped to [A, B].
std::string formulaValue(const YAML::Node& f, const DqnConfig& c, const TopoMap& map, const yaml::Where& where)
{
  yaml::checkKeys(f, { "of", "times", "divide", "min", "max" }, where);
  if (!f["of"])
    where.fail("a formula needs 'of'");
  auto integer = [&](const char* key) {
    const double v = yaml::number(f[key], std::string("'") + key + "'", where);
    if (v != std::floor(v) || std::fabs(v) > 1e15)
      where.fail(std::string("'") + key + "' must be an integer");
    return static_cast<long long>(v);
  };
  long long v = quantity(yaml::name(f["of"], "'of'", where), c, map, where);
  if (f["times"])
    v *= integer("times");
  if (f["divide"])
  {
    const long long d = integer("divide");
    if (d <= 0)
      where.fail("'divide' must be positive");
    v /= d;
  }
  if (f["min"])
    v = std::max(v, integer("min"));
  if (f["max"])
    v = std::min(v, integer("max"));
  return std::to_string(v);
}

/// A recipe key's value as option text: a scalar as written, or a formula's value.
std::string optionText(const YAML::Node& value, const DqnConfig& c, const TopoMap& map, const yaml::Where& where)
{
  if (value.IsMap())
    return formulaValue(value, c, map, where);
  if (!value.IsScalar())
    where.fail("needs a number or a formula {of: ...}");
  return value.Scalar();
}

struct RecipeDoc
{
  std::string file;
  YAML::Node root;
};

RecipeDoc loadRecipe(const std::string& file)
{
  const yaml::Where where(file, yaml::throwAs<ArgumentError>);
  RecipeDoc doc{ file, yaml::parseDocument(readInputFile<ArgumentError>(file, "recipe file", size_t(1) << 20), where) };
  if (!doc.root.IsMap())
    where.fail("a recipe is a mapping of training options");
  return doc;
}

/// The file `base` (a recipe's base or large-map recipe) names: a path relative to the recipe that names it; a name
/// the recipe's own folder holds as <name>.yaml, else recipeFile().
std::string baseFile(const std::string& base, const std::string& from)
{
  const size_t slash = from.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : from.substr(0, slash + 1);
  if (namesAFile(base))
    return base[0] == '/' ? base : dir + base;
  if (isValidName(base) && isRegularFile(dir + base + ".yaml"))
    return dir + base + ".yaml";
  return recipeFile(base);
}

/// The recipes being applied (to refuse a cycle of bases) and those whose size rule has chosen already.
struct Resolution
{
  std::vector<std::string> chain;
  std::vector<std::string> switched;
};

void applyRecipe(const std::string& file, const TopoMap& map, Resolution& r, DqnConfig& c);

/// `graph-maps: {recipe: NAME}`: the recipe to use instead on a graph map (docs/profiles.md), or "".
std::string graphMapRecipe(const RecipeDoc& doc, const TopoMap& map, const Resolution& r, DqnConfig& c)
{
  const YAML::Node rule = doc.root["graph-maps"];
  if (!rule || !map.isGraph() || std::find(r.switched.begin(), r.switched.end(), doc.file) != r.switched.end())
    return "";
  const yaml::Where where = yaml::Where(doc.file, yaml::throwAs<ArgumentError>) / "graph-maps";
  yaml::checkKeys(rule, { "recipe" }, where);
  const std::string other = yaml::name(rule["recipe"], "'recipe'", where);
  const std::string other_file = baseFile(other, doc.file);
  if (std::find(r.chain.begin(), r.chain.end(), other_file) != r.chain.end())
    return "";
  std::ostringstream why;  // no '=' or ',' (largeMapRecipe)
  why << "a graph map with " << map.numCycles() << " cycles; " << map.numStates() << " states";
  c.recipe = other;
  c.recipe_reason = why.str();
  return other_file;
}

/// `large-maps: {states: N, recipe: NAME}`: the recipe to use instead on a map of N states or more, or "". A recipe's
/// graph-maps rule comes first.
std::string largeMapRecipe(const RecipeDoc& doc, const TopoMap& map, const Resolution& r, DqnConfig& c)
{
  const std::string graph = graphMapRecipe(doc, map, r, c);
  if (!graph.empty())
    return graph;
  const YAML::Node rule = doc.root["large-maps"];
  if (!rule || std::find(r.switched.begin(), r.switched.end(), doc.file) != r.switched.end())
    return "";  // no rule, or this recipe as the base of the one its rule chose
  const yaml::Where where = yaml::Where(doc.file, yaml::throwAs<ArgumentError>) / "large-maps";
  yaml::checkKeys(rule, { "states", "recipe" }, where);
  const double states = yaml::number(rule["states"], "'states'", where);
  const std::string other = yaml::name(rule["recipe"], "'recipe'", where);
  const std::string other_file = baseFile(other, doc.file);
  if (std::find(r.chain.begin(), r.chain.end(), other_file) != r.chain.end())
    return "";  // resolving the chosen recipe's own bases (`--profile fast_large`)
  const bool large = map.numStates() >= states;
  std::ostringstream why;
  // No '=' or ',': the reason goes into a model's header line and is one item of describeConfig(). After a switch
  // (fast -> fast_graph) the reason goes on from that one's, which names the states already.
  if (!r.switched.empty() && !c.recipe_reason.empty())
    why << c.recipe_reason << "; ";
  else
    why << map.numStates() << " states; ";
  why << (large ? "at least " : "fewer than ") << states;
  const yaml::Where file(doc.file, yaml::throwAs<ArgumentError>);
  c.recipe = large ? other : yaml::name(doc.root["name"], "'name'", file);
  c.recipe_reason = why.str();
  return large ? other_file : "";
}

void applyKeys(const RecipeDoc& doc, const TopoMap& map, DqnConfig& c)
{
  const yaml::Where file(doc.file, yaml::throwAs<ArgumentError>);
  std::set<std::string> allowed = { "name", "base", "large-maps", "graph-maps" };
  for (const ConfigOption& o : configOptions())
    allowed.insert(o.name);
  yaml::checkKeys(doc.root, allowed, file);  // each once, each a training option
  for (const auto& kv : doc.root)
  {
    const std::string key = kv.first.Scalar();
    if (key == "name" || key == "base" || key == "large-maps" || key == "graph-maps")
      continue;
    const yaml::Where where = file / ("'" + key + "'");
    if (!findOption(rules(), key))
      where.fail("not a training option (train --help lists them)");
    try
    {
      applyOption(c, key, optionText(kv.second, c, map, where), map);
    }
    catch (const ArgumentError& e)
    {
      if (std::string(e.what()).compare(0, doc.file.size(), doc.file) == 0)
        throw;
      where.fail(e.what());
    }
  }
}

void applyRecipe(const std::string& file, const TopoMap& map, Resolution& r, DqnConfig& c)
{
  if (std::find(r.chain.begin(), r.chain.end(), file) != r.chain.end() || r.chain.size() > 16)
    throw ArgumentError(file + ": recipes name each other as bases in a cycle");
  const RecipeDoc doc = loadRecipe(file);
  const yaml::Where where(file, yaml::throwAs<ArgumentError>);
  const std::string switched = largeMapRecipe(doc, map, r, c);
  if (!switched.empty())
  {
    r.switched.push_back(file);  // the chosen recipe may build on this one, without its size rule
    applyRecipe(switched, map, r, c);
    c.profile = yaml::name(doc.root["name"], "'name'", where);
    return;
  }
  r.chain.push_back(file);
  if (const YAML::Node base = doc.root["base"])
    applyRecipe(baseFile(yaml::string(base, "'base'", where, 4096), file), map, r, c);
  c.profile = doc.root["name"] ? yaml::name(doc.root["name"], "'name'", where) : std::string("custom");
  applyKeys(doc, map, c);
}
}  // namespace

std::string recipeFile(const std::string& profile)
{
  if (namesAFile(profile))
    return profile;
  if (isValidName(profile))
    for (const std::string& dir : packageDirs())
    {
      const std::string candidate = dir + "/config/profiles/" + profile + ".yaml";
      if (isRegularFile(candidate) && isRegularFile(dir + "/package.xml"))
        return candidate;
    }
  throw ArgumentError("unknown profile '" + profile +
                      "' (expected paper, fast, fast_large, fast_graph or another recipe of config/profiles/, or a recipe "
                      "file)");
}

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
  DqnConfig c;
  Resolution r;
  applyRecipe(recipeFile(profile), map, r, c);
  if (namesAFile(profile))  // a user's file: recorded, with the recipe a size rule of its bases chose
    c.recipe = c.recipe.empty() ? profile : profile + " with " + c.recipe;
  for (const auto& kv : overrides)
    applyOption(c, kv.first, kv.second, map);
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

std::string recipeNote(const DqnConfig& c)
{
  if (c.recipe.empty())
    return "";
  std::string note = "profile " + c.profile + ": recipe " + c.recipe;
  return c.recipe_reason.empty() ? note : note + " (" + c.recipe_reason + ")";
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
    << ",eval_every:" << c.eval_every;
  for (const ExplorationEntry& e : explorationRules())
    if (e.described_when_off)
      o << "," << e.key << ":" << c.explores(e.key);
  o << ",fixed_goal:" << c.fixed_goal;
  // The options beyond the first profiles only when on, so that a configuration without them is described as
  // before they existed (model files of the shipped maps unchanged).
  if (c.markov_rewards)
    o << ",markov_rewards:" << c.markov_rewards;
  if (c.dead_end_samples != 0)
    o << ",dead_end_samples:" << c.dead_end_samples;
  if (c.lr_decay_episodes != 0)
    o << ",lr_decay_episodes:" << c.lr_decay_episodes;
  if (c.return_bound)
    o << ",return_bound:" << c.return_bound;
  if (c.bound_shortcuts)
    o << ",bound_shortcuts:" << c.bound_shortcuts;
  if (c.keep_best)
    o << ",keep_best:1";
  for (const ExplorationEntry& e : explorationRules())
    if (!e.described_when_off && c.explores(e.key))
      o << "," << e.key << ":1";
  if (!c.recipe.empty() && c.recipe != c.profile)
    o << ",recipe:" << c.recipe << (c.recipe_reason.empty() ? "" : " (" + c.recipe_reason + ")");
  return o.str();
}
}  // namespace lifelong_nav
