// lifelong_nav._core: the Python binding of the ROS-free core (docs/layout.md). Python keeps rendering, plots, report
// aggregation and the map writers; every rule, loader and metric it needs comes from here, so that the C++ tools and
// the Python modules cannot disagree. The binding is thin: state indices as in C++, actions and kinds as their names
// (docs/mdp.md, docs/map_format.md); src/lifelong_nav/topomap.py builds the name-based view on top.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/map_edit.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/planner.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/respawn_backoff.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/sim/world_file.h"
#include "lifelong_nav/topo_map.h"
#include "lifelong_nav/training.h"
#include "lifelong_nav/transfer.h"
#include "lifelong_nav/transfer_trainer.h"

namespace py = pybind11;
using namespace lifelong_nav;

namespace
{
using Xy = std::pair<double, double>;

std::vector<Xy> toPairs(const std::vector<Point2>& points)
{
  std::vector<Xy> out;
  out.reserve(points.size());
  for (const Point2& p : points)
    out.emplace_back(p.x, p.y);
  return out;
}

std::vector<Point2> toPoints(const std::vector<Xy>& pairs)
{
  std::vector<Point2> out;
  out.reserve(pairs.size());
  for (const Xy& p : pairs)
    out.push_back({p.first, p.second});
  return out;
}

// Map and world files are bytes; yaml-cpp hands their strings over undecoded, so a name need not be UTF-8. Text that
// comes from a file reaches Python decoded with surrogateescape and goes back to C++ re-encoded the same way, and
// paths use the file system's encoding (os.fsencode), so every file the C++ tools accept the binding accepts too.
py::str text(const std::string& bytes)
{
  return py::reinterpret_steal<py::str>(
      PyUnicode_DecodeUTF8(bytes.data(), static_cast<Py_ssize_t>(bytes.size()), "surrogateescape"));
}

py::list texts(const std::vector<std::string>& items)
{
  py::list out;
  for (const std::string& item : items)
    out.append(text(item));
  return out;
}

std::string bytesOf(const py::str& value)
{
  py::object encoded =
      py::reinterpret_steal<py::object>(PyUnicode_AsEncodedString(value.ptr(), "utf-8", "surrogateescape"));
  if (!encoded)
    throw py::error_already_set();
  return encoded.cast<std::string>();
}

/// A path given as str, bytes or os.PathLike, as the bytes the file system sees.
std::string pathOf(const py::object& path)
{
  const std::string bytes = py::module_::import("os").attr("fsencode")(path).cast<std::string>();
  if (bytes.find('\0') != std::string::npos)
    throw ArgumentError("a path must not contain a NUL byte: " + bytes.substr(0, bytes.find('\0')) + "\\0...");
  return bytes;
}

Branch branchFromString(const std::string& name)
{
  if (name == "left")
    return Branch::Left;
  if (name == "right")
    return Branch::Right;
  if (name == "forward")
    return Branch::Forward;
  throw ArgumentError("bad branch '" + name + "' (left, right or forward)");
}

/// A greedy policy as Python sees it: the C++ std::function, or a Python callable (state, goal) -> action name.
struct PyPolicy
{
  Policy fn;
};

PyPolicy policyFromCallable(py::function callable)
{
  return {[callable](int state, int goal) {
    py::gil_scoped_acquire gil;
    return actionFromString(py::cast<std::string>(callable(state, goal)));
  }};
}

/// -1 ("never reached", transfer_trainer.h) as None.
template <typename T>
std::optional<T> reached(T value)
{
  return value < 0 ? std::nullopt : std::optional<T>(value);
}

void setError(const py::handle& type, const std::exception& e)
{
  const std::string what = e.what();
  py::object message = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeUTF8(what.data(), static_cast<Py_ssize_t>(what.size()), "backslashreplace"));
  PyErr_SetObject(type.ptr(), message.ptr());
}

py::dict nodeChildren(const TopoNode& node)
{
  py::dict out;
  for (Branch b : {Branch::Left, Branch::Right, Branch::Forward})
    if (node.children[static_cast<size_t>(b)] >= 0)
      out[toString(b)] = node.children[static_cast<size_t>(b)];
  return out;
}

