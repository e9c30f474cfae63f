// The corridors found blocked (blockages.h, docs/lifelong.md "Blocked corridors"): which are learned, which have no
// detour, the map to learn, and reopening.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lifelong_nav/blockages.h"
#include "lifelong_nav/map_edit.h"

using namespace lifelong_nav;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;

Blockage at(const std::string& a, const std::string& b, double stamp = 1.0)
{
  Blockage x;
  x.from = a;
  x.to = b;
  x.stamp = stamp;
  x.range = 0.2;
  return x;
}
}  // namespace

TEST(Blockages, ALoopEdgeIsRelearnedAndTheTargetMapLacksIt)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  Blockages b(map);
  EXPECT_FALSE(b.wantsRelearn(map.fingerprint())) << "nothing blocked: the base is the target";
  const Blockage& x = b.add(at("X1", "X4"));
  EXPECT_EQ(x.state, Blockage::State::Relearning);
  EXPECT_EQ(x.label(), "X1-X4");
  const TopoMap target = TopoMap::fromYaml(b.targetYaml(), "target");
  EXPECT_EQ(target.edgeBetween(target.find("X1"), target.find("X4")), -1);
  EXPECT_EQ(target.edges().size() + 1, map.edges().size());
  EXPECT_EQ(b.targetFingerprint(), target.fingerprint());
  EXPECT_TRUE(b.wantsRelearn(map.fingerprint()));
  // The route Home-V1-X1-X4-V2 crosses it, by names, in either direction.
  const auto s = [&](const char* n) { return map.find(n); };
  ASSERT_NE(b.crossed(map, { s("V2"), s("X4"), s("X1") }), nullptr);
  EXPECT_EQ(b.crossed(map, { s("V2"), s("X4"), s("X1") })->label(), "X1-X4");
  EXPECT_EQ(b.crossed(map, { s("V1"), s("X1"), s("X2"), s("X3"), s("X4") }), nullptr);
  // Served: learned, no relearn wanted while the served map is the target.
  b.learned(b.cutLabels());
  EXPECT_EQ(b.list()[0].state, Blockage::State::Cut);
  EXPECT_FALSE(b.wantsRelearn(target.fingerprint()));
  // Found again: the same record with the new stamp, still cut.
  EXPECT_EQ(b.add(at("X4", "X1", 7.0)).stamp, 7.0);
  EXPECT_EQ(b.list().size(), 1u);
  EXPECT_EQ(b.list()[0].state, Blockage::State::Cut);
}

TEST(Blockages, ABridgeHasNoDetourAndStaysInTheMap)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  Blockages b(map);
  const Blockage& x = b.add(at("V2", "D3"));
  EXPECT_EQ(x.state, Blockage::State::NoDetour);
  EXPECT_NE(x.message.find("D3"), std::string::npos) << x.message;
  EXPECT_TRUE(b.cutEdges().empty());
  EXPECT_FALSE(b.wantsRelearn(map.fingerprint())) << "nothing to learn: the served map already is the target";
  EXPECT_THROW(b.add(at("V2", "D8")), ArgumentError) << "no such edge";
  // Both sides of the loop: the second one would cut the east side off.
  EXPECT_EQ(b.add(at("X1", "X4")).state, Blockage::State::Relearning);
  EXPECT_EQ(b.add(at("X2", "X3")).state, Blockage::State::NoDetour);
  EXPECT_EQ(b.cutLabels(), std::vector<std::string>{ "X1-X4" });
}

TEST(Blockages, ABlockedEdgeOfATreeMapNeverAsksForARelearn)
{
  // Every edge of a tree is a bridge. With nothing cut the target is the served map itself, not its graph-form copy
  // (whose fingerprint differs): a relearn of it would swap the same map in under another file (a bug once).
  const TopoMap map = TopoMap::load(kRoot + "/maps/house.yaml");
  ASSERT_FALSE(map.isGraph());
  Blockages b(map);
  EXPECT_EQ(b.add(at("V1", "V2")).state, Blockage::State::NoDetour);
  EXPECT_TRUE(b.cutEdges().empty());
  EXPECT_EQ(b.targetFingerprint(), map.fingerprint());
  EXPECT_FALSE(b.wantsRelearn(map.fingerprint()));
}

TEST(Blockages, ReopeningOneOrAllAndAFailedRelearn)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/house_loop.yaml");
  Blockages b(map);
  b.add(at("X1", "X4"));
  b.learned({ "X1-X4" });
  const std::string cut_fp = b.targetFingerprint();
  EXPECT_THROW(b.reopen("X2", "X3"), ArgumentError) << "not blocked";
  EXPECT_EQ(b.reopen("X4", "X1"), 1);
  EXPECT_TRUE(b.empty());
  EXPECT_TRUE(b.wantsRelearn(cut_fp)) << "the served cut map is not the target any more";
  EXPECT_EQ(b.targetFingerprint(), map.fingerprint()) << "nothing cut: the base's own fingerprint";
  b.add(at("X1", "X4"));
  b.add(at("V2", "D3"));
  EXPECT_EQ(b.reopen("", ""), 2);
  // A failed relearn keeps the edge in the map, listed, until it is reopened.
  b.add(at("X1", "X4"));
  b.failed({ "X1-X4" }, "no transfer_manager");
  EXPECT_EQ(b.list()[0].state, Blockage::State::Failed);
  EXPECT_NE(b.list()[0].message.find("no transfer_manager"), std::string::npos);
  EXPECT_TRUE(b.cutEdges().empty());
  EXPECT_FALSE(b.wantsRelearn(map.fingerprint()));
}

