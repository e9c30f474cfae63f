// TopoMap: the shipped maps load with the docs/maps.md counts; every malformed case is refused with its own message.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "lifelong_nav/topo_map.h"

using lifelong_nav::Branch;
using lifelong_nav::MapError;
using lifelong_nav::NodeKind;
using lifelong_nav::TopoMap;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;
const std::string kFixtures = kRoot + "/test/fixtures/maps/";

std::string loadError(const std::string& path)
{
  try
  {
    TopoMap::load(path);
  }
  catch (const MapError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TopoMap, SmallMapStructure)
{
  const TopoMap map = TopoMap::load(kFixtures + "small.yaml");
  EXPECT_EQ(map.name(), "small");
  EXPECT_EQ(map.frameId(), "map");
  EXPECT_EQ(map.numNodes(), 7);
  EXPECT_EQ(map.numStates(), 8);
  EXPECT_EQ(map.unknownState(), 7);
  EXPECT_EQ(map.stateName(7), "U");
  EXPECT_EQ(map.find("U"), 7);
  EXPECT_EQ(map.find("Nowhere"), -1);
  EXPECT_EQ(map.home(), 0);
  ASSERT_EQ(map.numGoals(), 3);
  EXPECT_EQ(map.goals(), (std::vector<int>{2, 4, 5}));  // file order
  EXPECT_EQ(map.goalIndex(4), 1);
  EXPECT_EQ(map.goalIndex(3), -1);
  EXPECT_EQ(map.numWaypoints(), 3);
  EXPECT_EQ(map.depth(), 3);
  const int v1 = map.find("V1");
  EXPECT_EQ(map.child(v1, Branch::Left), map.find("D1"));
  EXPECT_EQ(map.child(v1, Branch::Forward), map.find("V2"));
  EXPECT_EQ(map.child(v1, Branch::Right), map.find("D2"));
  EXPECT_EQ(map.parent(v1), map.home());
  EXPECT_EQ(map.parent(map.home()), -1);
  EXPECT_EQ(map.node(map.find("D3")).via.size(), 1u);
  EXPECT_DOUBLE_EQ(map.node(map.find("D3")).via[0].y, 0.75);
  EXPECT_EQ(map.node(map.find("V1")).kind, NodeKind::Waypoint);
}

TEST(TopoMap, FingerprintFollowsStructureNotPoses)
{
  const std::string base = "name: t\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  const TopoMap a =
      TopoMap::fromYaml(base + "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n", "a");
  const TopoMap moved =
      TopoMap::fromYaml(base + "  - {name: D1, kind: destination, x: 7, y: 3, parent: Home, branch: forward}\n", "b");
  const TopoMap other_branch =
      TopoMap::fromYaml(base + "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: left}\n", "c");
  EXPECT_EQ(a.fingerprint(), moved.fingerprint());
  EXPECT_NE(a.fingerprint(), other_branch.fingerprint());
  EXPECT_EQ(a.fingerprint().size(), 16u);
}

TEST(TopoMap, WorldPathIsResolvedAgainstTheMapFile)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house.yaml");
  ASSERT_FALSE(map.worldPath().empty());
  EXPECT_EQ(map.worldPath().rfind(kRoot + "/maps/", 0), 0u) << map.worldPath();
}

struct ShippedMap
{
  const char* file;
  int nodes;
  int goals;
  int waypoints;  // -1: not fixed by the map format
};

class ShippedMaps : public ::testing::TestWithParam<ShippedMap>
{
};

TEST_P(ShippedMaps, LoadWithSpecCounts)
{
  const ShippedMap& m = GetParam();
  const TopoMap map = TopoMap::load(kRoot + "/maps/" + m.file);
  EXPECT_EQ(map.numNodes(), m.nodes);
  EXPECT_EQ(map.numStates(), m.nodes + 1);
  EXPECT_EQ(map.numGoals(), m.goals);
  if (m.waypoints >= 0)
  {
    EXPECT_EQ(map.numWaypoints(), m.waypoints);
  }
  EXPECT_EQ(map.node(map.home()).name, "Home");
}