void bindErrors(py::module_& m)
{
  // One Python class per C++ class; LifelongNavError derives from ValueError so that callers that only know "a bad
  // value" still catch every core error. The message is the C++ what() (it names the file, node, key or value),
  // decoded with backslashreplace: a file's bytes that are not UTF-8 are shown, never lost.
  static py::exception<LifelongNavError> base(m, "LifelongNavError", PyExc_ValueError);
  static py::exception<MapError> map_error(m, "MapError", base.ptr());
  static py::exception<WorldError> world_error(m, "WorldError", base.ptr());
  static py::exception<ModelError> model_error(m, "ModelError", base.ptr());
  static py::exception<ArgumentError> argument_error(m, "ArgumentError", base.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try
    {
      if (p)
        std::rethrow_exception(p);
    }
    catch (const MapError& e)
    {
      setError(map_error, e);
    }
    catch (const WorldError& e)
    {
      setError(world_error, e);
    }
    catch (const ModelError& e)
    {
      setError(model_error, e);
    }
    catch (const ArgumentError& e)
    {
      setError(argument_error, e);
    }
    catch (const LifelongNavError& e)
    {
      setError(base, e);
    }
  });
}

void bindMaps(py::module_& m)
{
  py::class_<TopoNode>(m, "TopoNode", "One node of a loaded map (topo_map.h); parent and children are state indices.")
      .def_property_readonly("name", [](const TopoNode& n) { return text(n.name); })
      .def_property_readonly("kind", [](const TopoNode& n) { return std::string(toString(n.kind)); })
      .def_readonly("x", &TopoNode::x)
      .def_readonly("y", &TopoNode::y)
      .def_readonly("parent", &TopoNode::parent, "state index of the parent, -1 for Home")
      .def_property_readonly(
          "branch",
          [](const TopoNode& n) -> std::optional<std::string> {
            if (n.parent < 0)
              return std::nullopt;
            return std::string(toString(n.branch));
          },
          "branch under the parent, None for Home")
      .def_property_readonly("children", &nodeChildren, "branch name -> child state index")
      .def_property_readonly("via", [](const TopoNode& n) { return toPairs(n.via); })
      .def_readonly("depth", &TopoNode::depth);

  py::class_<TopoEdge>(m, "TopoEdge", "An undirected edge of a map (topo_map.h): ends a, b as state indices.")
      .def_readonly("a", &TopoEdge::a)
      .def_readonly("b", &TopoEdge::b)
      .def_property_readonly("via", [](const TopoEdge& e) { return toPairs(e.via); }, "corners from a to b")
      .def_readonly("length", &TopoEdge::length, "m, through the corners");

  py::class_<TopoMap, std::shared_ptr<TopoMap>>(m, "TopoMap", "A validated topological map (docs/map_format.md).")
      .def_static(
          "load", [](const py::object& path) { return std::make_shared<TopoMap>(TopoMap::load(pathOf(path))); },
          py::arg("path"), "Load and validate a map file; MapError names the file and the node or key at fault.")
      .def_static(
          "from_yaml",
          [](const py::str& yaml, const py::str& source) {
            return std::make_shared<TopoMap>(TopoMap::fromYaml(bytesOf(yaml), bytesOf(source)));
          },
          py::arg("text"), py::arg("source") = "<yaml>", "Parse and validate map YAML text.")
      .def_property_readonly("name", [](const TopoMap& map) { return text(map.name()); })
      .def_property_readonly("frame_id", [](const TopoMap& map) { return text(map.frameId()); })
      .def_property_readonly(
          "world_path", [](const TopoMap& map) { return text(map.worldPath()); }, "the world file's path, '' when none")
      .def_property_readonly("source", [](const TopoMap& map) { return text(map.source()); })
      .def_property_readonly("num_nodes", &TopoMap::numNodes)
      .def_property_readonly("num_states", &TopoMap::numStates)
      .def_property_readonly("num_goals", &TopoMap::numGoals)
      .def_property_readonly("num_waypoints", &TopoMap::numWaypoints)
      .def_property_readonly("depth", &TopoMap::depth)
      .def_property_readonly("unknown_state", &TopoMap::unknownState)
      .def_property_readonly("home", &TopoMap::home)
      .def_property_readonly("goals", &TopoMap::goals, "destination states in file order")
      .def_property_readonly("nodes", &TopoMap::nodes, "every node in state order (U excluded)")
      .def("node", &TopoMap::node, py::arg("state"))
      .def("goal_index", &TopoMap::goalIndex, py::arg("state"))
      .def(
          "find", [](const TopoMap& map, const py::str& name) { return map.find(bytesOf(name)); }, py::arg("name"),
          "state index of a name, -1 when there is none")
      .def(
          "state_name", [](const TopoMap& map, int s) { return text(map.stateName(s)); }, py::arg("state"))
      .def(
          "child", [](const TopoMap& map, int s, const std::string& b) { return map.child(s, branchFromString(b)); },
          py::arg("state"), py::arg("branch"))
      .def("parent", &TopoMap::parent, py::arg("state"))
      .def_property_readonly("is_graph", &TopoMap::isGraph, "a graph map (it has links; docs/map_format.md)")
      .def_property_readonly("num_actions", &TopoMap::numActions, "4 on a tree map, the largest degree on a graph map")
      .def_property_readonly("num_cycles", &TopoMap::numCycles, "independent cycles, edges - nodes + 1")
      .def_property_readonly("edges", &TopoMap::edges, "every edge (tree edges in node order, then links)")
      .def("slots", &TopoMap::slots, py::arg("state"), "edge ids at a state in action order (-1: no edge)")
      .def("edge_between", &TopoMap::edgeBetween, py::arg("state"), py::arg("other"), "the edge id, -1 if none")
      .def("fingerprint", &TopoMap::fingerprint)
      .def("__repr__", [](const TopoMap& map) {
        return text("<TopoMap '" + map.name() + "' from " + map.source() + ": " + std::to_string(map.numStates()) +
                    " states>");
      });
}

