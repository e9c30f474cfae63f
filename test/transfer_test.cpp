// β-decay transfer learning core: β₀, the β schedule, the EEE step choice of each variant, action mapping, refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lifelong_nav/beta_schedule.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/transfer.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

struct HousePair
{
  TopoMap source = TopoMap::load(kMaps + "house.yaml");
  TopoMap target = TopoMap::load(kMaps + "house_obstacle.yaml");
};

// A small map and a variant of it with W1 renamed (same place) and a new branch.
const char* kSmall = R"(name: small
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: V1, kind: waypoint, x: 1.0, y: 0.0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 1.0, y: 1.0, parent: V1, branch: left}
  - {name: D2, kind: destination, x: 2.0, y: 0.0, parent: V1, branch: forward}
)";
const char* kSmallRenamed = R"(name: small_renamed
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: W1, kind: waypoint, x: 1.01, y: 0.0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 1.0, y: 1.0, parent: W1, branch: left}
  - {name: X1, kind: waypoint, x: 1.0, y: -1.0, parent: W1, branch: right}
  - {name: D2, kind: destination, x: 2.0, y: -1.0, parent: X1, branch: left}
  - {name: D3, kind: destination, x: 5.0, y: 5.0, parent: X1, branch: forward}
)";
const char* kDisjoint = R"(name: other
nodes:
  - {name: Start, kind: home, x: 0.0, y: 0.0}
  - {name: A, kind: destination, x: 1.0, y: 0.0, parent: Start, branch: forward}
  - {name: B, kind: destination, x: 0.0, y: 1.0, parent: Start, branch: left}
)";
}  // namespace

TEST(StateMatching, HouseToHouseObstacleBeta0Is15Over19)
{
  HousePair p;
  StateMatching m(p.source, p.target);
  EXPECT_EQ(m.targetStates(), 19);
  EXPECT_EQ(m.matched(), 15);
  EXPECT_EQ(m.matchedNodes(), 14);
  EXPECT_DOUBLE_EQ(m.beta0(), 15.0 / 19.0);
  EXPECT_EQ(m.sourceState(p.target.find("X1")), -1);
  EXPECT_EQ(m.sourceState(p.target.find("V2")), p.source.find("V2"));
  EXPECT_EQ(m.sourceState(p.target.unknownState()), p.source.unknownState());
  for (int g : p.target.goals())
    EXPECT_EQ(m.sourceGoalState(g), p.source.find(p.target.stateName(g))) << p.target.stateName(g);
  EXPECT_EQ(m.sourceGoalState(p.target.find("V1")), -1);  // a waypoint is no goal
}

TEST(StateMatching, ByPositionMatchesARenamedPlace)
{
  const TopoMap s = TopoMap::fromYaml(kSmall, "small");
  const TopoMap t = TopoMap::fromYaml(kSmallRenamed, "small_renamed");
  StateMatching by_name(s, t);
  EXPECT_EQ(by_name.matched(), 4);  // Home D1 D2 U of 7
  EXPECT_DOUBLE_EQ(by_name.beta0(), 4.0 / 7.0);
  MatchOptions opt;
  opt.by_position = true;
  StateMatching by_pos(s, t, opt);
  EXPECT_EQ(by_pos.matched(), 5);
  EXPECT_EQ(by_pos.matchedByPosition(), 1);
  EXPECT_EQ(by_pos.sourceState(t.find("W1")), s.find("V1"));
  EXPECT_EQ(by_pos.sourceGoalState(t.find("D3")), -1);
  opt.position_tolerance = 0.001;
  EXPECT_EQ(StateMatching(s, t, opt).matched(), 4);
}

TEST(SourceSuccessOnTarget, CountsTheSourceRoutesThatStillWork)
{
  const TopoMap s = TopoMap::fromYaml(kSmall, "small");
  const TopoMap t = TopoMap::fromYaml(kSmallRenamed, "small_renamed");
  const ShortestPaths source_dist(s);
  const Policy oracle = oraclePolicy(source_dist);
  // By name, every route leaves Home or a destination through W1, which the source does not know: 0 of 9 pairs.
  EXPECT_DOUBLE_EQ(sourceSuccessOnTarget(t, StateMatching(s, t), oracle), 0.0);
  // With W1 matched to V1 by position, Home -> D1 (forward, then left) still works; D2 now hangs off X1 and D3 is
  // new, so nothing else does: 1 of 9, against eq. 7's 5 of 7 states.
  MatchOptions opt;
  opt.by_position = true;
  const StateMatching by_pos(s, t, opt);
  EXPECT_DOUBLE_EQ(sourceSuccessOnTarget(t, by_pos, oracle), 1.0 / 9.0);
  EXPECT_DOUBLE_EQ(by_pos.beta0(), 5.0 / 7.0);
  // An unchanged map: every route works.
  EXPECT_DOUBLE_EQ(sourceSuccessOnTarget(s, StateMatching(s, s), oracle), 1.0);
  // A policy that walks into U fails everywhere.
  EXPECT_DOUBLE_EQ(sourceSuccessOnTarget(s, StateMatching(s, s), [](int, int) { return Action::Backward; }), 0.0);
}

