// The transfer run on top of the DQN trainer, its metrics, warm start, and the `transfer` tool's contract.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lifelong_nav/map_edit.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/transfer_trainer.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

Mlp randomNetwork(const TopoMap& map, int hidden, uint64_t seed)
{
  MlpShape s;
  s.inputs = map.numStates() + map.numGoals();
  s.hidden = hidden;
  Mlp net(s);
  Rng rng(seed);
  net.initialize(rng);
  return net;
}

DqnConfig smallConfig(const TopoMap& map, int episodes, int eval_every = 0)
{
  DqnConfig c = paperProfile(map);
  c.episodes = episodes;
  c.eval_every = eval_every;
  return c;
}

struct CmdResult
{
  int status = -1;
  std::string out, err;
};

CmdResult run(const std::string& args)
{
  static int k = 0;
  const std::string err_path = testing::TempDir() + "/transfer_cli_err" + std::to_string(k++);
  CmdResult r;
  FILE* p = popen((args + " 2>" + err_path).c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0)
    r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

std::string lastLine(const std::string& s)
{
  std::string t = s;
  while (!t.empty() && t.back() == '\n')
    t.pop_back();
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}
}  // namespace

TEST(TransferMetrics, ByHand)
{
  EXPECT_DOUBLE_EQ(jumpstart({ 1, 0, 1, 1 }, 100), 0.75);
  EXPECT_DOUBLE_EQ(jumpstart({ 1, 0, 1, 1, 0, 0 }, 2), 0.5);
  EXPECT_EQ(jumpstart({}, 100), -1.0);
  EXPECT_EQ(timeToThreshold({ 1, 1, 0, 0, 0, 0 }, 0.5, 4), 4);
  EXPECT_EQ(timeToThreshold({ 1, 0, 0, 0, 1, 1 }, 0.5, 4), 6);  // a full window is needed
  EXPECT_EQ(timeToThreshold({ 0, 0, 0, 0 }, 0.5, 4), -1);
  std::vector<int> s(101, 0);  // 42 of 100 at episode 100, 43 of 100 at episode 101
  for (int k = 1; k <= 42; ++k)
    s[k] = 1;
  s[100] = 1;
  EXPECT_EQ(timeToThreshold(s), 101);
  std::vector<EvalRecord> ev(3);
  ev[0].episode = 0;
  ev[1].episode = 100;
  ev[1].test_success_rate = 0.99;
  ev[2].episode = 200;
  ev[2].test_success_rate = 1.0;
  EXPECT_EQ(timeToConverge(ev), 200);
  ev.pop_back();
  EXPECT_EQ(timeToConverge(ev), -1);
}

TEST(SourceGreedyPolicy, RefusesANetworkOfAnotherMap)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  EXPECT_THROW(greedyPolicy(house, randomNetwork(obstacle, 8, 1)), ModelError);
  EXPECT_NO_THROW(greedyPolicy(house, randomNetwork(house, 8, 1)));
}

TEST(WarmStart, CopiesAGraphMapsOutputLayerWhereTheSlotsMeanTheSameMoves)
{
  // house_loop without the hall X1-X4 (docs/lifelong.md): every slot leads where it did except at X1 and X4.
  const TopoMap loop = TopoMap::load(kMaps + "house_loop.yaml");
  const TopoMap cut = TopoMap::fromYaml(mapYamlWithout(loop, { edgeNamed(loop, "X1", "X4") }, ""), "cut");
  const StateMatching m(loop, cut);
  EXPECT_DOUBLE_EQ(sameSlotLayout(loop, cut, m), 16.0 / 18.0);
  EXPECT_DOUBLE_EQ(sameSlotLayout(loop, loop, StateMatching(loop, loop)), 1.0);
  const Mlp src = randomNetwork(loop, 6, 3);
  Rng rng(9);
  const Mlp t = warmStartNetwork(loop, src, cut, m, rng);
  EXPECT_TRUE(std::equal(src.params().begin() + static_cast<long>(src.layout().b1), src.params().end(),
                         t.params().begin() + static_cast<long>(t.layout().b1)))
      << "the hidden and the output layers are the source's";
  // A tree map's actions (left, right, forward, backward) are not a graph map's slots: no output layer from there.
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  EXPECT_EQ(sameSlotLayout(house, loop, StateMatching(house, loop)), 0.0);
  const Mlp tree_src = randomNetwork(house, 6, 3);
  Rng rng2(9);
  const Mlp t2 = warmStartNetwork(house, tree_src, loop, StateMatching(house, loop), rng2);
  EXPECT_FALSE(std::equal(tree_src.params().begin() + static_cast<long>(tree_src.layout().w3),
                          tree_src.params().begin() + static_cast<long>(tree_src.layout().w3) + 6,
                          t2.params().begin() + static_cast<long>(t2.layout().w3)));
}