void bindWorlds(py::module_& m)
{
  using sim::BoxSpec;
  using sim::WorldSpec;
  py::class_<BoxSpec>(m, "BoxSpec", "A wall or an obstacle of a world file (sim/world_file.h).")
      .def_property_readonly("name", [](const BoxSpec& b) { return text(b.name); })
      .def_readonly("x", &BoxSpec::x)
      .def_readonly("y", &BoxSpec::y)
      .def_readonly("size_x", &BoxSpec::size_x)
      .def_readonly("size_y", &BoxSpec::size_y)
      .def_readonly("yaw", &BoxSpec::yaw);
  py::class_<WorldSpec>(m, "WorldSpec", "A validated simulator world file (docs/world_format.md).")
      .def_property_readonly("frame_id", [](const WorldSpec& w) { return text(w.frame_id); })
      .def_property_readonly("robot",
                             [](const WorldSpec& w) { return std::make_tuple(w.robot.x, w.robot.y, w.robot.yaw); })
      .def_readonly("walls", &WorldSpec::walls)
      .def_readonly("obstacles", &WorldSpec::obstacles)
      .def_property_readonly("source", [](const WorldSpec& w) { return text(w.source); });
  m.def(
      "load_world_file", [](const py::object& path) { return sim::loadWorldFile(pathOf(path)); }, py::arg("path"),
      "Load and validate a world file, as tb3_sim_node does; WorldError names the file and the key.");
  m.def(
      "parse_world_yaml",
      [](const py::str& yaml, const py::str& source) { return sim::parseWorldYaml(bytesOf(yaml), bytesOf(source)); },
      py::arg("text"), py::arg("source") = "<world>");
}