TEST(StateMatching, IdenticalMapsGiveBetaOne)
{
  HousePair p;
  EXPECT_DOUBLE_EQ(StateMatching(p.source, p.source).beta0(), 1.0);
}

TEST(StateMatching, NoSharedNodeIsRefused)
{
  HousePair p;
  const TopoMap other = TopoMap::fromYaml(kDisjoint, "other.yaml");
  StateMatching m(p.source, other);
  EXPECT_EQ(m.matched(), 1);  // U only
  EXPECT_EQ(m.matchedNodes(), 0);
  try
  {
    requireSharedStates(m, p.source, other);
    FAIL() << "expected MapError";
  }
  catch (const MapError& e)
  {
    EXPECT_NE(std::string(e.what()).find("no state in common"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("other.yaml"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(requireSharedStates(StateMatching(p.source, p.target), p.source, p.target));
}

TEST(BetaDecaySchedule, FollowsEquation5WithBetaMinOneTenth)
{
  const BetaDecaySchedule s(0.78, 1300);
  EXPECT_DOUBLE_EQ(s.initial(), 0.78);
  EXPECT_DOUBLE_EQ(s.minimum(), 0.078);
  EXPECT_NEAR(s.factor(), std::pow(0.1, 1.0 / 1300.0), 1e-15);
  EXPECT_NEAR(s.factor(), 0.998230, 1e-6);
  EXPECT_DOUBLE_EQ(s.value(0), 0.78);
  EXPECT_NEAR(s.value(1), 0.78 * s.factor(), 1e-15);
  EXPECT_NEAR(s.value(650), 0.78 * std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(s.value(1300), 0.078, 1e-12);
  EXPECT_DOUBLE_EQ(s.value(5000), 0.078);  // stays at β_min
}

TEST(BetaDecaySchedule, ExplicitMinimumAndConstant)
{
  const BetaDecaySchedule s(0.5, 100, 0.25);
  EXPECT_NEAR(s.value(100), 0.25, 1e-12);
  EXPECT_NEAR(s.value(50), 0.5 * std::sqrt(0.5), 1e-12);
  const BetaDecaySchedule c = BetaDecaySchedule::constant(0.3);
  EXPECT_DOUBLE_EQ(c.value(0), 0.3);
  EXPECT_DOUBLE_EQ(c.value(100000), 0.3);
  EXPECT_DOUBLE_EQ(BetaDecaySchedule(0.0, 10).value(5), 0.0);
  EXPECT_THROW(BetaDecaySchedule(1.5, 10), ArgumentError);
  EXPECT_THROW(BetaDecaySchedule(0.5, 0), ArgumentError);
  EXPECT_THROW(BetaDecaySchedule(0.5, 10, 0.6), ArgumentError);
  EXPECT_THROW(BetaDecaySchedule::constant(-0.1), ArgumentError);
}

TEST(TransferVariant, ParseAndSchedules)
{
  for (const char* n : { "none", "no-beta", "constant-beta", "beta-decay" })
    EXPECT_STREQ(toString(transferVariantFromString(n)), n);
  EXPECT_THROW(transferVariantFromString("beta"), ArgumentError);
  EXPECT_DOUBLE_EQ(makeBetaSchedule(TransferVariant::None, 0.7, 100).value(0), 0.0);
  EXPECT_DOUBLE_EQ(makeBetaSchedule(TransferVariant::NoBeta, 0.7, 100).value(50), 1.0);
  EXPECT_DOUBLE_EQ(makeBetaSchedule(TransferVariant::ConstantBeta, 0.7, 100).value(99), 0.7);
  EXPECT_NEAR(makeBetaSchedule(TransferVariant::BetaDecay, 0.7, 100).value(100), 0.07, 1e-12);
}

TEST(ActionMapping, MapsByName)
{
  ActionMapping map;
  for (int a = 0; a < kNumActions; ++a)
  {
    Action out;
    ASSERT_TRUE(map(0, static_cast<Action>(a), 0, &out));
    EXPECT_STREQ(toString(out), toString(static_cast<Action>(a)));
  }
}

namespace
{
// How often the chooser takes the source action at one (state, goal) over many draws with a fixed seed. The other
// steps are the DQN trainer's own ε-greedy choice (tested in dqn_test.cpp and, for transfer runs, below).
double experienceShare(const HousePair& p, TransferVariant v, int episode, const std::string& state,
                       const std::string& goal, int draws = 20000)
{
  const ShortestPaths source_dist(p.source);
  const StateMatching m(p.source, p.target);
  EeeStepChooser chooser(m, oraclePolicy(source_dist), makeBetaSchedule(v, m.beta0(), 1300));
  chooser.beginEpisode(episode);
  Rng rng(42);
  int experience = 0;
  for (int i = 0; i < draws; ++i)
  {
    Action a = Action::Backward;
    if (chooser.experience(p.target.find(state), p.target.find(goal), rng, &a))
    {
      ++experience;
      EXPECT_EQ(a, Action::Forward);  // the source's V1 → V2 move, mapped by name
    }
  }
  return static_cast<double>(experience) / draws;
}
}  // namespace

TEST(EeeStepChooser, VariantFrequenciesAtASharedState)
{
  HousePair p;
  const double b0 = 15.0 / 19.0;
  EXPECT_EQ(experienceShare(p, TransferVariant::None, 0, "V1", "D4"), 0.0);      // none: never the source
  EXPECT_NEAR(experienceShare(p, TransferVariant::NoBeta, 700, "V1", "D4"), 1.0, 1e-9);  // always where it applies
  EXPECT_NEAR(experienceShare(p, TransferVariant::ConstantBeta, 1000, "V1", "D4"), b0, 0.015);  // β₀ at any episode
  // beta-decay: β₀ at the start, β₀·e^650 half-way, β_min = 0.1·β₀ at the end.
  EXPECT_NEAR(experienceShare(p, TransferVariant::BetaDecay, 0, "V1", "D4"), b0, 0.015);
  EXPECT_NEAR(experienceShare(p, TransferVariant::BetaDecay, 650, "V1", "D4"), b0 * std::sqrt(0.1), 0.015);
  EXPECT_NEAR(experienceShare(p, TransferVariant::BetaDecay, 1300, "V1", "D4"), 0.1 * b0, 0.01);
}

TEST(EeeStepChooser, NoExperienceAtANewStateOrForANewGoal)
{
  HousePair p;
  for (TransferVariant v : { TransferVariant::NoBeta, TransferVariant::ConstantBeta, TransferVariant::BetaDecay })
    EXPECT_EQ(experienceShare(p, v, 0, "X1", "D4", 4000), 0.0) << toString(v);  // X1 is new in the target
}

TEST(EeeStepChooser, ExactCountsForAFixedSeedAreReproducible)
{
  HousePair p;
  const ShortestPaths source_dist(p.source);
  const StateMatching m(p.source, p.target);
  auto run = [&](uint64_t seed) {
    EeeStepChooser chooser(m, oraclePolicy(source_dist), makeBetaSchedule(TransferVariant::BetaDecay, m.beta0(), 100));
    Rng rng(seed);
    int experience = 0;
    for (int e = 0; e < 100; ++e)
    {
      chooser.beginEpisode(e);
      for (int i = 0; i < 10; ++i)
      {
        Action a;
        experience += chooser.experience(p.target.find("V2"), p.target.find("D8"), rng, &a);
      }
    }
    return experience;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
  // Mean β over the 100 episodes: β₀ (1 − e^100) / (100 (1 − e)) = β₀ · 0.9 / (100 (1 − 0.1^0.01)) ≈ 0.312.
  EXPECT_NEAR(static_cast<double>(run(7)), 312.0, 50.0);
}

TEST(EeeStepChooser, NoneConsumesNoRandomNumberForBeta)
{
  HousePair p;
  const StateMatching m(p.source, p.target);
  EeeStepChooser chooser(m, Policy(), makeBetaSchedule(TransferVariant::None, m.beta0(), 100));
  Rng a(3), b(3);
  Action act;
  EXPECT_FALSE(chooser.experience(p.target.find("V1"), p.target.find("D1"), a, &act));
  EXPECT_EQ(a.next(), b.next());
  EXPECT_THROW(EeeStepChooser(m, Policy(), makeBetaSchedule(TransferVariant::NoBeta, m.beta0(), 100)),
               ArgumentError);
}
