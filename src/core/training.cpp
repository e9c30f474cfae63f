#include "lifelong_nav/training.h"

#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training_memory.h"

namespace lifelong_nav
{
TrainedModel trainModel(const TopoMap& map, const DqnConfig& config, uint64_t seed, const TrainingCallbacks& callbacks)
{
  checkTrainingFits(map, config);  // refuse up front what could not be allocated
  const NavMdp mdp(map, Rewards(), config.gamma);
  DqnAgent agent(mdp, config, seed);
  Trainer trainer(mdp, agent, seed);
  if (callbacks.on_episode)
    trainer.setEpisodeCallback(callbacks.on_episode);
  if (callbacks.on_eval)
    trainer.setEvalCallback([&](const EvalRecord& e, const EvaluationResult&) { callbacks.on_eval(e); });
  if (callbacks.should_stop)
    trainer.setStopCondition(callbacks.should_stop);

  TrainedModel out{ Model{ ModelInfo(), agent.network() }, TrainingRun(), EvaluationResult() };
  out.result = trainer.run();
  // A stopped run (a cancelled goal) is not evaluated: on a large map that would delay the cancel by a whole
  // evaluation, and its model is discarded (docs/ros_api.md, "Bounded work").
  if (config.fixed_goal < 0 && !out.result.stopped)
    out.evaluation = evaluate(mdp, ShortestPaths(map), agent.policy());
  out.model.network = agent.network();
  out.model.info = trainedModelInfo(map, agent.network(), config, seed, out.result,
                                    config.fixed_goal < 0 ? out.evaluation.testSuccessRate() : -1.0);
  out.epsilon_decay = trainer.epsilonDecay();
  out.final_epsilon = trainer.epsilon();
  return out;
}

ModelInfo trainedModelInfo(const TopoMap& map, const Mlp& network, const DqnConfig& config, uint64_t seed,
                           const TrainingRun& result, double test_success_rate)
{
  ModelInfo info = makeModelInfo(map, network);
  info.fixed_goal = config.fixed_goal;
  info.profile = config.profile;
  info.config = describeConfig(config);
  info.seed = seed;
  info.episodes = result.episodes;
  info.env_steps = result.env_steps;
  info.updates = result.updates;
  info.test_success_rate = test_success_rate;
  return info;
}

void MovingSuccess::add(bool success)
{
  recent_.push_back(success ? 1 : 0);
  sum_ += success ? 1 : 0;
  if (static_cast<int>(recent_.size()) > window_)
  {
    sum_ -= recent_.front();
    recent_.pop_front();
  }
}
}  // namespace lifelong_nav