void bindEvaluation(py::module_& m)
{
  py::class_<PyPolicy>(m, "Policy", "A greedy policy: (state, goal state) -> action name.")
      .def(py::init(&policyFromCallable), py::arg("callable"),
           "Wrap a Python callable (state, goal_state) -> 'left' | 'right' | 'forward' | 'backward'.")
      .def("__call__", [](const PyPolicy& p, int state, int goal) { return std::string(toString(p.fn(state, goal))); });

  py::class_<NavMdp>(m, "NavMdp", "The navigation MDP of docs/mdp.md over a map (which it keeps alive).")
      .def(py::init([](const TopoMap& map, double gamma) { return new NavMdp(map, Rewards(), gamma); }), py::arg("map"),
           py::arg("gamma") = kPaperGamma, py::keep_alive<1, 2>())
      .def_property_readonly("num_states", &NavMdp::numStates)
      .def_property_readonly("num_actions", &NavMdp::numActions)
      .def_property_readonly("metric", &NavMdp::metric, "steps cost their edge's length (a graph map)")
      .def_property_readonly("num_goals", &NavMdp::numGoals)
      .def_property_readonly("input_size", &NavMdp::inputSize)
      .def_property_readonly("max_steps", &NavMdp::maxSteps)
      .def_property_readonly("start_states", &NavMdp::startStates)
      .def(
          "transition",
          [](const NavMdp& mdp, int s, const std::string& a) { return mdp.transition(s, actionFromString(a)); },
          py::arg("state"), py::arg("action"));

  py::class_<ShortestPaths>(m, "ShortestPaths",
                            "All-pairs shortest routes (U excluded): BFS on a tree map, Dijkstra over lengths on a graph.")
      .def(py::init<const TopoMap&>(), py::arg("map"), py::keep_alive<1, 2>())
      .def("distance", &ShortestPaths::distance, py::arg("from_state"), py::arg("to_state"), "edges of the route")
      .def("length", &ShortestPaths::length, py::arg("from_state"), py::arg("to_state"), "m")
      .def(
          "first_action",
          [](const ShortestPaths& d, int from, int to) { return std::string(toString(d.firstAction(from, to))); },
          py::arg("from_state"), py::arg("to_state"))
      .def("path", &ShortestPaths::path, py::arg("from_state"), py::arg("to_state"));

  m.def(
      "oracle_policy", [](const ShortestPaths& d) { return PyPolicy{oraclePolicy(d)}; }, py::arg("distances"),
      py::keep_alive<0, 1>(), "The oracle: always the first action of the shortest route.");

  py::class_<Rollout>(m, "Rollout", "One greedy rollout (docs/mdp.md).")
      .def_readonly("path", &Rollout::path)
      .def_readonly("steps", &Rollout::steps)
      .def_property_readonly("end", [](const Rollout& r) { return std::string(toString(r.end)); })
      .def_property_readonly("success", &Rollout::success);
  py::class_<PairResult>(m, "PairResult")
      .def_readonly("start", &PairResult::start)
      .def_readonly("goal", &PairResult::goal)
      .def_readonly("success", &PairResult::success)
      .def_readonly("optimal", &PairResult::optimal)
      .def_readonly("steps", &PairResult::steps)
      .def_property_readonly("end", [](const PairResult& r) { return std::string(toString(r.end)); })
      .def_readonly("shortest_steps", &PairResult::shortest_steps)
      .def_readonly("length", &PairResult::length, "m, of the route taken (graph maps)")
      .def_readonly("shortest_length", &PairResult::shortest_length, "m, of the shortest route (graph maps)")
      .def_readonly("path", &PairResult::path);
  py::class_<EvaluationResult>(m, "EvaluationResult", "Every (start, goal) test pair of docs/mdp.md.")
      .def_readonly("pairs", &EvaluationResult::pairs)
      .def_readonly("successes", &EvaluationResult::successes)
      .def_readonly("optimal", &EvaluationResult::optimal)
      .def_readonly("results", &EvaluationResult::results)
      .def_property_readonly("test_success_rate", &EvaluationResult::testSuccessRate)
      .def_property_readonly("optimal_path_rate", &EvaluationResult::optimalPathRate);

  m.def(
      "rollout",
      [](const NavMdp& mdp, int start, int goal, const PyPolicy& policy) {
        return rollout(mdp, start, goal, policy.fn);
      },
      py::arg("mdp"), py::arg("start"), py::arg("goal_state"), py::arg("policy"));
  m.def(
      "evaluate",
      [](const NavMdp& mdp, const ShortestPaths& distances, const PyPolicy& policy) {
        return evaluate(mdp, distances, policy.fn);
      },
      py::arg("mdp"), py::arg("distances"), py::arg("policy"));
}

void bindRoutes(py::module_& m)
{
  m.def(
      "route_poses", [](const TopoMap& map, const std::vector<int>& path) { return toPairs(routePoses(map, path)); },
      py::arg("map"), py::arg("path"), "Metric (x, y) points of a node path through the edges' via corners.");
  m.def(
      "path_length", [](const std::vector<Xy>& points) { return pathLength(toPoints(points)); }, py::arg("points"));
  m.def("route_length", &routeLength, py::arg("map"), py::arg("path"), "m, of a node path along its edges");
  m.def(
      "state_names", [](const TopoMap& map, const std::vector<int>& path) { return texts(stateNames(map, path)); },
      py::arg("map"), py::arg("path"));
  m.def("path_to_home", &pathToHome, py::arg("map"), py::arg("state"));
  m.def("edge_named", &edgeNamed, py::arg("map"), py::arg("a"), py::arg("b"),
        "edge id of the edge between two named nodes (map_edit.h); ArgumentError when there is none");
  m.def("cut_off_without", &cutOffWithout, py::arg("map"), py::arg("cut"),
        "states left without a way to Home when the edges `cut` (ids) are taken out (map_edit.h)");
  m.def("map_yaml_without", &mapYamlWithout, py::arg("map"), py::arg("cut"), py::arg("comment") = "",
        "YAML text of the map without the edges `cut`, as a graph map with the nodes in the same order (map_edit.h)");
  m.def("resolve_map_argument", &resolveMapArgument, py::arg("argument"),
        "A map argument as the tools take it: a path, or a bare name of a map in the package's maps/.");
}