TEST(WarmStart, CopiesSharedColumnsAndDeeperLayers)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  const Mlp src = randomNetwork(house, 6, 3);
  const StateMatching m(house, obstacle);
  Rng rng(9);
  const Mlp t = warmStartNetwork(house, src, obstacle, m, rng);
  ASSERT_EQ(t.shape().inputs, 19 + 8);
  ASSERT_EQ(t.shape().hidden, 6);
  const size_t h = 6;
  auto col = [&](const Mlp& n, int j) {
    return std::vector<float>(n.params().begin() + static_cast<long>(n.layout().w1 + j * h),
                              n.params().begin() + static_cast<long>(n.layout().w1 + (j + 1) * h));
  };
  EXPECT_EQ(col(t, obstacle.find("V2")), col(src, house.find("V2")));
  EXPECT_EQ(col(t, obstacle.unknownState()), col(src, house.unknownState()));
  EXPECT_EQ(col(t, obstacle.numStates() + obstacle.goalIndex(obstacle.find("D8"))),
            col(src, house.numStates() + house.goalIndex(house.find("D8"))));
  EXPECT_NE(col(t, obstacle.find("X1")), col(src, house.find("V2")));
  EXPECT_TRUE(std::equal(src.params().begin() + static_cast<long>(src.layout().b1), src.params().end(),
                         t.params().begin() + static_cast<long>(t.layout().b1)));
}

TEST(TransferTrainer, LogsBetaAndChoicesPerEpisodeAndIsDeterministic)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  const Mlp src = randomNetwork(house, 48, 5);
  TransferConfig tc;
  tc.variant = TransferVariant::BetaDecay;
  TransferTrainer a(house, src, obstacle, smallConfig(obstacle, 120, 50), tc, 11);
  EXPECT_DOUBLE_EQ(a.beta0(), 15.0 / 19.0);
  EXPECT_EQ(a.targetConfig().hidden, paperHiddenSize(obstacle));
  const TransferResult ra = a.run();
  ASSERT_EQ(ra.log.size(), 120u);
  EXPECT_DOUBLE_EQ(ra.log.front().beta, 15.0 / 19.0);
  EXPECT_NEAR(ra.log.back().beta, a.schedule().value(119), 1e-12);
  EXPECT_GT(ra.choices.experience, 0);
  for (const EpisodeRecord& r : ra.log)
    EXPECT_LE(r.hook_steps + r.random_steps, r.steps);
  EXPECT_EQ(ra.choices.total(), ra.train.env_steps);
  ASSERT_EQ(ra.evals.size(), 4u);  // 0, 50, 100, 120
  EXPECT_EQ(ra.evals[0].episode, 0);
  EXPECT_EQ(ra.evals[3].episode, 120);

  TransferTrainer b(house, src, obstacle, smallConfig(obstacle, 120, 50), tc, 11);
  const TransferResult rb = b.run();
  for (size_t k = 0; k < ra.log.size(); ++k)
  {
    EXPECT_EQ(ra.log[k].reward, rb.log[k].reward) << k;
    EXPECT_EQ(ra.log[k].hook_steps, rb.log[k].hook_steps) << k;
  }
  const auto& pa = a.agent().network().params();
  const auto& pb = b.agent().network().params();
  ASSERT_EQ(pa.size(), pb.size());
  // Same trajectory, bit-identical weights.
  int diff = 0, nan = 0;
  for (size_t k = 0; k < pa.size(); ++k)
  {
    nan += std::isnan(pa[k]);
    if (pa[k] != pb[k] && diff++ < 5)
      ADD_FAILURE() << "param " << k << ": " << pa[k] << " vs " << pb[k];
  }
  EXPECT_EQ(diff, 0);
  EXPECT_EQ(nan, 0);
}

TEST(TransferTrainer, NoneIsPlainTrainingWithTheSameSeed)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  TransferConfig tc;
  tc.variant = TransferVariant::None;
  TransferTrainer t(house, randomNetwork(house, 48, 5), obstacle, smallConfig(obstacle, 60), tc, 4);
  const TransferResult r = t.run();
  EXPECT_EQ(r.choices.experience, 0);

  const NavMdp mdp(obstacle);
  DqnAgent agent(mdp, smallConfig(obstacle, 60), 4);
  Trainer plain(mdp, agent, 4);
  const TrainingRun p = plain.run();
  ASSERT_EQ(p.episodes_log.size(), r.log.size());
  for (size_t k = 0; k < r.log.size(); ++k)
    EXPECT_EQ(p.episodes_log[k].reward, r.log[k].reward) << k;
  for (size_t k = 0; k < agent.network().params().size(); ++k)
    ASSERT_EQ(agent.network().params()[k], t.agent().network().params()[k]) << k;
}

