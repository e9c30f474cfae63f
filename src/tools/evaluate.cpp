// evaluate — greedy test of a trained model on every (start, goal) pair of its map (docs/mdp.md, docs/cli.md).
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/planner.h"

namespace
{
void usage(std::ostream& os)
{
  os << "usage: evaluate --map FILE --model MODEL\n"
        "Greedy rollout of every ordered (start, goal), start in {Home} + destinations, goal a destination.\n"
        "The last stdout line is one JSON object: test_success_rate, optimal_path_rate, pairs, episodes,\n"
        "env_steps, updates (those three from training), wall_s, failures (non-optimal pairs with their paths).\n"
        "Exit 2 on bad arguments, a bad map, or a model that is corrupted or was trained for another map.\n";
}
}  // namespace

int main(int argc, char** argv)
{
  using namespace lifelong_nav;
  return cli::runTool("evaluate", [&]() -> int {
    const cli::Args args(argc, argv, { "map", "model" });
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto map = std::make_shared<const TopoMap>(TopoMap::load(resolveMapArgument(args.required("map"))));
    const auto planner = RoutePlanner::load(map, args.required("model"));
    const EvaluationResult ev = planner->evaluate();
    long long eval_steps = 0;
    for (const PairResult& r : ev.results)
      eval_steps += r.steps;
    const ModelInfo& info = planner->info();
    JsonObject json;
    json.add("test_success_rate", ev.testSuccessRate())
        .add("optimal_path_rate", ev.optimalPathRate())
        .add("pairs", ev.pairs)
        .add("successes", ev.successes)
        .add("optimal", ev.optimal)
        .add("episodes", static_cast<long long>(info.episodes))
        .add("env_steps", static_cast<long long>(info.env_steps))
        .add("updates", static_cast<long long>(info.updates))
        .add("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())
        .add("eval_steps", eval_steps)
        .add("map", map->name())
        .add("map_file", args.str("map"))
        .add("model", args.str("model"))
        .add("profile", info.profile)
        .add("config", info.config)
        .add("seed", static_cast<long long>(info.seed))
        .add("hidden", info.shape.hidden)
        .raw("failures", cli::failuresJson(*map, ev));
    std::cout << json.str() << std::endl;
    return 0;
  });
}