void bindModels(py::module_& m)
{
  m.attr("TOOL_PROFILE") = kToolProfile;      // what train and transfer use without --profile
  m.attr("SERVED_PROFILE") = kServedProfile;  // what the planner node and the transfer manager use without ~profile
  py::class_<ModelInfo>(m, "ModelInfo", "The header of a model file (model_file.h).")
      .def_property_readonly("map_name", [](const ModelInfo& i) { return text(i.map_name); })
      .def_readonly("fingerprint", &ModelInfo::fingerprint)
      .def_readonly("num_states", &ModelInfo::num_states)
      .def_readonly("num_goals", &ModelInfo::num_goals)
      .def_property_readonly(
          "shape", [](const ModelInfo& i) { return std::make_tuple(i.shape.inputs, i.shape.hidden, i.shape.outputs); })
      .def_readonly("fixed_goal", &ModelInfo::fixed_goal)
      .def_readonly("profile", &ModelInfo::profile)
      .def_readonly("config", &ModelInfo::config)
      .def_readonly("seed", &ModelInfo::seed)
      .def_readonly("episodes", &ModelInfo::episodes)
      .def_readonly("env_steps", &ModelInfo::env_steps)
      .def_readonly("updates", &ModelInfo::updates)
      .def_property_readonly("test_success_rate", [](const ModelInfo& i) { return reached(i.test_success_rate); });
  m.def(
      "load_model_info", [](const py::object& path) { return loadModel(pathOf(path)).info; }, py::arg("path"),
      "Read and verify a model file; ModelError names the path and what is wrong.");

  py::class_<RoutePlanner, std::shared_ptr<RoutePlanner>>(m, "RoutePlanner", "A trained model on its map.")
      .def_static(
          "load",
          [](std::shared_ptr<TopoMap> map, const py::object& model_path) {
            return std::const_pointer_cast<RoutePlanner>(RoutePlanner::load(std::move(map), pathOf(model_path)));
          },
          py::arg("map"), py::arg("model_path"),
          "ModelError when the model is not a goal-conditioned model of this map.")
      .def_property_readonly("map", [](const RoutePlanner& p) { return std::const_pointer_cast<TopoMap>(p.mapPtr()); })
      .def_property_readonly("info", &RoutePlanner::info)
      .def_property_readonly("model_path", [](const RoutePlanner& p) { return text(p.modelPath()); })
      .def_property_readonly("mdp", &RoutePlanner::mdp, py::return_value_policy::reference_internal)
      .def_property_readonly("distances", &RoutePlanner::distances, py::return_value_policy::reference_internal)
      .def(
          "greedy", [](const RoutePlanner& p, int s, int g) { return std::string(toString(p.greedy(s, g))); },
          py::arg("state"), py::arg("goal_state"))
      .def(
          "policy", [](const RoutePlanner& p) { return PyPolicy{p.policy()}; }, py::keep_alive<0, 1>())
      .def("route", &RoutePlanner::route, py::arg("start"), py::arg("goal_state"))
      .def("evaluate", &RoutePlanner::evaluate);
}

