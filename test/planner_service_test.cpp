// What the planner node does, without ROS: routes by node name, refusals that name the culprit, the robot's node,
// train and transfer jobs with their swap rule, map names that cannot leave the maps folder, the served record.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/goal_routes.h"
#include "lifelong_nav/planner_service.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/training.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

std::shared_ptr<const RoutePlanner> trainedPlanner(const std::string& name, const std::string& dir)
{
  const auto map = std::make_shared<const TopoMap>(TopoMap::load(kMaps + name + ".yaml"));
  TrainedModel t = trainModel(*map, resolveConfig("fast", *map), 0);
  EXPECT_EQ(t.evaluation.optimal, t.evaluation.pairs) << "the fast profile solves " << name;
  const std::string path = dir + "/" + name + ".model";
  saveModel(path, t.model.info, t.model.network);
  return RoutePlanner::load(map, path);
}

std::string tempDir(const std::string& name)
{
  const std::string d = testing::TempDir() + "/planner_service_" + name;
  std::system(("rm -rf " + d + " && mkdir -p " + d).c_str());
  return d;
}

class PlannerServiceTest : public testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    dir_ = tempDir("models");
    house_ = trainedPlanner("house", dir_);
  }
  static std::string dir_;
  static std::shared_ptr<const RoutePlanner> house_;
};
std::string PlannerServiceTest::dir_;
std::shared_ptr<const RoutePlanner> PlannerServiceTest::house_;

RouteRequest request(const std::string& goal, const std::string& start = "", int robot = -1)
{
  RouteRequest r;
  r.goal = goal;
  r.start = start;
  r.robot_state = robot;
  return r;
}
}  // namespace

TEST_F(PlannerServiceTest, RoutesFollowTheModelAndCarryTheirPoses)
{
  const TopoMap& map = house_->map();
  const PlannedRoute r = planRoute(*house_, request("D5", "", map.home()));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.node_path, house_->distances().path(map.home(), map.find("D5")));
  EXPECT_EQ(r.poses.size(), routePoses(map, r.node_path).size());
  ASSERT_EQ(r.pose_leg.size(), r.poses.size());
  EXPECT_EQ(r.pose_leg.front(), 0u);
  EXPECT_EQ(r.pose_leg.back(), r.node_path.size() - 1);
  for (size_t i = 1; i < r.pose_leg.size(); ++i)
    EXPECT_LE(r.pose_leg[i - 1], r.pose_leg[i]);
  // A named start wins over the robot's node.
  const PlannedRoute from_d4 = planRoute(*house_, request("D5", "D4", map.home()));
  ASSERT_TRUE(from_d4.success) << from_d4.message;
  EXPECT_EQ(from_d4.node_path.front(), map.find("D4"));
}

TEST_F(PlannerServiceTest, BadRequestsNameTheCulprit)
{
  const int home = house_->map().home();
  struct Case
  {
    RouteRequest req;
    std::vector<std::string> words;
  };
  const Case cases[] = {
    { request("Kitchen9", "", home), { "unknown goal", "Kitchen9" } },
    { request("U", "", home), { "'U'", "unknown state" } },
    { request("", "", home), { "empty goal" } },
    { request("D5", "Attic", home), { "unknown start", "Attic" } },
    { request("D5", "", -1), { "robot's node is unknown" } },
  };
  for (const Case& c : cases)
  {
    const PlannedRoute r = planRoute(*house_, c.req);
    EXPECT_FALSE(r.success) << c.req.goal;
    EXPECT_TRUE(r.node_path.empty());
    for (const std::string& w : c.words)
      EXPECT_NE(r.message.find(w), std::string::npos) << "'" << w << "' in: " << r.message;
  }
}

TEST_F(PlannerServiceTest, HomeGoesUpTheParentChainAndTheSameNodeIsAlreadyThere)
{
  const TopoMap& map = house_->map();
  const PlannedRoute r = planRoute(*house_, request("Home", "D5"));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_TRUE(r.by_parent_chain);
  EXPECT_EQ(r.node_path, pathToHome(map, map.find("D5")));
  EXPECT_NE(r.message.find("needs no learning"), std::string::npos) << r.message;
  // A drive from a named start the robot is not at goes there by the shortest route first; a plan does not.
  RouteRequest drive = request("D5", "D4", map.find("D1"));
  drive.from_robot = true;
  const PlannedRoute lead = planRoute(*house_, drive);
  ASSERT_TRUE(lead.success) << lead.message;
  EXPECT_EQ(lead.node_path.front(), map.find("D1"));
  EXPECT_EQ(lead.node_path.back(), map.find("D5"));
  EXPECT_NE(lead.message.find("by the shortest route"), std::string::npos) << lead.message;
  EXPECT_EQ(planRoute(*house_, request("D5", "D4", map.find("D1"))).node_path.front(), map.find("D4"));
  const PlannedRoute here = planRoute(*house_, request("D5", "D5"));
  ASSERT_TRUE(here.success);
  EXPECT_EQ(here.node_path.size(), 1u);
  EXPECT_EQ(here.poses.size(), 1u);
}