TEST(TransferTrainer, NoBetaFollowsTheSourceWhereverItApplies)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  TransferConfig tc;
  tc.variant = TransferVariant::NoBeta;
  TransferTrainer t(house, randomNetwork(house, 48, 5), obstacle, smallConfig(obstacle, 50), tc, 2);
  const TransferResult r = t.run();
  for (const EpisodeRecord& e : r.log)
    EXPECT_EQ(e.beta, 1.0);
  // Every step from a shared state takes the source action; X1..X4 are the only states that are not shared.
  EXPECT_GT(r.choices.experience, r.choices.exploration + r.choices.exploitation);
}

TEST(TransferTrainer, RefusesMapsWithNothingInCommon)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap other = TopoMap::fromYaml(
      "name: other\nnodes:\n  - {name: Start, kind: home, x: 0, y: 0}\n"
      "  - {name: A, kind: destination, x: 1, y: 0, parent: Start, branch: forward}\n",
      "other.yaml");
  TransferConfig tc;
  EXPECT_THROW(TransferTrainer(house, randomNetwork(house, 8, 1), other, smallConfig(other, 10), tc, 0), MapError);
}

// ---- the `transfer` tool -------------------------------------------------------------------------------------

class TransferCli : public testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    dir_ = testing::TempDir() + "/transfer_cli";
    std::system(("mkdir -p " + dir_).c_str());
    const CmdResult r = run(std::string(LN_TRAIN_BIN) + " --map " + kMaps + "house.yaml --episodes 30 --seed 1 --quiet --out " +
                      dir_ + "/house.model");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static std::string dir_;
  std::string base() const
  {
    return std::string(LN_TRANSFER_BIN) + " --source-map " + kMaps + "house.yaml --source-model " + dir_ +
           "/house.model --map " + kMaps + "house_obstacle.yaml --quiet";
  }
};
std::string TransferCli::dir_;

TEST_F(TransferCli, PrintsTheMetricsAsOneJsonLine)
{
  const CmdResult r = run(base() + " --variant beta-decay --episodes 150 --eval-every 50 --seed 3 --out " + dir_ +
                    "/t.model --log " + dir_ + "/t.csv --curve " + dir_ + "/t_eval.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string j = lastLine(r.out);
  for (const char* key : { "\"test_success_rate\":", "\"optimal_path_rate\":", "\"pairs\":64", "\"episodes\":150",
                           "\"env_steps\":", "\"updates\":", "\"wall_s\":", "\"beta0\":0.7894736842",
                           "\"jumpstart\":", "\"time_to_threshold\":", "\"time_to_converge\":",
                           "\"curve\":[{\"episode\":0,", "\"variant\":\"beta-decay\"" })
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
  std::ifstream csv(dir_ + "/t.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit");
  std::ifstream model(dir_ + "/t.model");
  EXPECT_TRUE(model.good());
}

// One resolution of a configuration: transfer `--variant none` is training from scratch, so with the same profile,
// options and seed it must write the same network as `train`, bit for bit (docs/profiles.md).
TEST_F(TransferCli, NoneIsTrainWithTheSameProfileBitForBit)
{
  for (const char* profile : { "fast", "paper" })
  {
    const std::string p(profile);
    const CmdResult tr = run(std::string(LN_TRAIN_BIN) + " --map " + kMaps + "house_obstacle.yaml --profile " + p +
                             " --episodes 300 --seed 5 --quiet --out " + dir_ + "/train_" + p + ".model");
    ASSERT_EQ(tr.status, 0) << tr.err;
    const CmdResult tf = run(base() + " --variant none --profile " + p + " --episodes 300 --seed 5 --out " + dir_ +
                             "/none_" + p + ".model");
    ASSERT_EQ(tf.status, 0) << tf.err;
    const Model a = loadModel(dir_ + "/train_" + p + ".model");
    const Model b = loadModel(dir_ + "/none_" + p + ".model");
    EXPECT_EQ(a.info.config, b.info.config) << p;
    EXPECT_EQ(a.info.episodes, b.info.episodes) << p;
    EXPECT_EQ(a.info.env_steps, b.info.env_steps) << p;
    ASSERT_EQ(a.network.params().size(), b.network.params().size());
    EXPECT_TRUE(std::equal(a.network.params().begin(), a.network.params().end(), b.network.params().begin())) << p;
  }
}

TEST_F(TransferCli, NeverReachedIsNull)
{
  // 20 episodes: no full 100-episode window, and an almost untrained network cannot pass every test pair.
  const CmdResult r = run(base() + " --variant none --episodes 20 --seed 3 --out " + dir_ + "/n.model");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string j = lastLine(r.out);
  EXPECT_NE(j.find("\"time_to_threshold\":null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"time_to_converge\":null"), std::string::npos) << j;
}

TEST_F(TransferCli, RefusesAModelThatDoesNotFitTheSourceMap)
{
  const CmdResult r = run(std::string(LN_TRANSFER_BIN) + " --source-map " + kMaps + "house_obstacle.yaml --source-model " +
                    dir_ + "/house.model --map " + kMaps + "house_obstacle.yaml --variant beta-decay --out " + dir_ +
                    "/x.model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("house.model"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(TransferCli, RefusesATargetWithNoStateInCommon)
{
  const std::string other = dir_ + "/other.yaml";
  std::ofstream(other) << "name: other\nnodes:\n  - {name: Start, kind: home, x: 0, y: 0}\n"
                          "  - {name: A, kind: destination, x: 1, y: 0, parent: Start, branch: forward}\n"
                          "  - {name: B, kind: destination, x: 0, y: 1, parent: Start, branch: left}\n";
  const CmdResult r = run(std::string(LN_TRANSFER_BIN) + " --source-map " + kMaps + "house.yaml --source-model " + dir_ +
                    "/house.model --map " + other + " --variant beta-decay --out " + dir_ + "/x.model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no state in common"), std::string::npos) << r.err;
}

TEST_F(TransferCli, RefusesBadArguments)
{
  EXPECT_EQ(run(base() + " --variant sometimes --out " + dir_ + "/x.model").status, 2);
  EXPECT_EQ(run(base() + " --variant none").status, 2);  // no --out
  EXPECT_EQ(run(base() + " --variant none --episodes 0 --out " + dir_ + "/x.model").status, 2);
  const CmdResult r = run(base() + " --variant none --bogus 1 --out " + dir_ + "/x.model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  EXPECT_EQ(run(std::string(LN_TRANSFER_BIN) + " --source-map /nonexistent.yaml --source-model x --map " + kMaps +
                "house.yaml --variant none --out " + dir_ + "/x.model")
                .status,
            2);
}

TEST(TransferTrainer, EpsilonFromBetaAndWarmStartOptions)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  TransferConfig tc;
  tc.warm_start = true;
  tc.epsilon_from_beta = true;
  const Mlp src = randomNetwork(house, 48, 5);
  TransferTrainer t(house, src, obstacle, smallConfig(obstacle, 10), tc, 1);
  EXPECT_NEAR(t.targetConfig().epsilon_initial, 4.0 / 19.0, 1e-12);
  EXPECT_NEAR(t.targetConfig().epsilon_min, 0.4 / 19.0, 1e-12);
  EXPECT_EQ(t.targetConfig().hidden, 48);  // the source's, for the warm start
  // A warm network acts like the source at a shared (state, goal) before any training.
  const Policy source = greedyPolicy(house, src);
  EXPECT_EQ(t.agent().greedy(obstacle.find("V3"), obstacle.find("D4")), source(house.find("V3"), house.find("D4")));
}