TEST(Blockages, ASecondBlockageDuringARelearnIsMergedIntoTheNextTarget)
{
  // willow (a SLAM map's graph) has several loops: two corridors on different ones each leave a detour.
  const TopoMap map = TopoMap::load(kRoot + "/maps/willow.yaml");
  ASSERT_TRUE(map.isGraph());
  std::vector<std::pair<std::string, std::string>> loop_edges;
  for (const TopoEdge& e : map.edges())
  {
    Blockages probe(map);
    if (probe.add(at(map.stateName(e.a), map.stateName(e.b))).state == Blockage::State::Relearning)
      loop_edges.emplace_back(map.stateName(e.a), map.stateName(e.b));
  }
  ASSERT_GE(loop_edges.size(), 2u);
  Blockages b(map);
  const Blockage& first = b.add(at(loop_edges[0].first, loop_edges[0].second));
  ASSERT_EQ(first.state, Blockage::State::Relearning);
  const std::string first_label = first.label();
  const std::string only_first = b.targetFingerprint();
  // Found while the first one is learned (not yet served): the next target lacks both.
  Blockage::State second_state = Blockage::State::NoDetour;
  std::string second_label;
  for (size_t k = 1; k < loop_edges.size() && second_state != Blockage::State::Relearning; ++k)
  {
    const Blockage& second = b.add(at(loop_edges[k].first, loop_edges[k].second, 2.0));
    second_state = second.state;
    second_label = second.label();
  }
  ASSERT_EQ(second_state, Blockage::State::Relearning) << "no second corridor that leaves a detour";
  const TopoMap both = TopoMap::fromYaml(b.targetYaml(), "both");
  EXPECT_EQ(both.edges().size() + 2, map.edges().size());
  EXPECT_NE(b.targetFingerprint(), only_first);
  EXPECT_EQ(b.cutLabels().size(), 2u);
  // The relearn that began with the first alone ends: it is cut, the second is still to learn, and the map served
  // then (cut at the first only) still wants the merged relearn.
  b.learned({ first_label });
  EXPECT_EQ(b.list()[0].state, Blockage::State::Cut);
  for (const Blockage& x : b.list())
    if (x.label() == second_label)
    {
      EXPECT_EQ(x.state, Blockage::State::Relearning);
    }
  EXPECT_TRUE(b.wantsRelearn(only_first));
  b.learned(b.cutLabels());
  EXPECT_FALSE(b.wantsRelearn(both.fingerprint()));
}

TEST(Blockages, ARecordReadBackHoldsTheSameListOnTheSameBase)
{
  const std::string path = kRoot + "/maps/house_loop.yaml";
  Blockages b(TopoMap::load(path));
  b.add(at("X1", "X4", 3.25));
  b.learned({ "X1-X4" });
  Blockage bridge = at("V2", "D3", 4.5);
  bridge.x = 9.75;
  bridge.range = std::numeric_limits<double>::quiet_NaN();  // unknown: null in the record
  b.add(bridge);
  const Blockages r = Blockages::fromYaml(b.toYaml(), "record");
  EXPECT_EQ(r.base().fingerprint(), b.base().fingerprint());
  ASSERT_EQ(r.list().size(), 2u);
  for (size_t k = 0; k < 2; ++k)
  {
    EXPECT_EQ(r.list()[k].label(), b.list()[k].label());
    EXPECT_EQ(r.list()[k].state, b.list()[k].state);
    EXPECT_EQ(r.list()[k].message, b.list()[k].message);
    EXPECT_EQ(r.list()[k].stamp, b.list()[k].stamp);
  }
  EXPECT_EQ(r.list()[0].state, Blockage::State::Cut);
  EXPECT_EQ(r.list()[1].state, Blockage::State::NoDetour);
  EXPECT_EQ(r.list()[1].x, 9.75);
  EXPECT_TRUE(std::isnan(r.list()[1].range));
  EXPECT_EQ(r.list()[1].y, 0.0);
  EXPECT_EQ(r.targetFingerprint(), b.targetFingerprint());
  EXPECT_FALSE(r.wantsRelearn(b.targetFingerprint()));
  // Another base (same path, other contents), an edge the base lacks, an unknown state: refused, named.
  std::string other = b.toYaml();
  other.replace(other.find(b.base().fingerprint()), 16, "0000000000000000");
  EXPECT_THROW(Blockages::fromYaml(other, "record"), MapError);
  std::string no_edge = b.toYaml();
  no_edge.replace(no_edge.find("\"D3\""), 4, "\"D4\"");
  EXPECT_THROW(Blockages::fromYaml(no_edge, "record"), MapError);
  std::string bad_state = b.toYaml();
  bad_state.replace(bad_state.find("\"cut\""), 5, "\"gone\"");
  try
  {
    Blockages::fromYaml(bad_state, "record");
    ADD_FAILURE() << "an unknown state was read";
  }
  catch (const MapError& e)
  {
    EXPECT_NE(std::string(e.what()).find("gone"), std::string::npos) << e.what();
  }
}