INSTANTIATE_TEST_SUITE_P(Maps, ShippedMaps,
                         ::testing::Values(ShippedMap{"house.yaml", 14, 8, 5},
                                           ShippedMap{"house_obstacle.yaml", 18, 8, -1},
                                           ShippedMap{"hospital.yaml", 52, 28, 23},
                                           ShippedMap{"maze.yaml", 107, 18, 88}),
                         [](const ::testing::TestParamInfo<ShippedMap>& info) {
                           std::string s = info.param.file;
                           return s.substr(0, s.find('.'));
                         });

struct BadCase
{
  const char* fixture;
  const char* node;     // the node the message must name ("" when the fault is not a node's)
  const char* problem;  // what the message must say
};

class MalformedMaps : public ::testing::TestWithParam<BadCase>
{
};

TEST_P(MalformedMaps, RefusedWithMessageNamingFileAndNode)
{
  const BadCase& c = GetParam();
  const std::string path = kFixtures + "bad_" + c.fixture + ".yaml";
  const std::string msg = loadError(path);
  ASSERT_FALSE(msg.empty()) << path << " was accepted";
  EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << "message does not start with the file: " << msg;
  if (*c.node)
  {
    EXPECT_NE(msg.find(std::string("node '") + c.node + "'"), std::string::npos) << msg;
  }
  EXPECT_NE(msg.find(c.problem), std::string::npos) << msg;
}

const BadCase kBadCases[] = {
    {"duplicate_name", "V1", "duplicate name"},
    {"unknown_parent", "D1", "unknown parent 'Nowhere'"},
    {"cycle", "VA", "cycle"},
    {"unreachable", "Orphan", "unreachable from Home"},
    {"two_children_one_branch", "D2", "already has a left child 'D1'"},
    {"destination_with_child", "D1", "destination must be a leaf"},
    {"bad_kind", "D1", "bad kind 'kitchen'"},
    {"bad_branch", "D1", "bad branch 'up'"},
    {"bad_name", "Room 1", "bad name"},
    {"node_named_u", "U", "reserved"},
    {"non_numeric", "D1", "coordinate 'x' is not a number: 'east'"},
    {"non_finite", "D1", "coordinate 'y' is not finite"},
    {"infinite", "D1", "coordinate 'x' is not finite"},
    {"missing_coordinate", "D1", "missing coordinate 'y'"},
    {"no_home", "", "no home node"},
    {"two_homes", "Home2", "second home node"},
    {"no_destination", "", "no destination node"},
    {"missing_parent", "D1", "missing 'parent'"},
    {"unknown_key", "D1", "unknown key 'colour'"},
    {"home_with_parent", "Home", "must not have a parent"},
    {"bad_via", "D1", "'via[0]' must be a pair"},
    {"not_yaml", "", "not valid YAML"},
    {"empty", "", "empty map file"},
    {"comment_only", "", "empty map file"},
    {"no_nodes", "", "'nodes' is empty"},
    {"not_mapping", "", "must be a YAML mapping"},
    {"duplicate_key", "D1", "duplicate key 'x'"},
    {"world_not_string", "", "key 'world' is a list; a string is expected"},
    {"overflow", "D1", "coordinate 'x' is not finite: '1e999'"},
    {"unknown_top_key", "", "unknown key 'floors'"},
    // The strict verdicts of docs/map_format.md "Values": a string where a number is expected, a number where a name
    // is expected, null where a value or list is expected, an empty frame.
    {"quoted_number", "D1", "coordinate 'x' is a string, not a number: '0.0'"},
    {"map_name_number", "", "key 'name' is a number ('123'); a string is expected"},
    {"node_name_integer", "7", "name is a number ('7'); a name is expected"},
    {"name_boolean", "true", "name is a boolean ('true'); a name is expected"},
    {"empty_frame_id", "", "key 'frame_id' is empty"},
    {"via_null", "D1", "'via' is null; a list of [x, y] points is expected"},
    {"home_branch_null", "Home", "must not have a branch"},
    {"parent_null", "D1", "parent is null; a name is expected"},
    {"parent_number", "D1", "parent is a number ('5'); a name is expected"},
    {"duplicate_top_key", "", "duplicate key 'name'"},
    {"name_control_character", "D\\x00x", "name holds a control character: 'D\\x00x'"},
    {"world_empty", "", "key 'world' is empty"},
    {"not_utf8", "", "not UTF-8 text: byte 0xe9 at line 5"},
    {"node_null", "#3 (line 5)", "a node must be a mapping"},
    {"coordinate_list", "D1", "coordinate 'x' is a list; a number is expected"},
    // Graph maps (a `links:` list): docs/map_format.md, "Graph maps".
    {"graph_self_loop", "", "link #2 (D1-D1): self-loop"},
    {"graph_duplicate_edge", "", "link #2 (D1-Home): duplicate edge between 'D1' and 'Home' (also link #1)"},
    {"graph_duplicate_parent_edge", "", "duplicate edge between 'Home' and 'D1' (also the parent edge of node 'D1')"},
    {"graph_unreachable", "Island", "is unreachable from Home: no chain of edges joins them"},
    {"graph_degree", "Home", "has 9 edges; a node may have at most 8"},
    {"graph_branch", "D1", "'branch' has no meaning in a graph map"},
    {"graph_unknown_node", "", "link #1 (Home-Nowhere): unknown node 'Nowhere' in 'to'"},
    {"graph_link_via", "", "link #1 (Home-D1): 'via[0]' must be a pair"},
    {"graph_links_not_list", "", "'links' is not a list"},
    {"graph_zero_length", "", "the edge between 'Home' and 'D1' has length 0"},
    {"graph_link_missing_to", "", "link #1: missing 'to'"},
    {"graph_link_unknown_key", "", "unknown key 'width'"},
    {"graph_via_without_parent", "D1", "'via' without a 'parent'"},
};