TEST_F(PlannerServiceTest, ARobotStoppedMidLegRetracesToTheNodeItLastPassed)
{
  const TopoMap& map = house_->map();
  const PlannedRoute r = planRoute(*house_, request("D5", "Home"));
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.poses.size(), r.pose_leg.size());
  EXPECT_TRUE(retraceToLastNode(r, 0).empty());
  EXPECT_TRUE(retraceToLastNode(r, r.poses.size()).empty());
  for (size_t t = 1; t < r.poses.size(); ++t)
  {
    const std::vector<Point2> back = retraceToLastNode(r, t);
    ASSERT_FALSE(back.empty());
    // It starts at the last pose passed and ends at the node before the leg, through the leg's own poses only.
    EXPECT_EQ(back.front().x, r.poses[t - 1].x);
    EXPECT_EQ(back.front().y, r.poses[t - 1].y);
    const int last = r.node_path[r.pose_leg[t] - 1];
    EXPECT_EQ(back.back().x, map.node(last).x) << "target " << t;
    EXPECT_EQ(back.back().y, map.node(last).y) << "target " << t;
    EXPECT_LE(back.size(), t);
  }
}

TEST_F(PlannerServiceTest, AnUntrainedModelsBadRouteIsNeverDriven)
{
  const auto map = house_->mapPtr();
  // A network that was never trained: its greedy route loops or leaves the map for most pairs.
  DqnConfig c = resolveConfig("fast", *map);
  c.episodes = 1;
  c.stop_when_optimal = false;
  TrainedModel t = trainModel(*map, c, 3);
  const std::string path = dir_ + "/untrained.model";
  saveModel(path, t.model.info, t.model.network);
  const auto bad = RoutePlanner::load(map, path);
  int refused = 0;
  for (int g : map->goals())
  {
    const PlannedRoute r = planRoute(*bad, request(map->stateName(g), "Home"));
    if (!r.success)
    {
      ++refused;
      EXPECT_TRUE(r.message.find("loops") != std::string::npos || r.message.find("into U") != std::string::npos)
          << r.message;
      EXPECT_NE(r.message.find("not driven"), std::string::npos) << r.message;
    }
  }
  EXPECT_GT(refused, 0);
}

TEST_F(PlannerServiceTest, NearestNodeWithinToleranceAndNearestDestination)
{
  const TopoMap& map = house_->map();
  const TopoNode& d5 = map.node(map.find("D5"));
  EXPECT_EQ(nearestNode(map, d5.x + 0.1, d5.y, 0.3), map.find("D5"));
  EXPECT_EQ(nearestNode(map, d5.x + 5.0, d5.y + 50.0, 0.3), -1);
  EXPECT_EQ(nearestDestination(map, d5.x + 0.4, d5.y - 0.2), map.find("D5"));
  EXPECT_GE(map.goalIndex(nearestDestination(map, 1000.0, 1000.0)), 0);
}

TEST_F(PlannerServiceTest, TrainJobFromScratchSwapsWhenItTestsAtLeastAsWell)
{
  TrainJob job;
  job.map_path = kMaps + "house.yaml";
  job.output_dir = tempDir("scratch");
  int calls = 0;
  TrainJobCallbacks cb;
  cb.every = 20;
  cb.progress = [&](const TrainProgress& p) {
    ++calls;
    EXPECT_EQ(p.episode % 20, 0);
    EXPECT_GT(p.episodes, 0);
  };
  const TrainJobResult r = runTrainJob(job, house_, cb);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_GT(calls, 0);
  EXPECT_DOUBLE_EQ(r.test_success_rate, 1.0);
  EXPECT_DOUBLE_EQ(r.served_success_rate, 1.0);
  EXPECT_TRUE(r.swap);  // ties swap
  ASSERT_TRUE(r.planner);
  EXPECT_EQ(loadModel(r.model_path).info.profile, "fast");
  std::ifstream csv(r.episodes_csv);
  EXPECT_TRUE(csv.good());
}

