// evaluate — greedy test of a trained model on every (start, goal) pair of its map (docs/mdp.md, docs/cli.md).
#include <chrono>
#include <iostream>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"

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
    const cli::Args args(argc, argv, {"map", "model"});
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const std::string map_path = args.required("map");
    const std::string model_path = args.required("model");
    const auto t0 = std::chrono::steady_clock::now();
    const TopoMap map = TopoMap::load(map_path);
    Model model = loadModel(model_path);
    checkModelMatchesMap(model.info, map, model_path);
    if (model.info.fixed_goal >= 0)
      throw ModelError("model " + model_path +
                       " is a single-goal network (Table 1 experiment); evaluate needs a "
                       "goal-conditioned model");
    const NavMdp mdp(map);
    DqnConfig c = paperProfile(map);
    c.replay_capacity = 1;
    DqnAgent agent(mdp, c, model.network);
    const TreeDistances dist(map);
    const EvaluationResult ev = evaluate(mdp, dist, agent.policy());
    long long eval_steps = 0;
    for (const PairResult& r : ev.results)
      eval_steps += r.steps;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    JsonObject json;
    json.add("test_success_rate", ev.testSuccessRate())
        .add("optimal_path_rate", ev.optimalPathRate())
        .add("pairs", ev.pairs)
        .add("successes", ev.successes)
        .add("optimal", ev.optimal)
        .add("episodes", static_cast<long long>(model.info.episodes))
        .add("env_steps", static_cast<long long>(model.info.env_steps))
        .add("updates", static_cast<long long>(model.info.updates))
        .add("wall_s", wall)
        .add("eval_steps", eval_steps)
        .add("map", map.name())
        .add("map_file", map_path)
        .add("model", model_path)
        .add("profile", model.info.profile)
        .add("seed", static_cast<long long>(model.info.seed))
        .add("hidden", model.info.shape.hidden)
        .raw("failures", cli::failuresJson(map, ev));
    std::cout << json.str() << std::endl;
    return 0;
  });
}
