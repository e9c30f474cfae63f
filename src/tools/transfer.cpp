// transfer — β-decay transfer learning (docs/transfer.md, docs/cli.md): train a new planner for a changed map, guided
// by the model trained on the old map, and write the new model.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training.h"
#include "lifelong_nav/training_log.h"
#include "lifelong_nav/transfer_trainer.h"

namespace
{
using namespace lifelong_nav;

void usage(std::ostream& os)
{
  os << "usage: transfer --source-map FILE --source-model MODEL --map FILE\n"
        "                --variant none|no-beta|constant-beta|beta-decay [--episodes N] [--seed S] --out MODEL\n"
        "                [--profile paper|fast|RECIPE.yaml] [--log EPISODES.csv] [--curve EVALS.csv] [--quiet]\n"
        "                [transfer options] [training options]\n"
        "  --variant        none: from scratch (exactly `train` with the same profile and seed); no-beta: beta = 1;\n"
        "                   constant-beta: beta = beta0; beta-decay: eq. 5\n"
        "  --log / --curve  per-episode and evaluation CSV (docs/cli.md)\n"
        "Transfer options (docs/transfer.md):\n"
     << cli::optionsUsage(transferOptions())
     << "Training options of the target agent (override the profile, docs/profiles.md; --eval-every sets the\n"
        "evaluation period of time_to_converge, evaluated before training too):\n"
     << cli::optionsUsage()
     << "Progress goes to stderr; the last stdout line is one JSON object with test_success_rate, optimal_path_rate,\n"
        "pairs, episodes, env_steps, updates, wall_s, beta0, jumpstart, time_to_threshold, time_to_converge (null\n"
        "when never reached) and the evaluation curve. Exit 2 on bad arguments or files.\n";
}

std::string orNull(double v)
{
  return v < 0 ? "null" : jsonNumber(v);
}
std::string orNull(int v)
{
  return v < 0 ? "null" : std::to_string(v);
}

/// Progress on stderr: at most one episode line a second, every evaluation.
void reportProgress(TransferTrainer& trainer, int window, bool quiet)
{
  auto moving = std::make_shared<MovingSuccess>(window);
  auto progress = std::make_shared<cli::Progress>(1.0);
  const int episodes = trainer.targetConfig().episodes;
  trainer.setEpisodeCallback([=](const EpisodeRecord& r) {
    moving->add(r.success);
    if (!quiet && progress->due(r.episode == episodes))
    {
      const double t = progress->elapsed();
      std::fprintf(stderr,
                   "transfer: episode %d/%d  eps %.4f  beta %.4f  train success(%d) %.3f  %.0f episodes/s  %.1f s\n",
                   r.episode, episodes, r.epsilon, r.beta, window, moving->rate(), t > 0 ? r.episode / t : 0.0, t);
    }
  });
  trainer.setEvalCallback([quiet](const EvalRecord& e) {
    if (!quiet)
      std::fprintf(stderr, "transfer: episode %d  test success %.4f  optimal %.4f\n", e.episode, e.test_success_rate,
                   e.optimal_path_rate);
  });
}

JsonObject report(const cli::Args& args, const TopoMap& source_map, const TopoMap& map, const TransferTrainer& trainer,
                  uint64_t seed, const TransferResult& res)
{
  const TransferConfig& tc = trainer.config();
  const DqnConfig& c = trainer.targetConfig();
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
      .add("beta0_from", tc.beta0_from_source_success ? "source-success" : "names")
      .raw("jumpstart", orNull(res.metrics.jumpstart))
      .raw("time_to_threshold", orNull(res.metrics.time_to_threshold))
      .raw("time_to_converge", orNull(res.metrics.time_to_converge))
      .add("threshold", tc.threshold)
      .add("variant", toString(tc.variant))
      .add("beta_initial", trainer.schedule().initial())
      .add("beta_min", trainer.schedule().minimum())
      .add("beta_decay", trainer.schedule().factor())
      .add("final_beta", res.log.empty() ? trainer.schedule().initial() : res.log.back().beta)
      .add("epsilon_initial", c.epsilon_initial)
      .add("epsilon_min", c.epsilon_min)
      .add("epsilon_decay_episodes", c.epsilon_decay_episodes > 0 ? c.epsilon_decay_episodes : c.episodes)
      .add("matched_states", trainer.matching().matched())
      .add("matched_by_position", trainer.matching().matchedByPosition())
      .add("target_states", map.numStates())
      .add("source_states", source_map.numStates())
      .add("warm_start", tc.warm_start)
      .add("epsilon_from_beta", tc.epsilon_from_beta)
      .add("match_position", tc.matching.by_position)
      .raw("choices", choices.str())
      .add("profile", c.profile)
      .add("config", describeConfig(c))
      .add("seed", static_cast<long long>(seed))
      .add("hidden", c.hidden)
      .add("target_period", c.target_update_period)
      .add("double_dqn", c.double_dqn)
      .add("map", map.name())
      .add("map_file", args.str("map"))
      .add("source_map", source_map.name())
      .add("source_map_file", args.str("source-map"))
      .add("source_model", args.str("source-model"))
      .add("model", args.str("out"))
      .raw("curve", curve)
      .raw("failures", cli::failuresJson(map, ev));
  if (args.has("log"))
    json.add("log", args.str("log"));
  if (args.has("curve"))
    json.add("curve_file", args.str("curve"));
  return json;
}
}  // namespace