TEST_F(PlannerServiceTest, TransferJobFromTheServedModelOntoAChangedMap)
{
  TrainJob job;
  job.map_path = kMaps + "house_obstacle.yaml";
  job.variant = "beta-decay";
  job.seed = 1;
  job.options = { { "warm-start", "1" } };
  job.output_dir = tempDir("transfer");
  const TrainJobResult r = runTrainJob(job, house_, TrainJobCallbacks());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_NEAR(r.beta0, 15.0 / 19.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.test_success_rate, 1.0);
  // The house model's routes through the blocked V1-V2 edge fail on the changed map.
  EXPECT_LT(r.served_success_rate, 1.0);
  EXPECT_TRUE(r.swap);
  EXPECT_EQ(r.planner->map().name(), "house_obstacle");
}

TEST_F(PlannerServiceTest, CancelledOrBadJobsWriteNothingAndSwapNothing)
{
  TrainJob job;
  job.map_path = kMaps + "house.yaml";
  job.output_dir = tempDir("cancel");
  TrainJobCallbacks cb;
  int episodes = 0;
  cb.should_stop = [&] { return ++episodes >= 5; };
  const TrainJobResult c = runTrainJob(job, house_, cb);
  EXPECT_FALSE(c.success);
  EXPECT_FALSE(c.swap);
  EXPECT_NE(c.message.find("cancelled"), std::string::npos) << c.message;
  struct stat st;
  EXPECT_NE(::stat((job.output_dir + "/model.model").c_str(), &st), 0);

  job.options = { { "turbo", "1" } };
  const TrainJobResult bad = runTrainJob(job, house_, TrainJobCallbacks());
  EXPECT_FALSE(bad.success);
  EXPECT_NE(bad.message.find("turbo"), std::string::npos) << bad.message;
  job.options = {};
  job.variant = "sideways";
  EXPECT_NE(runTrainJob(job, house_, TrainJobCallbacks()).message.find("sideways"), std::string::npos);
  job.variant = "beta-decay";
  EXPECT_NE(runTrainJob(job, nullptr, TrainJobCallbacks()).message.find("served model"), std::string::npos);
}

TEST(ResolveMapName, StaysInTheMapsFolder)
{
  const std::string maps = std::string(LN_SOURCE_DIR) + "/maps";
  EXPECT_NE(resolveMapName("house_obstacle", maps).find("/maps/house_obstacle.yaml"), std::string::npos);
  EXPECT_NE(resolveMapName("lifelong/hospital_1_blocked", maps).find("hospital_1_blocked.yaml"), std::string::npos);
  for (const char* bad : { "../x", "../../etc/passwd", "/etc/passwd", "nonexistent", "", "lifelong/../../x" })
    EXPECT_THROW(resolveMapName(bad, maps), ArgumentError) << bad;
  const std::string extra = tempDir("extra");
  std::ofstream(extra + "/mine.yaml") << "name: mine\n";
  EXPECT_THROW(resolveMapName(extra + "/mine.yaml", maps), ArgumentError);
  EXPECT_EQ(resolveMapName(extra + "/mine.yaml", maps, { extra }).substr(0, 1), "/");
  ::mkdir((extra + "/dir.yaml").c_str(), 0755);
  EXPECT_THROW(resolveMapName(extra + "/dir.yaml", maps, { extra }), ArgumentError);
}

TEST(ServedRecord, RoundTrip)
{
  const std::string path = tempDir("record") + "/served.yaml";
  ServedRecord in{ "run-1", "/a b/map.yaml", "/x/model: 1.model" }, out;
  EXPECT_FALSE(readServedRecord(path, out));
  writeServedRecord(path, in);
  ASSERT_TRUE(readServedRecord(path, out));
  EXPECT_EQ(out.run, in.run);
  EXPECT_EQ(out.map_path, in.map_path);
  EXPECT_EQ(out.model_path, in.model_path);
  std::ofstream(path) << "not: [a record";
  EXPECT_FALSE(readServedRecord(path, out));
}

// ---- bounded work, swap rule, node after a swap, restore rule (docs/ros_api.md) ---------------------------------

