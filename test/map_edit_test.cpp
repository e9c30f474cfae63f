// A map with corridors taken out (map_edit.h, docs/lifelong.md "Blocked corridors"): the cut keeps the nodes in
// their order and every other edge with its corners, refuses a cut that leaves a node without a way to Home, and
// writes text that loads back to the same map.
#include <gtest/gtest.h>

#include "lifelong_nav/map_edit.h"
#include "lifelong_nav/topo_map.h"

using namespace lifelong_nav;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;

void expectSameEdgesBut(const TopoMap& base, const TopoMap& cut, int removed)
{
  ASSERT_EQ(cut.numNodes(), base.numNodes());
  for (int s = 0; s < base.numNodes(); ++s)
  {
    EXPECT_EQ(cut.node(s).name, base.node(s).name) << "states keep their indices";
    EXPECT_EQ(cut.node(s).kind, base.node(s).kind);
    EXPECT_EQ(cut.node(s).x, base.node(s).x) << "coordinates round-trip exactly";
    EXPECT_EQ(cut.node(s).y, base.node(s).y);
  }
  EXPECT_EQ(cut.edges().size() + 1, base.edges().size());
  for (size_t id = 0; id < base.edges().size(); ++id)
  {
    const TopoEdge& e = base.edges()[id];
    const int kept = cut.edgeBetween(e.a, e.b);
    if (static_cast<int>(id) == removed)
    {
      EXPECT_EQ(kept, -1) << base.stateName(e.a) << "-" << base.stateName(e.b) << " is cut";
      continue;
    }
    ASSERT_GE(kept, 0) << base.stateName(e.a) << "-" << base.stateName(e.b) << " is kept";
    EXPECT_DOUBLE_EQ(cut.edges()[static_cast<size_t>(kept)].length, e.length);
  }
}
}  // namespace

TEST(MapEdit, EdgeNamedEitherOrderAndRefusesWhatIsNotThere)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  const int e = edgeNamed(map, "X1", "X4");
  EXPECT_EQ(e, edgeNamed(map, "X4", "X1"));
  EXPECT_EQ(e, map.edgeBetween(map.find("X1"), map.find("X4")));
  try
  {
    edgeNamed(map, "X1", "D8");
    FAIL() << "X1-D8 is no edge";
  }
  catch (const ArgumentError& err)
  {
    EXPECT_NE(std::string(err.what()).find("no edge X1-D8"), std::string::npos) << err.what();
  }
  EXPECT_THROW(edgeNamed(map, "X1", "Nowhere"), ArgumentError);
}

TEST(MapEdit, CutOnTheLoopKeepsEveryNodeAndLoadsBack)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  const int e = edgeNamed(map, "X1", "X4");
  EXPECT_TRUE(cutOffWithout(map, { e }).empty()) << "the boot room is the detour";
  const std::string text = mapYamlWithout(map, { e }, "house_loop without X1-X4\nsecond line");
  EXPECT_EQ(text.rfind("# house_loop without X1-X4\n# second line\n", 0), 0u) << text.substr(0, 80);
  const TopoMap cut = TopoMap::fromYaml(text, "cut");
  EXPECT_TRUE(cut.isGraph());
  EXPECT_EQ(cut.name(), map.name());
  EXPECT_EQ(cut.worldPath(), map.worldPath()) << "the world stays the same file, by absolute path";
  EXPECT_EQ(cut.numCycles(), 0);
  expectSameEdgesBut(map, cut, e);
  EXPECT_NE(cut.fingerprint(), map.fingerprint()) << "a model of the cut map is another map's model";
}

TEST(MapEdit, CornersRoundTripOnARealBuilding)
{
  // willow (grid_to_topomap from the Willow Garage SLAM map) has links with via corners and many cycles.
  const TopoMap map = TopoMap::load(kRoot + "/maps/willow.yaml");
  ASSERT_GT(map.numCycles(), 0);
  int cut_id = -1;
  for (size_t id = 0; id < map.edges().size() && cut_id < 0; ++id)
    if (!map.edges()[id].via.empty() && cutOffWithout(map, { static_cast<int>(id) }).empty())
      cut_id = static_cast<int>(id);
  ASSERT_GE(cut_id, 0) << "willow has a corridor with corners on a loop";
  const TopoMap cut = TopoMap::fromYaml(mapYamlWithout(map, { cut_id }, ""), "cut");
  expectSameEdgesBut(map, cut, cut_id);
  for (size_t id = 0; id < map.edges().size(); ++id)
  {
    const TopoEdge& e = map.edges()[id];
    const int k = cut.edgeBetween(e.a, e.b);
    if (k < 0)
      continue;
    const TopoEdge& c = cut.edges()[static_cast<size_t>(k)];
    ASSERT_EQ(c.via.size(), e.via.size());
    const bool same_way = c.a == e.a;
    for (size_t i = 0; i < e.via.size(); ++i)
    {
      const Point2& p = c.via[same_way ? i : e.via.size() - 1 - i];
      EXPECT_EQ(p.x, e.via[i].x);
      EXPECT_EQ(p.y, e.via[i].y);
    }
  }
}

TEST(MapEdit, ACutThatLeavesNodesWithoutAWayHomeIsRefusedNamingThem)
{
  const TopoMap loop = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  const int bridge = edgeNamed(loop, "V2", "D3");
  const std::vector<int> off = cutOffWithout(loop, { bridge });
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(loop.stateName(off[0]), "D3");
  const std::vector<bool> from_d3 = reachableWithout(loop, { bridge }, loop.find("D3"));
  EXPECT_TRUE(from_d3[static_cast<size_t>(loop.find("D3"))]);
  EXPECT_FALSE(from_d3[static_cast<size_t>(loop.find("V2"))]);
  try
  {
    mapYamlWithout(loop, { bridge }, "");
    FAIL() << "D3 would be cut off";
  }
  catch (const ArgumentError& err)
  {
    EXPECT_NE(std::string(err.what()).find("D3"), std::string::npos) << err.what();
  }
  // On a tree every edge is a bridge.
  const TopoMap tree = TopoMap::load(kRoot + "/maps/house.yaml");
  for (size_t id = 0; id < tree.edges().size(); ++id)
    EXPECT_FALSE(cutOffWithout(tree, { static_cast<int>(id) }).empty()) << "tree edge " << id;
  // Two cuts on the loop's two sides leave the far part cut off; one alone does not.
  const int a = edgeNamed(loop, "X1", "X4"), b = edgeNamed(loop, "X2", "X3");
  EXPECT_TRUE(cutOffWithout(loop, { b }).empty());
  EXPECT_FALSE(cutOffWithout(loop, { a, b }).empty());
}