int main(int argc, char** argv)
{
  return cli::runTool("transfer", [&]() -> int {
    const cli::Args args(argc, argv,
                         cli::withOptions(cli::withOptions({ "source-map", "source-model", "map", "variant", "seed",
                                                             "out", "profile", "log", "curve" }),
                                          transferOptions()),
                         { "quiet" }, cli::flagsOf(transferOptions()));
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    ConfigOverrides options = cli::optionValues(args);
    for (const auto& kv : cli::optionValues(args, transferOptions()))
      options.insert(kv);
    const TransferConfig tc = resolveTransferConfig(args.required("variant"), options);
    const TopoMap source_map = TopoMap::load(resolveMapArgument(args.required("source-map")));
    const TopoMap map = TopoMap::load(resolveMapArgument(args.required("map")));
    const std::string source_model_path = args.required("source-model");
    args.required("out");
    std::vector<NamedPath> inputs = cli::mapInputs("--source-map", source_map);
    for (const NamedPath& p : cli::mapInputs("--map", map))
      inputs.push_back(p);
    inputs.push_back({ "--source-model", source_model_path });
    cli::OutputFiles out(args, { "out", "log", "curve" }, inputs);
    const Model source = loadModel(source_model_path);
    checkModelMatchesMap(source.info, source_map, source_model_path);
    if (source.info.fixed_goal >= 0)
      throw ModelError(source_model_path + ": a single-goal model (fixed goal) cannot guide a transfer");
    const DqnConfig c = resolveConfig(args.str("profile", kToolProfile), map, trainingOptions(options));
    const uint64_t seed = static_cast<uint64_t>(args.integer("seed", 0, 0, (1LL << 62)));

    if (!recipeNote(c).empty() && !args.flag("quiet"))
      std::fprintf(stderr, "transfer: %s\n", recipeNote(c).c_str());
    TransferTrainer trainer(source_map, source.network, map, c, tc, seed);
    if (!args.flag("quiet"))
      std::fprintf(stderr, "transfer: %s -> %s  variant %s  beta0 %.4f (%s; %d of %d target states shared)  "
                   "profile %s  %d episodes  hidden %d\n", source_map.name().c_str(), map.name().c_str(),
                   toString(tc.variant), trainer.beta0(), tc.beta0_from_source_success ? "source success" : "eq. 7",
                   trainer.matching().matched(), map.numStates(), c.profile.c_str(), trainer.targetConfig().episodes,
                   trainer.targetConfig().hidden);
    reportProgress(trainer, tc.window, args.flag("quiet"));
    const TransferResult res = trainer.run();

    if (out.has("log"))
      out.write("log", episodeCsv(map, res.log));
    if (out.has("curve"))
      out.write("curve", evaluationCsv(res.evals));
    const ModelInfo info = trainedModelInfo(map, trainer.agent().network(), trainer.targetConfig(), seed, res.train,
                                            res.final_evaluation.testSuccessRate());
    out.write("out", serializeModel(info, trainer.agent().network()));
    out.commit();
    std::cout << report(args, source_map, map, trainer, seed, res).str() << std::endl;
    return 0;
  });
}