namespace
{
/// A chain Home -> W1 -> ... -> W(n-2) -> D of `nodes` nodes, 1 m apart: one test pair, whatever its size.
std::string chainMap(const std::string& dir, int nodes)
{
  const std::string path = dir + "/chain" + std::to_string(nodes) + ".yaml";
  std::ofstream f(path);
  f << "name: chain" << nodes << "\nnodes:\n  - {name: Home, kind: home, x: 0.0, y: 0.0}\n";
  std::string parent = "Home";
  for (int i = 1; i < nodes; ++i)
  {
    const std::string name = i + 1 == nodes ? "D" : "W" + std::to_string(i);
    f << "  - {name: " << name << ", kind: " << (i + 1 == nodes ? "destination" : "waypoint") << ", x: " << i
      << ".0, y: 0.0, parent: " << parent << ", branch: forward}\n";
    parent = name;
  }
  return path;
}
}  // namespace

TEST(SwapFloor, OnTheServedMapTheServedScoreOnAnotherMapAlsoItsOwnCapped)
{
  EXPECT_DOUBLE_EQ(swapFloor(true, 0.4, 1.0), 0.4);
  EXPECT_DOUBLE_EQ(swapFloor(false, 0.0, 1.0), kSwapFloorCap);
  EXPECT_DOUBLE_EQ(swapFloor(false, 0.0, 0.7), 0.7);
  EXPECT_DOUBLE_EQ(swapFloor(false, 1.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(swapFloor(false, 0.995, 0.5), 0.995);
}

TEST_F(PlannerServiceTest, ATrainOntoAnotherMapBelowTheFloorIsNotSwapped)
{
  // The red team's case: one episode on the hospital, from the house model, which scores about 0 there.
  TrainJob job;
  job.map_path = kMaps + "hospital.yaml";
  job.episodes = 1;
  job.output_dir = tempDir("floor");
  const TrainJobResult r = runTrainJob(job, house_, TrainJobCallbacks());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(r.test_success_rate, 0.5);
  EXPECT_GE(r.swap_floor, kSwapFloorCap);
  EXPECT_FALSE(r.swap) << r.message;
  EXPECT_NE(r.message.find("swap floor"), std::string::npos) << r.message;
}

TEST_F(PlannerServiceTest, OversizedMapsMemoryAndEpisodesAreRefusedBeforeAnyWork)
{
  const std::string dir = tempDir("bounded");
  TrainJob job;
  job.output_dir = dir;
  job.episodes = 1;
  job.map_path = chainMap(dir, kMaxTrainNodes + 1);
  int polls = 0;
  TrainJobCallbacks cb;
  cb.should_stop = [&] { return ++polls < 0; };
  TrainJobResult r = runTrainJob(job, house_, cb);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find(std::to_string(kMaxTrainNodes + 1) + " nodes"), std::string::npos) << r.message;
  EXPECT_EQ(polls, 0) << "refused before the first episode";
  // A bushy map within the node limit whose evaluation is not bounded: 300 nodes, 149 destinations.
  {
    const std::string bushy = dir + "/bushy.yaml";
    std::ofstream f(bushy);
    f << "name: bushy\nnodes:\n  - {name: Home, kind: home, x: 0.0, y: 0.0}\n";
    // A spine W1, W3, W5 ... (forward) with a destination D2, D4 ... on the left of each.
    for (int i = 1; i < 300; ++i)
    {
      const bool spine = i % 2 == 1;
      const std::string parent = i == 1 ? "Home" : "W" + std::to_string(spine ? i - 2 : i - 1);
      f << "  - {name: " << (spine ? "W" : "D") << i << ", kind: " << (spine ? "waypoint" : "destination")
        << ", x: " << i << ".0, y: 0.0, parent: " << parent << ", branch: " << (spine ? "forward" : "left") << "}\n";
    }
    f.close();
    ASSERT_GT(evaluationSteps(TopoMap::load(bushy)), kMaxTrainEvalSteps);
    job.map_path = bushy;
    r = runTrainJob(job, house_, cb);
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.message.find("rollout steps in the worst case"), std::string::npos) << r.message;
    EXPECT_EQ(polls, 0);
  }
  for (const char* shipped : { "hospital_wing", "maze", "lifelong/hospital_2_wing" })
    EXPECT_LE(evaluationSteps(TopoMap::load(kMaps + shipped + ".yaml")), kMaxTrainEvalSteps) << shipped;
  job.map_path = chainMap(dir, 30);
  job.output_dir = tempDir("bounded_fits");
  EXPECT_TRUE(runTrainJob(job, house_, cb).success);

  job.output_dir = dir;
  job.map_path = kMaps + "house.yaml";
  job.options = { { "replay", "1000000000" } };
  r = runTrainJob(job, house_, TrainJobCallbacks());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("would need at least"), std::string::npos) << r.message;
  job.options = {};
  job.memory_limit_bytes = 1e5;
  r = runTrainJob(job, house_, TrainJobCallbacks());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("~train_memory_limit_mb"), std::string::npos) << r.message;

  job.memory_limit_bytes = kDefaultTrainMemoryBytes;
  job.episodes = int64_t(1) << 31;
  r = runTrainJob(job, house_, TrainJobCallbacks());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("2147483648"), std::string::npos) << r.message;
  struct stat st;
  EXPECT_NE(::stat((dir + "/model.model").c_str(), &st), 0);
}

