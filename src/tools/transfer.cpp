// transfer — β-decay transfer learning (docs/transfer.md, docs/cli.md): train a new planner for a changed map, guided by the model
// trained on the old map, and write the new model.
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training_memory.h"
#include "lifelong_nav/transfer_trainer.h"

namespace
{
void usage(std::ostream& os)
{
  os << "usage: transfer --source-map FILE --source-model MODEL --map FILE\n"
        "                --variant none|no-beta|constant-beta|beta-decay [--episodes N] [--seed S]\n"
        "                [--threshold T] [--eval-every N] --out MODEL\n"
        "                [--profile paper|fast] [--beta-episodes N] [--beta-min B] [--window N]\n"
        "                [--warm-start] [--epsilon-from-beta] [--match-position] [--position-tolerance M]\n"
        "                [--epsilon-init E] [--epsilon-min E] [--epsilon-episodes N] [--target-period N]\n"
        "                [--double-dqn 0|1] [--beta0-from names|source-success]\n"
        "                [--log EPISODES.csv] [--curve EVALS.csv] [--quiet]\n"
        "  --variant        none: from scratch; no-beta: beta = 1; constant-beta: beta = beta0; beta-decay: eq. 5\n"
        "  --episodes       training episodes (default: the profile's for the target map)\n"
        "  --threshold      training success threshold of time_to_threshold (default 0.425, the paper's)\n"
        "  --eval-every     test evaluation period in episodes (default 100; also before training)\n"
        "  --beta-episodes  episodes over which beta decays to beta_min (default: epsilon's)\n"
        "  --epsilon-*      the target agent's epsilon schedule (eq. 5; default: the profile's, decaying over "
        "--episodes)\n"
        "  --target-period  updates between target-network copies (0: bootstrap from the online net, the paper's)\n"
        "  --beta-min       final beta (default 0.1 * beta0)\n"
        "  --warm-start     beyond the paper: start from the source weights of shared states and goals\n"
        "  --epsilon-from-beta beyond the paper: epsilon from max(0.05, 1 - beta0) down to a tenth of that\n"
        "  --match-position beyond the paper: also match renamed nodes by position (within --position-tolerance m)\n"
        "  --beta0-from     names: eq. 7 (default); source-success, beyond the paper: the source agent's testing\n"
        "                   success on the target map\n"
        "  --log / --curve  per-episode CSV (episode,epsilon,beta,reward,success,steps,choice_*) and evaluation CSV\n"
        "Progress goes to stderr; the last stdout line is one JSON object with test_success_rate, optimal_path_rate,\n"
        "pairs, episodes, env_steps, updates, wall_s, beta0, jumpstart, time_to_threshold, time_to_converge (null\n"
        "when never reached) and the evaluation curve. Exit 2 on bad arguments or files.\n";
}

std::string orNull(double v)
{
  return v < 0 ? "null" : lifelong_nav::jsonNumber(v);
}
std::string orNull(int v)
{
  return v < 0 ? "null" : std::to_string(v);
}
}  // namespace

