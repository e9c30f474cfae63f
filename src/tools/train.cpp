// train — train a DQN planner on a topological map (docs/profiles.md, docs/cli.md) and write the model file.
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training_memory.h"

namespace
{
void usage(std::ostream& os)
{
  os << "usage: train --map FILE [--profile paper|fast] [--episodes N] [--seed S] --out MODEL\n"
        "             [--log EPISODES.csv] [--eval-every N] [--curve EVALS.csv] [--quiet]\n"
        "  ablation / experiment knobs (override the profile):\n"
        "             [--hidden H] [--batch B] [--lr A] [--gamma G] [--replay N] [--epsilon-init E]\n"
        "             [--epsilon-min E] [--epsilon-episodes N] [--epsilon-decay FACTOR] [--double-dqn 0|1]\n"
        "             [--target-period N]\n"
        "             [--her K (-1 = every goal)] [--sparse-adam 0|1] [--updates-per-step K]\n"
        "             [--stop-when-optimal 0|1] [--explore-safe 0|1 (random actions skip moves seen to reach U)]\n"
        "             [--fixed-goal NODE (single-goal network, Table 1)]\n"
        "Progress goes to stderr; the last stdout line is one JSON object with test_success_rate,\n"
        "optimal_path_rate, pairs, episodes, env_steps, updates, wall_s and more. Exit 2 on bad arguments or files.\n";
}

std::string csvNumber(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

int main(int argc, char** argv)
{
  using namespace lifelong_nav;
  return cli::runTool("train", [&]() -> int {
    const cli::Args args(argc, argv,
                         {"map",
                          "profile",
                          "episodes",
                          "seed",
                          "out",
                          "log",
                          "eval-every",
                          "curve",
                          "hidden",
                          "batch",
                          "lr",
                          "gamma",
                          "replay",
                          "epsilon-init",
                          "epsilon-min",
                          "epsilon-episodes",
                          "epsilon-decay",
                          "double-dqn",
                          "target-period",
                          "her",
                          "sparse-adam",
                          "updates-per-step",
                          "stop-when-optimal",
                          "explore-safe",
                          "fixed-goal"},
                         {"quiet"});
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const std::string map_path = args.required("map");
    const std::string out_path = args.required("out");
    const TopoMap map = TopoMap::load(map_path);
    cli::checkOutputs(args, {"out", "log", "curve"}, cli::mapInputs("--map", map));
    const NavMdp mdp(map);
    DqnConfig c = profileByName(args.str("profile", "paper"), map);
    const uint64_t seed = static_cast<uint64_t>(args.integer("seed", 0, 0, (1LL << 62)));
    c.episodes = static_cast<int>(args.integer("episodes", c.episodes, 1, 100000000));
    if (args.has("episodes") && c.profile == "fast" && !args.has("epsilon-episodes"))
      c.epsilon_decay_episodes = std::min(c.epsilon_decay_episodes, c.episodes);
    c.eval_every = static_cast<int>(args.integer("eval-every", c.eval_every, 0, 100000000));
    c.hidden = static_cast<int>(args.integer("hidden", c.hidden, 1, 100000));
    c.batch_size = static_cast<int>(args.integer("batch", c.batch_size, 1, 1000000));
    c.adam.learning_rate = args.real("lr", c.adam.learning_rate, 1e-9, 10.0);
    c.gamma = args.real("gamma", c.gamma, 0.0, 1.0);
    c.replay_capacity =
        static_cast<size_t>(args.integer("replay", static_cast<long long>(c.replay_capacity), 1, 1000000000));
    cli::applyExplorationOptions(args, c);
    c.epsilon_decay = args.real("epsilon-decay", c.epsilon_decay, 0.0, 1.0);
    c.her_goals = static_cast<int>(args.integer("her", c.her_goals, -1, 100000));
    c.sparse_adam = args.integer("sparse-adam", c.sparse_adam, 0, 1) != 0;
    c.updates_per_step = static_cast<int>(args.integer("updates-per-step", c.updates_per_step, 0, 1000));
    c.stop_when_optimal = args.integer("stop-when-optimal", c.stop_when_optimal, 0, 1) != 0;
    c.explore_safe = args.integer("explore-safe", c.explore_safe, 0, 1) != 0;
    if (args.has("fixed-goal"))
    {
      const std::string name = args.str("fixed-goal");
      const int g = map.find(name);
      if (g < 0 || map.goalIndex(g) < 0)
        throw cli::UsageError("--fixed-goal '" + name + "' is not a destination of map " + map_path);
      c.fixed_goal = g;
      c.her_goals = 0;
      c.eval_every = 0;
      c.stop_when_optimal = false;
    }
    const bool quiet = args.flag("quiet");

    checkTrainingFits(map, c);

    // Outputs are written to temporaries and renamed together at the end (file_io.h): a failed run leaves none.
    std::unique_ptr<AtomicFile> log, curve;
    if (args.has("log"))
    {
      log = std::make_unique<AtomicFile>(args.str("log"), "--log");
      log->write("episode,epsilon,reward,success,steps,start,goal\n");
    }
    if (args.has("curve"))
    {
      curve = std::make_unique<AtomicFile>(args.str("curve"), "--curve");
      curve->write("episode,test_success_rate,optimal_path_rate,wall_s\n");
    }

    DqnAgent agent(mdp, c, seed);
    Trainer trainer(mdp, agent, seed);
    cli::Progress progress(1.0);
    std::deque<int> window;
    int window_sum = 0;
    trainer.setEpisodeCallback([&](const EpisodeRecord& r) {
      window.push_back(r.success);
      window_sum += r.success;
      if (window.size() > 100)
      {
        window_sum -= window.front();
        window.pop_front();
      }
      if (log)
        log->write(std::to_string(r.episode) + ',' + csvNumber(r.epsilon) + ',' + csvNumber(r.reward) + ',' +
                   (r.success ? "1" : "0") + ',' + std::to_string(r.steps) + ',' + map.stateName(r.start) + ',' +
                   map.stateName(r.goal) + '\n');
      if (!quiet && progress.due(r.episode == c.episodes))
      {
        const double t = progress.elapsed();
        std::fprintf(stderr, "train: episode %d/%d  eps %.4f  train success(100) %.3f  %.0f episodes/s  %.1f s\n",
                     r.episode, c.episodes, r.epsilon, static_cast<double>(window_sum) / window.size(),
                     t > 0 ? r.episode / t : 0.0, t);
      }
    });
    trainer.setEvalCallback([&](const EvalRecord& e, const EvaluationResult&) {
      if (curve)
        curve->write(std::to_string(e.episode) + ',' + csvNumber(e.test_success_rate) + ',' +
                     csvNumber(e.optimal_path_rate) + ',' + csvNumber(progress.elapsed()) + '\n');
      if (!quiet)
        std::fprintf(stderr, "train: episode %d  test success %.4f  optimal %.4f\n", e.episode, e.test_success_rate,
                     e.optimal_path_rate);
    });

    const TrainResult res = trainer.run();

    JsonObject json;
    double success = -1.0, optimal = -1.0;
    int pairs = 0;
    std::string failures = "[]";
    if (c.fixed_goal < 0)
    {
      const TreeDistances dist(map);
      const EvaluationResult ev = evaluate(mdp, dist, agent.policy());
      success = ev.testSuccessRate();
      optimal = ev.optimalPathRate();
      pairs = ev.pairs;
      failures = cli::failuresJson(map, ev);
    }
    ModelInfo info = makeModelInfo(map, agent.network());
    info.fixed_goal = c.fixed_goal;
    info.profile = c.profile;
    info.seed = seed;
    info.episodes = res.episodes;
    info.env_steps = res.env_steps;
    info.updates = res.updates;
    info.test_success_rate = success;
    AtomicFile model(out_path, "--out");
    model.write(serializeModel(info, agent.network()));
    commitAll({&model, log.get(), curve.get()});

    double train_success = 0.0;
    for (const EpisodeRecord& r : res.episodes_log)
      train_success += r.success;
    train_success = res.episodes ? train_success / res.episodes : 0.0;
    if (c.fixed_goal < 0)
      json.add("test_success_rate", success).add("optimal_path_rate", optimal);
    else
      json.addNull("test_success_rate").addNull("optimal_path_rate");
    json.add("pairs", pairs)
        .add("episodes", res.episodes)
        .add("env_steps", static_cast<long long>(res.env_steps))
        .add("updates", static_cast<long long>(res.updates))
        .add("wall_s", res.wall_s)
        .add("env_steps_per_s", res.wall_s > 0 ? res.env_steps / res.wall_s : 0.0)
        .add("updates_per_s", res.wall_s > 0 ? res.updates / res.wall_s : 0.0)
        .add("profile", c.profile)
        .add("seed", static_cast<long long>(seed))
        .add("map", map.name())
        .add("map_file", map_path)
        .add("states", map.numStates())
        .add("goals", map.numGoals())
        .add("hidden", c.hidden)
        .add("batch_size", c.batch_size)
        .add("explore_safe", c.explore_safe)
        .add("epsilon_decay", trainer.epsilonDecay())
        .add("final_epsilon", trainer.epsilon())
        .add("training_success_rate", train_success)
        .add("moving_training_success", window.empty() ? 0.0 : static_cast<double>(window_sum) / window.size())
        .add("converged_episode", res.converged_episode);
    if (c.fixed_goal >= 0)
      json.add("fixed_goal", map.stateName(c.fixed_goal));
    json.add("model", out_path).raw("failures", failures);
    if (args.has("log"))
      json.add("log", args.str("log"));
    if (args.has("curve"))
      json.add("curve", args.str("curve"));
    std::cout << json.str() << std::endl;
    return 0;
  });
}
