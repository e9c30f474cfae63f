// plan_route — the route a trained model (or the BFS oracle) takes from one node to another, as node names and
// as metric poses through the corridors' `via` corners, ready for the path follower (docs/mdp.md, docs/cli.md).
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"

namespace
{
using namespace lifelong_nav;

void usage(std::ostream& os)
{
  os << "usage: plan_route --map FILE (--model MODEL | --oracle) --start NODE --goal NODE\n"
        "       plan_route --map FILE (--model MODEL | --oracle) --all-pairs\n"
        "Greedy rollout (at most |S| steps) of a trained model, or of the BFS oracle with --oracle, from --start\n"
        "to --goal (a destination). The last stdout line is one JSON object: success, optimal, steps,\n"
        "tree_distance, node_path (names, U when the policy leaves the map), poses ([[x, y], ...] in the map\n"
        "frame: the nodes' poses with the `via` corners of every edge between them, in travel order), length_m.\n"
        "--all-pairs instead evaluates every (start, goal) pair like `evaluate` (test_success_rate,\n"
        "optimal_path_rate, pairs, ...), which with --oracle checks the map's BFS oracle.\n"
        "Exit 0 when the route reaches the goal (or, with --all-pairs, when every pair does), 1 when it does\n"
        "not, 2 on bad arguments, an unknown node, a bad map or a model trained for another map.\n";
}

/// State index of a node name; U and unknown names are refused naming the map.
int nodeByName(const TopoMap& map, const std::string& name, const std::string& option)
{
  const int s = map.find(name);
  if (s < 0 || s == map.unknownState())
    throw cli::UsageError("--" + option + ": no node named '" + name + "' in map " + map.source());
  return s;
}

/// Metric points of a node path: each node's pose, with the `via` corners of the edge leading to it
/// (as written when going down the tree, reversed when going up). Stops at U, which has no pose.
std::vector<Point2> routePoses(const TopoMap& map, const std::vector<int>& path)
{
  std::vector<Point2> out;
  for (size_t i = 0; i < path.size(); ++i)
  {
    const int s = path[i];
    if (s == map.unknownState())
      break;
    if (i > 0)
    {
      const int prev = path[i - 1];
      if (map.parent(s) == prev)  // down: parent -> child, the child's via in order
        out.insert(out.end(), map.node(s).via.begin(), map.node(s).via.end());
      else if (map.parent(prev) == s)  // up: child -> parent, the child's via reversed
        out.insert(out.end(), map.node(prev).via.rbegin(), map.node(prev).via.rend());
    }
    out.push_back({map.node(s).x, map.node(s).y});
  }
  return out;
}

double polylineLength(const std::vector<Point2>& pts)
{
  double len = 0.0;
  for (size_t i = 1; i < pts.size(); ++i)
    len += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
  return len;
}

std::string posesJson(const std::vector<Point2>& pts)
{
  std::string s = "[";
  for (size_t i = 0; i < pts.size(); ++i)
    s += (i ? ",[" : "[") + jsonNumber(pts[i].x) + "," + jsonNumber(pts[i].y) + "]";
  return s + "]";
}

std::vector<std::string> names(const TopoMap& map, const std::vector<int>& path)
{
  std::vector<std::string> out;
  for (int s : path)
    out.push_back(map.stateName(s));
  return out;
}
}  // namespace

int main(int argc, char** argv)
{
  return cli::runTool("plan_route", [&]() -> int {
    const cli::Args args(argc, argv, {"map", "model", "start", "goal"}, {"oracle", "all-pairs"});
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::string map_path = args.required("map");
    const bool oracle = args.flag("oracle");
    const bool all_pairs = args.flag("all-pairs");
    if (oracle == args.has("model"))
      throw cli::UsageError(oracle ? "--oracle and --model exclude each other" : "give --model MODEL or --oracle");
    if (all_pairs && (args.has("start") || args.has("goal")))
      throw cli::UsageError("--all-pairs takes no --start or --goal");

    const TopoMap map = TopoMap::load(map_path);
    int start = -1, goal = -1;
    if (!all_pairs)
    {
      start = nodeByName(map, args.required("start"), "start");
      goal = nodeByName(map, args.required("goal"), "goal");
      if (map.goalIndex(goal) < 0)
        throw cli::UsageError("--goal: node '" + map.stateName(goal) + "' of map " + map_path +
                              " is not a destination (the network is conditioned on destinations only)");
      if (start == goal)
        throw cli::UsageError("--start and --goal are the same node '" + map.stateName(start) + "'");
    }

    const NavMdp mdp(map);
    const TreeDistances dist(map);
    // The agent must outlive the policy, which refers to it.
    std::unique_ptr<DqnAgent> agent;
    Policy policy;
    std::string model_path, profile = "oracle";
    if (oracle)
      policy = oraclePolicy(dist);
    else
    {
      model_path = args.required("model");
      Model model = loadModel(model_path);
      checkModelMatchesMap(model.info, map, model_path);
      if (model.info.fixed_goal >= 0)
        throw ModelError("model " + model_path + " is a single-goal network (Table 1 experiment); plan_route " +
                         "needs a goal-conditioned model");
      DqnConfig c = paperProfile(map);
      c.replay_capacity = 1;  // greedy use only: no replay memory
      agent = std::make_unique<DqnAgent>(mdp, c, model.network);
      policy = agent->policy();
      profile = model.info.profile;
    }

    JsonObject json;
    int status = 0;
    if (all_pairs)
    {
      const EvaluationResult ev = evaluate(mdp, dist, policy);
      json.add("test_success_rate", ev.testSuccessRate())
          .add("optimal_path_rate", ev.optimalPathRate())
          .add("pairs", ev.pairs)
          .add("successes", ev.successes)
          .add("optimal", ev.optimal)
          .raw("failures", cli::failuresJson(map, ev));
      status = ev.successes == ev.pairs ? 0 : 1;
      std::cerr << "plan_route: " << map.name() << " (" << (oracle ? "BFS oracle" : model_path) << "): " << ev.successes
                << "/" << ev.pairs << " pairs reach their goal, " << ev.optimal << " optimally" << std::endl;
    }
    else
    {
      // The same rollout as the evaluator's (docs/mdp.md): greedy, at most |S| steps, U ends it.
      Episode ep(mdp, start, goal);
      while (!ep.done())
        ep.step(policy(ep.state(), goal));
      const bool success = ep.reachedGoal();
      const int optimum = dist.distance(start, goal);
      const std::vector<Point2> poses = routePoses(map, ep.path());
      json.add("success", success)
          .add("optimal", success && ep.steps() == optimum)
          .add("steps", ep.steps())
          .add("tree_distance", optimum)
          .add("start", map.stateName(start))
          .add("goal", map.stateName(goal))
          .add("node_path", names(map, ep.path()))
          .add("bfs_path", names(map, dist.path(start, goal)))
          .raw("poses", posesJson(poses))
          .add("length_m", polylineLength(poses));
      status = success ? 0 : 1;
      std::cerr << "plan_route: " << map.stateName(start) << " -> " << map.stateName(goal) << ": ";
      for (size_t i = 0; i < ep.path().size(); ++i)
        std::cerr << (i ? " " : "") << map.stateName(ep.path()[i]);
      std::cerr << (success ? "" : "  (does NOT reach the goal)") << std::endl;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json.add("map", map.name())
        .add("map_file", map_path)
        .add("frame_id", map.frameId())
        .add("policy", oracle ? "oracle" : "model")
        .add("model", model_path)
        .add("profile", profile)
        .add("wall_s", wall);
    std::cout << json.str() << std::endl;
    return status;
  });
}