int main(int argc, char** argv)
{
  using namespace lifelong_nav;
  return cli::runTool("transfer", [&]() -> int {
    const cli::Args args(
        argc, argv, {"source-map",       "source-model",       "map",       "variant", "episodes",      "seed",
                     "threshold",        "eval-every",         "out",       "profile", "beta-episodes", "beta-min",
                     "window",           "position-tolerance", "log",       "curve",   "epsilon-init",  "epsilon-min",
                     "epsilon-episodes", "target-period",      "double-dqn", "beta0-from"},
        {"warm-start", "epsilon-from-beta", "match-position", "quiet"});
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const std::string source_map_path = args.required("source-map");
    const std::string source_model_path = args.required("source-model");
    const std::string map_path = args.required("map");
    const std::string out_path = args.required("out");
    TransferConfig tc;
    tc.variant = transferVariantFromString(args.required("variant"));
    tc.threshold = args.real("threshold", tc.threshold, 0.0, 1.0);
    tc.eval_every = static_cast<int>(args.integer("eval-every", tc.eval_every, 0, 100000000));
    tc.window = static_cast<int>(args.integer("window", tc.window, 1, 100000000));
    tc.beta_decay_episodes = static_cast<int>(args.integer("beta-episodes", 0, 1, 100000000));
    tc.beta_min = args.real("beta-min", -1.0, 0.0, 1.0);
    tc.warm_start = args.flag("warm-start");
    tc.epsilon_from_beta = args.flag("epsilon-from-beta");
    if (tc.epsilon_from_beta && (args.has("epsilon-init") || args.has("epsilon-min")))
      throw cli::UsageError(
          "--epsilon-from-beta sets epsilon itself; do not combine it with --epsilon-init/--epsilon-min");
    const std::string beta0_from = args.str("beta0-from", "names");
    if (beta0_from != "names" && beta0_from != "source-success")
      throw cli::UsageError("--beta0-from must be names or source-success, got '" + beta0_from + "'");
    tc.beta0_from_source_success = beta0_from == "source-success";
    tc.matching.by_position = args.flag("match-position");
    tc.matching.position_tolerance = args.real("position-tolerance", tc.matching.position_tolerance, 0.0, 1e6);
    const bool quiet = args.flag("quiet");

    const TopoMap source_map = TopoMap::load(source_map_path);
    const TopoMap map = TopoMap::load(map_path);
    const Model source = loadModel(source_model_path);
    std::vector<NamedPath> inputs = cli::mapInputs("--source-map", source_map);
    for (const NamedPath& p : cli::mapInputs("--map", map))
      inputs.push_back(p);
    inputs.push_back({"--source-model", source_model_path});
    cli::checkOutputs(args, {"out", "log", "curve"}, inputs);
    checkModelMatchesMap(source.info, source_map, source_model_path);
    if (source.info.fixed_goal >= 0)
      throw ModelError(source_model_path + ": a single-goal model (fixed goal) cannot guide a transfer");

    DqnConfig c = profileByName(args.str("profile", "paper"), map);
    const uint64_t seed = static_cast<uint64_t>(args.integer("seed", 0, 0, (1LL << 62)));
    c.episodes = static_cast<int>(args.integer("episodes", c.episodes, 1, 100000000));
    if (args.has("episodes") && c.epsilon_decay_episodes > c.episodes)
      c.epsilon_decay_episodes = c.episodes;
    cli::applyExplorationOptions(args, c);

    checkTrainingFits(map, c, 1);
    // All outputs are written to temporaries first and renamed together once complete (file_io.h).
    AtomicFile out(out_path, "--out");
    std::unique_ptr<AtomicFile> log, curve_file;
    if (args.has("log"))
      log = std::make_unique<AtomicFile>(args.str("log"), "--log");
    if (args.has("curve"))
      curve_file = std::make_unique<AtomicFile>(args.str("curve"), "--curve");

    TransferTrainer trainer(source_map, source.network, map, c, tc, seed);
    const DqnConfig& tcfg = trainer.targetConfig();
    if (!quiet)
      std::fprintf(stderr,
                   "transfer: %s -> %s  variant %s  beta0 %.4f (%s; %d of %d target states shared)  profile %s  "
                   "%d episodes  hidden %d\n",
                   source_map.name().c_str(), map.name().c_str(), toString(tc.variant), trainer.beta0(),
                   tc.beta0_from_source_success ? "source's testing success on the target" : "eq. 7",
                   trainer.matching().matched(), map.numStates(), tcfg.profile.c_str(), tcfg.episodes, tcfg.hidden);
    cli::Progress progress(1.0);
    std::deque<int> window;
    int window_sum = 0;
    trainer.setEpisodeCallback([&](const TransferEpisodeRecord& r) {
      window.push_back(r.episode.success);
      window_sum += r.episode.success;
      if (static_cast<int>(window.size()) > tc.window)
      {
        window_sum -= window.front();
        window.pop_front();
      }
      if (!quiet && progress.due(r.episode.episode == tcfg.episodes))
      {
        const double t = progress.elapsed();
        std::fprintf(stderr,
                     "transfer: episode %d/%d  eps %.4f  beta %.4f  train success(%d) %.3f  %.0f episodes/s  %.1f s\n",
                     r.episode.episode, tcfg.episodes, r.episode.epsilon, r.beta, tc.window,
                     static_cast<double>(window_sum) / window.size(), t > 0 ? r.episode.episode / t : 0.0, t);
      }
    });
    trainer.setEvalCallback([&](const EvalRecord& e) {
      if (!quiet)
        std::fprintf(stderr, "transfer: episode %d  test success %.4f  optimal %.4f\n", e.episode, e.test_success_rate,
                     e.optimal_path_rate);
    });

    const TransferResult res = trainer.run();

    if (log)
      log->write(trainingCsv(res.log));
    if (curve_file)
      curve_file->write(evaluationCsv(res.evals));
    ModelInfo info = makeModelInfo(map, trainer.agent().network());
    info.profile = tcfg.profile;
    info.seed = seed;
    info.episodes = res.train.episodes;
    info.env_steps = res.train.env_steps;
    info.updates = res.train.updates;
    info.test_success_rate = res.final_evaluation.testSuccessRate();
    out.write(serializeModel(info, trainer.agent().network()));
    commitAll({&out, log.get(), curve_file.get()});

    std::string curve = "[";
    for (size_t i = 0; i < res.evals.size(); ++i)
    {
      JsonObject e;
      e.add("episode", res.evals[i].episode)
          .add("test_success_rate", res.evals[i].test_success_rate)
          .add("optimal_path_rate", res.evals[i].optimal_path_rate);
      curve += (i ? "," : "") + e.str();
    }
    curve += "]";
    JsonObject choices;
    choices.add("experience", static_cast<long long>(res.choices.experience))
        .add("exploration", static_cast<long long>(res.choices.exploration))
        .add("exploitation", static_cast<long long>(res.choices.exploitation));

    const EvaluationResult& ev = res.final_evaluation;
    JsonObject json;
    json.add("test_success_rate", ev.testSuccessRate())
        .add("optimal_path_rate", ev.optimalPathRate())
        .add("pairs", ev.pairs)
        .add("episodes", res.train.episodes)
        .add("env_steps", static_cast<long long>(res.train.env_steps))
        .add("updates", static_cast<long long>(res.train.updates))
        .add("wall_s", res.train.wall_s)
        .add("beta0", trainer.beta0())
        .add("beta0_names", trainer.beta0Names())
        .add("beta0_from", beta0_from)
        .raw("jumpstart", orNull(res.metrics.jumpstart))
        .raw("time_to_threshold", orNull(res.metrics.time_to_threshold))
        .raw("time_to_converge", orNull(res.metrics.time_to_converge))
        .add("threshold", tc.threshold)
        .add("variant", toString(tc.variant))
        .add("beta_initial", trainer.schedule().initial())
        .add("beta_min", trainer.schedule().minimum())
        .add("beta_decay", trainer.schedule().factor())
        .add("final_beta", res.log.empty() ? trainer.schedule().initial() : res.log.back().beta)
        .add("epsilon_initial", tcfg.epsilon_initial)
        .add("epsilon_min", tcfg.epsilon_min)
        .add("epsilon_decay_episodes", tcfg.epsilon_decay_episodes > 0 ? tcfg.epsilon_decay_episodes : tcfg.episodes)
        .add("matched_states", trainer.matching().matched())
        .add("matched_by_position", trainer.matching().matchedByPosition())
        .add("target_states", map.numStates())
        .add("source_states", source_map.numStates())
        .add("warm_start", tc.warm_start)
        .add("epsilon_from_beta", tc.epsilon_from_beta)
        .add("match_position", tc.matching.by_position)
        .raw("choices", choices.str())
        .add("profile", tcfg.profile)
        .add("seed", static_cast<long long>(seed))
        .add("hidden", tcfg.hidden)
        .add("target_period", tcfg.target_update_period)
        .add("double_dqn", tcfg.double_dqn)
        .add("map", map.name())
        .add("map_file", map_path)
        .add("source_map", source_map.name())
        .add("source_map_file", source_map_path)
        .add("source_model", source_model_path)
        .add("model", out_path)
        .raw("curve", curve)
        .raw("failures", cli::failuresJson(map, ev));
    if (args.has("log"))
      json.add("log", args.str("log"));
    if (args.has("curve"))
      json.add("curve_file", args.str("curve"));
    std::cout << json.str() << std::endl;
    return 0;
  });
}