TEST(TransferTrainer, Beta0FromTheSourceSuccessSetsBetaAndEpsilon)
{
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const TopoMap obstacle = TopoMap::load(kMaps + "house_obstacle.yaml");
  const Mlp src = randomNetwork(house, 48, 5);
  TransferConfig tc;
  tc.beta0_from_source_success = true;
  tc.epsilon_from_beta = true;
  TransferTrainer t(house, src, obstacle, smallConfig(obstacle, 10), tc, 1);
  const double expected =
      sourceSuccessOnTarget(obstacle, StateMatching(house, obstacle), greedyPolicy(house, src));
  EXPECT_DOUBLE_EQ(t.beta0(), expected);
  EXPECT_DOUBLE_EQ(t.beta0Names(), 15.0 / 19.0);
  EXPECT_DOUBLE_EQ(t.schedule().value(0), expected);
  EXPECT_NEAR(t.targetConfig().epsilon_initial, std::max(0.05, 1.0 - expected), 1e-12);
  // The BFS oracle of the house, played on house_obstacle: only routes that avoid the blocked V1-V2 edge survive.
  const ShortestPaths d(house);
  const double oracle = sourceSuccessOnTarget(obstacle, StateMatching(house, obstacle), oraclePolicy(d));
  EXPECT_GT(oracle, 0.0);
  EXPECT_LT(oracle, 15.0 / 19.0);
}

TEST_F(TransferCli, Beta0FromOption)
{
  const CmdResult r = run(base() + " --variant beta-decay --episodes 20 --eval-every 0 --beta0-from source-success "
                                   "--seed 3 --out " + dir_ + "/s.model");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string j = lastLine(r.out);
  EXPECT_NE(j.find("\"beta0_from\":\"source-success\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"beta0_names\":0.7894736842"), std::string::npos) << j;
  const CmdResult bad = run(base() + " --variant beta-decay --beta0-from guess --out " + dir_ + "/s.model");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--beta0-from"), std::string::npos) << bad.err;
}
