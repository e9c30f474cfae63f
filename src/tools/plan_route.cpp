// plan_route — the route a trained model (or the oracle: BFS on trees, Dijkstra on graph maps) takes from one node to another, as node names and as
// metric poses through the corridors' `via` corners, ready for the path follower (docs/mdp.md, docs/cli.md).
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/planner.h"
#include "lifelong_nav/route.h"

namespace
{
using namespace lifelong_nav;

void usage(std::ostream& os)
{
  os << "usage: plan_route --map FILE (--model MODEL | --oracle) --start NODE --goal NODE\n"
        "       plan_route --map FILE (--model MODEL | --oracle) --all-pairs\n"
        "Greedy rollout (at most |S| steps, stopped at U or on a loop) of a trained model, or of the oracle with\n"
        "--oracle (BFS on a tree map, Dijkstra over edge lengths on a graph map), from --start to --goal (a\n"
        "destination). The last stdout line is one JSON object: success, optimal, steps, shortest_steps, end (goal,\n"
        "unknown, loop, step_limit), node_path (names, U when the policy leaves the map), shortest_path (the\n"
        "oracle's), poses ([[x, y], ...] in the map frame: the nodes' poses with the `via` corners of every edge\n"
        "between them, in travel order), length_m (of the poses) and shortest_m (of the shortest route).\n"
        "--all-pairs instead evaluates every (start, goal) pair like `evaluate` (test_success_rate,\n"
        "optimal_path_rate, pairs, ...), which with --oracle checks the map's oracle.\n"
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

std::string posesJson(const std::vector<Point2>& pts)
{
  std::string s = "[";
  for (size_t i = 0; i < pts.size(); ++i)
    s += (i ? ",[" : "[") + jsonNumber(pts[i].x) + "," + jsonNumber(pts[i].y) + "]";
  return s + "]";
}

/// One route; adds its fields to `json` and returns the exit status.
int routeReport(const cli::Args& args, const NavMdp& mdp, const ShortestPaths& dist, const Policy& policy,
                JsonObject& json)
{
  const TopoMap& map = mdp.map();
  const int start = nodeByName(map, args.required("start"), "start");
  const int goal = nodeByName(map, args.required("goal"), "goal");
  if (map.goalIndex(goal) < 0)
    throw cli::UsageError("--goal: node '" + map.stateName(goal) + "' of map " + map.source() +
                          " is not a destination (the network is conditioned on destinations only)");
  if (start == goal)
    throw cli::UsageError("--start and --goal are the same node '" + map.stateName(start) + "'");
  const Rollout r = rollout(mdp, start, goal, policy);
  const std::vector<Point2> poses = routePoses(map, r.path);
  const PairResult judged = judgeRollout(mdp, dist, start, goal, r);
  json.add("success", r.success())
      .add("optimal", judged.optimal)
      .add("steps", r.steps)
      .add("shortest_steps", dist.distance(start, goal))
      .add("end", toString(r.end))
      .add("start", map.stateName(start))
      .add("goal", map.stateName(goal))
      .add("node_path", stateNames(map, r.path))
      .add("shortest_path", stateNames(map, dist.path(start, goal)))
      .raw("poses", posesJson(poses))
      .add("length_m", pathLength(poses))
      .add("shortest_m", dist.length(start, goal));
  std::cerr << "plan_route: " << map.stateName(start) << " -> " << map.stateName(goal) << ":";
  for (const std::string& n : stateNames(map, r.path))
    std::cerr << " " << n;
  std::cerr << (r.success() ? "" : std::string("  (does NOT reach the goal: ") + toString(r.end) + ")") << std::endl;
  return r.success() ? 0 : 1;
}

/// Every pair; adds its fields to `json` and returns the exit status.
int allPairsReport(const NavMdp& mdp, const ShortestPaths& dist, const Policy& policy, const std::string& who,
                   JsonObject& json)
{
  const EvaluationResult ev = evaluate(mdp, dist, policy);
  json.add("test_success_rate", ev.testSuccessRate())
      .add("optimal_path_rate", ev.optimalPathRate())
      .add("pairs", ev.pairs)
      .add("successes", ev.successes)
      .add("optimal", ev.optimal)
      .raw("failures", cli::failuresJson(mdp.map(), ev));
  std::cerr << "plan_route: " << mdp.map().name() << " (" << who << "): " << ev.successes << "/" << ev.pairs
            << " pairs reach their goal, " << ev.optimal << " optimally" << std::endl;
  return ev.successes == ev.pairs ? 0 : 1;
}
}  // namespace

int main(int argc, char** argv)
{
  return cli::runTool("plan_route", [&]() -> int {
    const cli::Args args(argc, argv, { "map", "model", "start", "goal" }, { "oracle", "all-pairs" });
    if (args.helpRequested())
    {
      usage(std::cout);
      return 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::string map_path = resolveMapArgument(args.required("map"));
    const bool oracle = args.flag("oracle"), all_pairs = args.flag("all-pairs");
    if (oracle == args.has("model"))
      throw cli::UsageError(oracle ? "--oracle and --model exclude each other" : "give --model MODEL or --oracle");
    if (all_pairs && (args.has("start") || args.has("goal")))
      throw cli::UsageError("--all-pairs takes no --start or --goal");
    const auto map = std::make_shared<const TopoMap>(TopoMap::load(map_path));
    const NavMdp mdp(*map);
    const ShortestPaths dist(*map);
    std::shared_ptr<const RoutePlanner> planner;
    if (!oracle)
      planner = RoutePlanner::load(map, args.required("model"));
    const Policy policy = oracle ? oraclePolicy(dist) : planner->policy();

    JsonObject json;
    const int status = all_pairs ? allPairsReport(mdp, dist, policy, oracle ? "oracle" : args.str("model"), json)
                                 : routeReport(args, mdp, dist, policy, json);
    json.add("map", map->name())
        .add("map_file", args.str("map"))
        .add("frame_id", map->frameId())
        .add("policy", oracle ? "oracle" : "model")
        .add("model", args.str("model"))
        .add("profile", oracle ? std::string("oracle") : planner->info().profile)
        .add("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::cout << json.str() << std::endl;
    return status;
  });
}