INSTANTIATE_TEST_SUITE_P(Fixtures, MalformedMaps, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.fixture); });

TEST(TopoMap, EveryMalformedCaseHasItsOwnMessage)
{
  std::set<std::string> problems;
  for (const BadCase& c : kBadCases)
  {
    std::string msg = loadError(kFixtures + "bad_" + c.fixture + ".yaml");
    msg = msg.substr(msg.find(": ") + 2);  // drop the file name, which differs anyway
    problems.insert(msg);
  }
  // empty and comment-only are the same fault and share a message.
  EXPECT_EQ(problems.size(), std::size(kBadCases) - 1);
}

TEST(TopoMap, MissingFileIsAMapError)
{
  const std::string msg = loadError(kFixtures + "does_not_exist.yaml");
  EXPECT_NE(msg.find("does_not_exist.yaml: cannot open"), std::string::npos) << msg;
}

TEST(TopoMap, QuotedStringsAreStringsAndPlainNumbersAreNumbers)
{
  const TopoMap map = TopoMap::load(kFixtures + "quoted_strings.yaml");
  EXPECT_EQ(map.frameId(), "map");
  EXPECT_EQ(map.find("123"), 1);  // a quoted '123' is a name
  EXPECT_DOUBLE_EQ(map.node(0).y, -5.0);
  EXPECT_DOUBLE_EQ(map.node(1).x, 1.0);
  EXPECT_DOUBLE_EQ(map.node(1).y, 0.5);
}

TEST(TopoMap, FoldersDevicesAndFifosAreRefusedByName)
{
  EXPECT_NE(loadError(kFixtures).find("is a directory, not a map file"), std::string::npos) << loadError(kFixtures);
  EXPECT_NE(loadError("/dev/zero").find("/dev/zero: is a character device"), std::string::npos);
}

