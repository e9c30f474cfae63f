// train — train a DQN planner on a topological map and write the model file (docs/profiles.md, docs/cli.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training.h"
#include "lifelong_nav/training_memory.h"
#include "lifelong_nav/training_log.h"

namespace
{
using namespace lifelong_nav;

void usage(std::ostream& os)
{
  os << "usage: train --map FILE [--profile paper|fast|RECIPE.yaml] [--episodes N] [--seed S] --out MODEL\n"
        "             [--log EPISODES.csv] [--curve EVALS.csv] [--quiet] [training options]\n"
        "Training options (override the profile, docs/profiles.md):\n"
     << cli::optionsUsage()
     << "Progress goes to stderr (a line a second and one per evaluation); the last stdout line is one JSON object\n"
        "with test_success_rate, optimal_path_rate, pairs, episodes, env_steps, updates, wall_s and more.\n"
        "Exit 2 on bad arguments or files.\n";
}

/// Progress on stderr: at most one episode line a second, every evaluation.
TrainingCallbacks progressLines(const DqnConfig& c, int map_goals, MovingSuccess& window, cli::Progress& progress,
                                bool quiet)
{
  TrainingCallbacks cb;
  cb.on_episode = [&, quiet, episodes = c.episodes](const EpisodeRecord& r) {
    window.add(r.success);
    if (!quiet && progress.due(r.episode == episodes))
    {
      const double t = progress.elapsed();
      std::fprintf(stderr, "train: episode %d/%d  eps %.4f  train success(%d) %.3f  %.0f episodes/s  %.1f s\n",
                   r.episode, episodes, r.epsilon, window.window(), window.rate(), t > 0 ? r.episode / t : 0.0, t);
    }
  };
  cb.on_eval = [quiet, goals = map_goals](const EvalRecord& e) {
    if (!quiet)
      std::fprintf(stderr, "train: episode %d  test success %.4f  optimal %.4f  %.1f s  destinations reached %d/%d\n",
                   e.episode, e.test_success_rate, e.optimal_path_rate, e.wall_s, e.goals_reached, goals);
  };
  return cb;
}

JsonObject report(const TopoMap& map, const cli::Args& args, const DqnConfig& c, uint64_t seed, const TrainedModel& t,
                  const MovingSuccess& window)
{
  const TrainingRun& res = t.result;
  double train_success = 0.0;
  for (const EpisodeRecord& r : res.episodes_log)
    train_success += r.success;
  JsonObject json;
  if (c.fixed_goal < 0)
    json.add("test_success_rate", t.evaluation.testSuccessRate()).add("optimal_path_rate", t.evaluation.optimalPathRate());
  else
    json.addNull("test_success_rate").addNull("optimal_path_rate");
  json.add("pairs", t.evaluation.pairs)
      .add("episodes", res.episodes)
      .add("env_steps", static_cast<long long>(res.env_steps))
      .add("updates", static_cast<long long>(res.updates))
      .add("wall_s", res.wall_s)
      .add("env_steps_per_s", res.wall_s > 0 ? res.env_steps / res.wall_s : 0.0)
      .add("updates_per_s", res.wall_s > 0 ? res.updates / res.wall_s : 0.0)
      .add("profile", c.profile)
      .add("seed", static_cast<long long>(seed))
      .add("map", map.name())
      .add("map_file", args.str("map"))
      .add("states", map.numStates())
      .add("goals", map.numGoals())
      .add("hidden", c.hidden)
      .add("batch_size", c.batch_size)
      .add("explore_safe", c.explores("explore_safe"))
      .add("config", describeConfig(c))
      .add("epsilon_decay", t.epsilon_decay)
      .add("final_epsilon", t.final_epsilon)
      .add("training_success_rate", res.episodes ? train_success / res.episodes : 0.0)
      .add("moving_training_success", window.rate())
      .add("converged_episode", res.converged_episode);
  if (res.kept_episode >= 0)
    json.add("kept_episode", res.kept_episode);
  if (c.fixed_goal >= 0)
    json.add("fixed_goal", map.stateName(c.fixed_goal));
  json.add("model", args.str("out")).raw("failures", cli::failuresJson(map, t.evaluation));
  for (const char* key : { "log", "curve" })
    if (args.has(key))
      json.add(key, args.str(key));
  return json;
}
}  // namespace

int main(int argc, char** argv)
{
  return cli::runTool("train", [&]() -> int {
    const cli::Args args(argc, argv, cli::withOptions({ "map", "profile", "seed", "out", "log", "curve" }),
                         { "quiet" });
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const TopoMap map = TopoMap::load(resolveMapArgument(args.required("map")));
    args.required("out");
    cli::OutputFiles out(args, { "out", "log", "curve" }, cli::mapInputs("--map", map));
    const DqnConfig c = resolveConfig(args.str("profile", kToolProfile), map, cli::optionValues(args));
    const uint64_t seed = static_cast<uint64_t>(args.integer("seed", 0, 0, (1LL << 62)));
    checkTrainingFits(map, c);  // a refusal is the one line on stderr, before the recipe note (trainModel checks too)
    if (!recipeNote(c).empty() && !args.flag("quiet"))
      std::fprintf(stderr, "train: %s\n", recipeNote(c).c_str());

    MovingSuccess window(100);
    cli::Progress progress(1.0);
    const TrainedModel t =
        trainModel(map, c, seed, progressLines(c, map.numGoals(), window, progress, args.flag("quiet")));
    if (t.result.kept_episode >= 0 && !args.flag("quiet"))
      std::fprintf(stderr, "train: keeping the network of episode %d, the best evaluation (later ones were worse)\n",
                   t.result.kept_episode);

    if (out.has("log"))
      out.write("log", episodeCsv(map, t.result.episodes_log));
    if (out.has("curve"))
      out.write("curve", evaluationCsv(t.result.evals));
    out.write("out", serializeModel(t.model.info, t.model.network));
    out.commit();
    std::cout << report(map, args, c, seed, t, window).str() << std::endl;
    return 0;
  });
}