TEST_F(PlannerServiceTest, TheRobotsNodeIsResolvedAgainOnTheNewMap)
{
  const TopoMap& house = house_->map();
  const TopoMap hospital = TopoMap::load(kMaps + "hospital.yaml");
  const TopoMap changed = TopoMap::load(kMaps + "house_obstacle.yaml");
  const TopoNode& d5 = house.node(house.find("D5"));
  const Point2 at_d5{ d5.x, d5.y };
  // By pose: the node of the new map there.
  EXPECT_EQ(nodeAfterSwap(house, changed, "D1", &at_d5, 0.3), "D5");
  // Without a pose: the same name only where the new map has it at the same place.
  EXPECT_EQ(nodeAfterSwap(house, changed, "D5", nullptr, 0.3), "D5");
  const std::string far = nodeAfterSwap(house, hospital, "D5", nullptr, 0.3);
  const int h = hospital.find("D5");
  if (h < 0 || h >= hospital.numNodes() || std::hypot(hospital.node(h).x - d5.x, hospital.node(h).y - d5.y) > 0.3)
  {
    EXPECT_EQ(far, "");
  }
  EXPECT_EQ(nodeAfterSwap(house, hospital, "NoSuchNode", nullptr, 0.3), "");
  const Point2 nowhere{ 1e5, 1e5 };
  EXPECT_EQ(nodeAfterSwap(house, hospital, "NoSuchNode", &nowhere, 0.3), "");
}

TEST(ServedRecord, RestoredOnlyForTheSameRunMapAndModel)
{
  const std::string path = tempDir("record_launch") + "/served.yaml";
  const ServedRecord in{ "run-1", "/s/maps/x.yaml", "/s/train_1/model.model", "/pkg/maps/house.yaml", "" };
  writeServedRecord(path, in);
  ServedRecord out;
  ASSERT_TRUE(readServedRecord(path, out));
  EXPECT_EQ(out.launch_map, in.launch_map);
  EXPECT_EQ(out.launch_model, in.launch_model);
  EXPECT_TRUE(recordRestores(out, "run-1", "/pkg/maps/house.yaml", ""));
  EXPECT_FALSE(recordRestores(out, "run-1", "/pkg/maps/hospital.yaml", ""));  // roslaunch map:=hospital, same core
  EXPECT_FALSE(recordRestores(out, "run-1", "/pkg/maps/house.yaml", "/m/house.model"));
  EXPECT_FALSE(recordRestores(out, "run-2", "/pkg/maps/house.yaml", ""));
  EXPECT_FALSE(recordRestores(out, "", "/pkg/maps/house.yaml", ""));
  std::ofstream(path) << "run: run-1\nmap: /a.yaml\nmodel: /b.model\n";  // a record without its launch
  EXPECT_FALSE(readServedRecord(path, out));
}

// ---- goals beyond a destination (goal_routes.h) ----------------------------------------------------------------