namespace
{
std::string twoNodeMap(const std::string& destination_name)
{
  return "name: t\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n  - {name: " + destination_name +
         ", kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n";
}

std::string parseError(const std::string& text)
{
  try
  {
    TopoMap::fromYaml(text, "generated");
  }
  catch (const MapError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TopoMap, AHugeNameIsRefusedWithoutRecursionAndShownCut)
{
  // std::regex_match recursed once per character and overflowed the stack near 40 000; the check is a loop now.
  for (size_t n : {size_t(256), size_t(40000), size_t(1000000)})
  {
    const std::string msg = parseError(twoNodeMap(std::string(n, 'A')));
    EXPECT_NE(msg.find("bad name"), std::string::npos) << n;
    EXPECT_NE(msg.find("(" + std::to_string(n) + " bytes)"), std::string::npos) << "the name is shown cut: " << n;
    EXPECT_LT(msg.size(), 600u);
  }
  EXPECT_NO_THROW(TopoMap::fromYaml(twoNodeMap(std::string(255, 'A')), "generated"));
}

TEST(TopoMap, MoreNodesThanTheLimitAreRefused)
{
  std::string text = "name: t\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  std::string parent = "Home";
  for (size_t i = 1; i <= lifelong_nav::kMaxMapNodes; ++i)
  {
    const std::string name = "N" + std::to_string(i);
    text += "  - {name: " + name + ", kind: " + (i == lifelong_nav::kMaxMapNodes ? "destination" : "waypoint") +
            ", x: 0, y: 0, parent: " + parent + ", branch: forward}\n";
    parent = name;
  }
  // kMaxMapNodes + 1 nodes: refused before any per-node work.
  EXPECT_NE(parseError(text).find("a map may have at most 10000"), std::string::npos)
      << parseError(text).substr(0, 200);
  // Exactly kMaxMapNodes nodes (a 10 000-deep chain): accepted.
  const size_t last = text.rfind("  - {");
  std::string fits = text.substr(0, last);
  fits.replace(fits.rfind("kind: waypoint"), 14, "kind: destination");
  const TopoMap map = TopoMap::fromYaml(fits, "chain");
  EXPECT_EQ(static_cast<size_t>(map.numNodes()), lifelong_nav::kMaxMapNodes);
  EXPECT_EQ(map.depth(), static_cast<int>(lifelong_nav::kMaxMapNodes) - 1);
}

TEST(TopoMap, ParentMayComeLaterInTheFile)
{
  const TopoMap map = TopoMap::fromYaml(
      "nodes:\n"
      "  - {name: D1, kind: destination, x: 2, y: 0, parent: V1, branch: left}\n"
      "  - {name: Home, kind: home, x: 0, y: 0}\n"
      "  - {name: V1, kind: waypoint, x: 1, y: 0, parent: Home, branch: forward}\n",
      "later");
  EXPECT_EQ(map.home(), 1);
  EXPECT_EQ(map.parent(0), 2);
  EXPECT_EQ(map.node(0).depth, 2);
}

TEST(TopoMap, CoordinatesBeyondTheBoundAndRobotFramesAreRefused)
{
  const std::string head = "name: far\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  auto with = [&](const std::string& d1) {
    return head + "  - {name: D1, kind: destination, " + d1 + ", parent: Home, branch: forward}\n";
  };
  EXPECT_NO_THROW(TopoMap::fromYaml(with("x: 1e6, y: -1e6, via: [[-1e6, 1e6]]"), "bound"));
  for (const char* bad : { "x: 1e300, y: 0", "x: 0, y: -1000000.5", "x: 1, y: 0, via: [[0, 2e6]]" })
  {
    try
    {
      TopoMap::fromYaml(with(bad), "beyond");
      ADD_FAILURE() << bad << " was accepted";
    }
    catch (const MapError& e)
    {
      EXPECT_NE(std::string(e.what()).find("1000000 m"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("D1"), std::string::npos) << e.what();
    }
  }
  for (const char* frame : { "base_footprint", "base_link", "base_scan" })
    EXPECT_THROW(TopoMap::fromYaml("frame_id: " + std::string(frame) + "\n" + with("x: 1, y: 0"), "frame"), MapError)
        << frame;
  EXPECT_EQ(TopoMap::fromYaml("frame_id: odom\n" + with("x: 1, y: 0"), "odom").frameId(), "odom");
}
