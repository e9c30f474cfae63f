#include "lifelong_nav/planner.h"

#include <utility>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
RoutePlanner::RoutePlanner(std::shared_ptr<const TopoMap> map, Model model, std::string model_path)
  : map_(std::move(map)), mdp_(*map_), distances_(*map_), model_(std::move(model)), model_path_(std::move(model_path))
{
  checkModelMatchesMap(model_.info, *map_, model_path_);
  if (model_.info.fixed_goal >= 0)
    throw ModelError("model " + model_path_ + " is a single-goal network (Table 1 experiment); planning needs a " +
                     "goal-conditioned model");
  greedy_ = greedyPolicy(*map_, model_.network);
}

std::shared_ptr<const RoutePlanner> RoutePlanner::load(std::shared_ptr<const TopoMap> map, const std::string& model_path)
{
  return std::make_shared<const RoutePlanner>(std::move(map), loadModel(model_path), model_path);
}

Action RoutePlanner::greedy(int state, int goal_state) const
{
  return greedy_(state, goal_state);
}

Policy RoutePlanner::policy() const
{
  return greedy_;
}

Rollout RoutePlanner::route(int start, int goal_state) const
{
  if (map_->goalIndex(goal_state) < 0)
    throw ArgumentError("route: " + map_->stateName(goal_state) + " is not a destination of map " + map_->source());
  return rollout(mdp_, start, goal_state, greedy_);
}

EvaluationResult RoutePlanner::evaluate() const
{
  return lifelong_nav::evaluate(mdp_, distances_, greedy_);
}
}  // namespace lifelong_nav