TEST_F(PlannerServiceTest, AWaypointGoalIsTheModelsRouteToADestinationCutThere)
{
  const TopoMap& map = house_->map();
  // Home -> V3: the model's routes to D4 and D5 both pass V3; the part up to it is the tree path.
  const PlannedRoute r = planRoute(*house_, request("V3", "", map.home()));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.node_path, house_->distances().path(map.home(), map.find("V3")));
  EXPECT_NE(r.message.find("the model's route"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("cut at V3"), std::string::npos) << r.message;
  EXPECT_EQ(r.poses.size(), r.pose_leg.size());
  const WaypointRoute w = waypointRoute(*house_, map.find("D5"), map.find("V1"));
  EXPECT_TRUE(w.by_model) << w.message;
  EXPECT_EQ(w.node_path, house_->distances().path(map.find("D5"), map.find("V1")));
  // An untrained model's routes loop: no route of it passes the waypoint, so the shortest route is driven.
  DqnConfig c = resolveConfig("fast", map);
  c.episodes = 1;
  c.stop_when_optimal = false;
  TrainedModel t = trainModel(map, c, 3);
  const std::string path = dir_ + "/untrained_waypoint.model";
  saveModel(path, t.model.info, t.model.network);
  const auto bad = RoutePlanner::load(house_->mapPtr(), path);
  const int v5 = map.find("V5");
  const WaypointRoute fallback = waypointRoute(*bad, map.find("D1"), v5);
  EXPECT_EQ(fallback.node_path.front(), map.find("D1"));
  EXPECT_EQ(fallback.node_path.back(), v5);
  for (int d : map.goals())
  {
    const Rollout ro = bad->route(map.find("D1"), d);
    const bool passes = ro.success() && std::find(ro.path.begin(), ro.path.end(), v5) != ro.path.end();
    if (passes)
    {
      EXPECT_TRUE(fallback.by_model);
    }
  }
  if (!fallback.by_model)
  {
    EXPECT_EQ(fallback.node_path, bad->distances().path(map.find("D1"), v5));
    EXPECT_NE(fallback.message.find("shortest route"), std::string::npos) << fallback.message;
  }
  // The waypoint the robot is at is "already at" it.
  EXPECT_EQ(planRoute(*house_, request("V2", "V2")).node_path.size(), 1u);
}

TEST_F(PlannerServiceTest, ALeadInFromOffTheGraphIsDrivenFirst)
{
  const TopoMap& map = house_->map();
  PlannedRoute r = planRoute(*house_, request("D5", "D1"));
  ASSERT_TRUE(r.success) << r.message;
  const size_t poses = r.poses.size();
  const Point2 robot{ 0.0, 3.4 };
  prependLeadIn(r, { robot, { map.node(map.find("D1")).x, map.node(map.find("D1")).y } });  // the node's pose dropped
  ASSERT_EQ(r.poses.size(), poses + 1);
  EXPECT_EQ(r.poses.front().x, robot.x);
  // The lead-in is a leg of its own, D1 to D1: no edge of the map is taken for it.
  ASSERT_GE(r.node_path.size(), 3u);
  EXPECT_EQ(r.node_path[0], map.find("D1"));
  EXPECT_EQ(r.node_path[1], map.find("D1"));
  ASSERT_EQ(r.pose_leg.size(), r.poses.size());
  EXPECT_EQ(r.pose_leg[0], 1u);
  EXPECT_EQ(r.pose_leg[1], 1u);  // D1's pose
  EXPECT_EQ(r.pose_leg.back(), r.node_path.size() - 1);
  // Stopped on the lead-in, the way "back" ends at the off-graph start, not at a node: never usable.
  const std::vector<Point2> back = retraceToLastNode(r, 1);
  const TopoNode& d1 = map.node(map.find("D1"));
  EXPECT_FALSE(retraceUsable(back, { d1.x, d1.y }, robot, robot, 0.3));
  // A route of one node: the node twice, every pose on leg 1 (as the drive back to a node left mid-leg).
  PlannedRoute one = planRoute(*house_, request("D1", "D1"));
  ASSERT_EQ(one.node_path.size(), 1u);
  prependLeadIn(one, { robot });
  EXPECT_EQ(one.node_path, std::vector<int>({ map.find("D1"), map.find("D1") }));
  ASSERT_EQ(one.poses.size(), 2u);
  EXPECT_EQ(one.pose_leg, std::vector<size_t>({ 1u, 1u }));
  EXPECT_EQ(one.poses.back().x, d1.x);
}

