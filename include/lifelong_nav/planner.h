/// @file planner.h
/// A trained model on its map, for planning: greedy routes between nodes and their test, without any training
/// state. The evaluate and plan_route tools and the planner node use it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
class RoutePlanner
{
public:
  /// Throws ModelError naming `model_path` when the model was trained for another map or is a single-goal network.
  RoutePlanner(std::shared_ptr<const TopoMap> map, Model model, std::string model_path);
  RoutePlanner(const RoutePlanner&) = delete;
  RoutePlanner& operator=(const RoutePlanner&) = delete;

  /// Load `model_path` (loadModel) for `map`.
  static std::shared_ptr<const RoutePlanner> load(std::shared_ptr<const TopoMap> map, const std::string& model_path);

  const TopoMap& map() const
  {
    return *map_;
  }
  std::shared_ptr<const TopoMap> mapPtr() const
  {
    return map_;
  }
  const NavMdp& mdp() const
  {
    return mdp_;
  }
  const ShortestPaths& distances() const
  {
    return distances_;
  }
  const ModelInfo& info() const
  {
    return model_.info;
  }
  const Mlp& network() const
  {
    return model_.network;
  }
  const std::string& modelPath() const
  {
    return model_path_;
  }

  /// argmax_a Q(s, goal, a) (greedyAction).
  Action greedy(int state, int goal_state) const;
  /// The greedy policy (greedyPolicy() of the model's network on the map).
  Policy policy() const;
  /// The model's greedy rollout from `start` to the destination `goal_state` (rollout()).
  Rollout route(int start, int goal_state) const;
  /// Every test pair of the map (evaluate()).
  EvaluationResult evaluate() const;

private:
  std::shared_ptr<const TopoMap> map_;
  NavMdp mdp_;
  ShortestPaths distances_;
  Model model_;
  std::string model_path_;
  Policy greedy_;
};
}  // namespace lifelong_nav