void bindStateMatching(py::module_& m)
{
  const MatchOptions match_defaults;
  py::class_<MatchOptions>(m, "MatchOptions")
      .def(py::init<>())
      .def_readwrite("by_position", &MatchOptions::by_position)
      .def_readwrite("position_tolerance", &MatchOptions::position_tolerance);
  py::class_<StateMatching>(m, "StateMatching", "Target states matched to source states (docs/transfer.md).")
      .def(py::init([](const TopoMap& source, const TopoMap& target, bool by_position, double tolerance) {
             MatchOptions options;
             options.by_position = by_position;
             options.position_tolerance = tolerance;
             return StateMatching(source, target, options);
           }),
           py::arg("source"), py::arg("target"), py::arg("by_position") = match_defaults.by_position,
           py::arg("position_tolerance") = match_defaults.position_tolerance)
      .def("source_state", &StateMatching::sourceState, py::arg("target_state"))
      .def("source_goal_state", &StateMatching::sourceGoalState, py::arg("target_goal_state"))
      .def_property_readonly("matched", &StateMatching::matched)
      .def_property_readonly("matched_nodes", &StateMatching::matchedNodes)
      .def_property_readonly("matched_by_position", &StateMatching::matchedByPosition)
      .def_property_readonly("target_states", &StateMatching::targetStates)
      .def_property_readonly("beta0", &StateMatching::beta0, "eq. 7: |S_target ∩ S_source| / |S_target|");
  m.def("require_shared_states", &requireSharedStates, py::arg("matching"), py::arg("source"), py::arg("target"));
  m.def(
      "source_success_on_target",
      [](const TopoMap& target, const StateMatching& matching, const PyPolicy& source_policy) {
        return sourceSuccessOnTarget(target, matching, source_policy.fn);
      },
      py::arg("target"), py::arg("matching"), py::arg("source_policy"));
}

void bindTransferMetrics(py::module_& m)
{
  // Taylor & Stone metrics with the defaults of a transfer run (TransferConfig), None for "never reached".
  const TransferConfig defaults;
  m.attr("DEFAULT_THRESHOLD") = defaults.threshold;
  m.attr("DEFAULT_WINDOW") = defaults.window;
  m.attr("DEFAULT_POSITION_TOLERANCE") = MatchOptions().position_tolerance;
  m.def(
      "jumpstart", [](const std::vector<int>& success, int window) { return reached(jumpstart(success, window)); },
      py::arg("success"), py::arg("window") = defaults.window);
  m.def(
      "time_to_threshold",
      [](const std::vector<int>& success, double threshold, int window) {
        return reached(timeToThreshold(success, threshold, window));
      },
      py::arg("success"), py::arg("threshold") = defaults.threshold, py::arg("window") = defaults.window);
  m.def(
      "time_to_converge",
      [](const std::vector<int>& episodes, const std::vector<double>& test_success) {
        if (episodes.size() != test_success.size())
          throw ArgumentError("time_to_converge: " + std::to_string(episodes.size()) + " episodes but " +
                              std::to_string(test_success.size()) + " test success rates");
        std::vector<EvalRecord> evals(episodes.size());
        for (size_t i = 0; i < evals.size(); ++i)
        {
          evals[i].episode = episodes[i];
          evals[i].test_success_rate = test_success[i];
        }
        return reached(timeToConverge(evals));
      },
      py::arg("episodes"), py::arg("test_success"));

  py::class_<MovingSuccess>(m, "MovingSuccess", "Success rate over the last `window` episodes.")
      .def(py::init<int>(), py::arg("window") = defaults.window)
      .def("add", &MovingSuccess::add, py::arg("success"))
      .def_property_readonly("rate", &MovingSuccess::rate)
      .def_property_readonly("window", &MovingSuccess::window);
  m.def(
      "moving_success",
      [](const std::vector<int>& success, int window) {
        MovingSuccess moving(window);
        std::vector<double> out;
        out.reserve(success.size());
        for (int s : success)
        {
          moving.add(s != 0);
          out.push_back(moving.rate());
        }
        return out;
      },
      py::arg("success"), py::arg("window") = defaults.window,
      "MovingSuccess after every episode: entry k averages episodes max(0, k - window + 1) .. k.");
}

// The respawn backoff of the nodes (respawn_backoff.h), for the rospy transfer_manager.
void bindRespawnBackoff(py::module_& m)
{
  m.def("record_start_failure", &recordStartFailure, py::arg("state_file"), py::arg("now_s"),
        "Count one more failure to start in a row; the delay, s, to wait before exiting.");
  m.def("clear_start_failures", &clearStartFailures, py::arg("state_file"));
  m.def("backoff_state_file", &backoffStateFile, py::arg("node_name"));
}
}  // namespace

PYBIND11_MODULE(_core, m)
{
  m.doc() = "The ROS-free lifelong_nav core: maps, worlds, rollouts and evaluation, routes, models, transfer metrics.";
  bindErrors(m);
  bindMaps(m);
  bindWorlds(m);
  bindEvaluation(m);
  bindRoutes(m);
  bindModels(m);
  bindStateMatching(m);
  bindTransferMetrics(m);
  bindRespawnBackoff(m);
}