TEST_F(PlannerServiceTest, TheWayBackIsUsableOnlyWhereTheRobotStopped)
{
  const TopoMap& map = house_->map();
  const PlannedRoute r = planRoute(*house_, request("D5", "Home"));
  ASSERT_TRUE(r.success);
  const std::vector<Point2> back = retraceToLastNode(r, 2);  // on the leg V1 -> V2
  const TopoNode& v1 = map.node(map.find("V1"));
  const Point2 stopped{ 5.0, 0.0 };
  EXPECT_TRUE(retraceUsable(back, { v1.x, v1.y }, stopped, { 5.1, 0.05 }, 0.3));
  EXPECT_FALSE(retraceUsable(back, { v1.x, v1.y }, stopped, { 5.0, 3.0 }, 0.3));  // teleported since
  const TopoNode& home = map.node(map.home());
  EXPECT_FALSE(retraceUsable(back, { home.x, home.y }, stopped, stopped, 0.3));  // not the way to that node
  EXPECT_FALSE(retraceUsable({}, { v1.x, v1.y }, stopped, stopped, 0.3));
}

TEST_F(PlannerServiceTest, APoseGoalEndsAtThePoseAndAFinalTurnRepeatsTheLastPose)
{
  const TopoMap& map = house_->map();
  PlannedRoute r = planRoute(*house_, request("D1", "Home"));
  ASSERT_TRUE(r.success);
  const size_t nodes = r.node_path.size(), poses = r.poses.size();
  appendPose(r, { 2.0, 4.0 });
  appendFinalTurn(r);
  EXPECT_EQ(r.node_path.size(), nodes + 1);
  EXPECT_EQ(r.node_path[nodes], map.find("D1"));  // D1 twice: the drive goes on from it to the pose
  ASSERT_EQ(r.poses.size(), poses + 2);
  EXPECT_EQ(r.poses[poses].x, 2.0);
  EXPECT_EQ(r.poses.back().x, r.poses[poses].x);
  EXPECT_EQ(r.poses.back().y, r.poses[poses].y);
  ASSERT_EQ(r.pose_leg.size(), r.poses.size());
  EXPECT_EQ(r.pose_leg.back(), nodes);
  // At the node already: the node twice, its pose repeated.
  PlannedRoute here = planRoute(*house_, request("D1", "D1"));
  appendFinalTurn(here);
  EXPECT_EQ(here.node_path.size(), 2u);
  ASSERT_EQ(here.poses.size(), 2u);
  EXPECT_EQ(here.pose_leg, std::vector<size_t>({ 1u, 1u }));

  // The node a pose goal leaves the graph at: the nearest from which the pose is in a straight line.
  const std::vector<Point2> none;
  FreeSpaceView view;
  view.scan_points = &none;
  view.scan_origin = { 3.0, 3.4 };
  view.scan_range = 3.5;
  const PoseGoalNode p = poseGoalNode(map, { 2.0, 4.0 }, view);
  EXPECT_EQ(p.node, map.find("D1")) << p.message;
  EXPECT_TRUE(p.to_pose) << p.message;
  // A lidar point on the way: not on to the pose; the nearest node all the same (a wall between the others).
  const std::vector<Point2> box = { { 2.5, 3.7 } };
  view.scan_points = &box;
  const PoseGoalNode q = poseGoalNode(map, { 2.0, 4.0 }, view, 1);
  EXPECT_EQ(q.node, map.find("D1"));
  EXPECT_FALSE(q.to_pose);
  EXPECT_NE(q.message.find("not on to the pose"), std::string::npos) << q.message;
}

TEST(RestOfPolyline, GoesOnFromTheFarEndOfTheSegmentTheRobotIsOn)
{
  const std::vector<Point2> line = { { 0.0, 0.0 }, { 2.0, 0.0 }, { 2.0, 2.0 }, { 4.0, 2.0 } };
  // Part-way along the second segment: its far end (2, 2) on.
  std::vector<Point2> rest = restOfPolyline(line, Point2{ 2.1, 0.7 });
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_DOUBLE_EQ(rest[0].y, 2.0);
  EXPECT_DOUBLE_EQ(rest[1].x, 4.0);
  // Before the first point: the first segment's far end on; past the last: the last point alone.
  EXPECT_EQ(restOfPolyline(line, Point2{ -1.0, 0.0 }).size(), 3u);
  rest = restOfPolyline(line, Point2{ 9.0, 2.0 });
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_DOUBLE_EQ(rest[0].x, 4.0);
  EXPECT_TRUE(restOfPolyline({}, Point2{ 0.0, 0.0 }).empty());
  EXPECT_EQ(restOfPolyline({ Point2{ 1.0, 1.0 } }, Point2{ 0.0, 0.0 }).size(), 1u);
}
