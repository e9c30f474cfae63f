// train / evaluate as a user runs them: JSON as the last stdout line, exit 2 with one message on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

using namespace std::string_literals;

namespace
{
const std::string kDir = std::string(LN_SOURCE_DIR) + "/test/fixtures/dqn/";

struct CommandResult
{
  int code = -1;
  std::string out, err;
  std::string lastLine() const
  {
    std::string s = out;
    while (!s.empty() && s.back() == '\n')
      s.pop_back();
    const size_t nl = s.rfind('\n');
    return nl == std::string::npos ? s : s.substr(nl + 1);
  }
};

CommandResult run(const std::string& cmd)
{
  const std::string errfile = "/tmp/ln_cli_test_err_" + std::to_string(::getpid());
  CommandResult r;
  FILE* p = ::popen((cmd + " 2>" + errfile).c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0)
    r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errfile);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  std::remove(errfile.c_str());
  return r;
}

bool hasKey(const std::string& json, const std::string& key)
{
  return json.find("\"" + key + "\":") != std::string::npos;
}

const std::string kTrain = LN_TRAIN_BIN;
const std::string kEval = LN_EVALUATE_BIN;
}  // namespace

TEST(Cli, ExploreSafeIsReportedAndChecked)
{
  const std::string model = "/tmp/ln_cli_test_safe_" + std::to_string(::getpid()) + ".model";
  const CommandResult on =
      run(kTrain + " --map " + kDir + "tiny.yaml --episodes 50 --seed 1 --explore-safe 1 --out " + model + " --quiet");
  ASSERT_EQ(on.code, 0) << on.err;
  EXPECT_NE(on.lastLine().find("\"explore_safe\":true"), std::string::npos) << on.lastLine();
  const CommandResult bad = run(kTrain + " --map " + kDir + "tiny.yaml --explore-safe 2 --out " + model);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("explore-safe"), std::string::npos) << bad.err;
  std::remove(model.c_str());
}

TEST(Cli, TrainThenEvaluatePrintJsonLastLine)
{
  const std::string model = "/tmp/ln_cli_test_" + std::to_string(::getpid()) + ".model";
  const std::string log = model + ".csv";
  const CommandResult t =
      run(kTrain + " --map " + kDir + "tiny.yaml --episodes 400 --seed 3 --out " + model + " --log " + log);
  ASSERT_EQ(t.code, 0) << t.err;
  const std::string j = t.lastLine();
  ASSERT_EQ(j.front(), '{');
  for (const char* k : {"test_success_rate", "optimal_path_rate", "pairs", "episodes", "env_steps", "updates", "wall_s",
                        "profile", "seed", "map", "hidden", "failures"})
    EXPECT_TRUE(hasKey(j, k)) << k << " missing in " << j;
  EXPECT_NE(j.find("\"episodes\":400"), std::string::npos);
  EXPECT_NE(j.find("\"explore_safe\":false"), std::string::npos) << "the paper profile explores plainly: " << j;
  EXPECT_NE(t.err.find("episode"), std::string::npos) << "progress goes to stderr";
  std::ifstream csv(log);
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit");

  const CommandResult e = run(kEval + " --map " + kDir + "tiny.yaml --model " + model);
  ASSERT_EQ(e.code, 0) << e.err;
  for (const char* k :
       {"test_success_rate", "optimal_path_rate", "pairs", "episodes", "env_steps", "updates", "wall_s"})
    EXPECT_TRUE(hasKey(e.lastLine(), k)) << k;
  EXPECT_NE(e.lastLine().find("\"pairs\":9"), std::string::npos) << e.lastLine();

  // Same model, other map: refused with a message naming both maps.
  const CommandResult f = run(kEval + " --map " + kDir + "other.yaml --model " + model);
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("'tiny'"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("'other'"), std::string::npos) << f.err;

  // Corrupted model: refused.
  {
    std::fstream m(model, std::ios::in | std::ios::out | std::ios::binary);
    m.seekp(-3, std::ios::end);
    m.put('\x7f');
  }
  const CommandResult c = run(kEval + " --map " + kDir + "tiny.yaml --model " + model);
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("corrupted"), std::string::npos) << c.err;
  std::remove(model.c_str());
  std::remove(log.c_str());
}

TEST(Cli, BadArgumentsExitTwoWithOneMessage)
{
  const std::string map = kDir + "tiny.yaml";
  const std::string cases[] = {
      kTrain,
      kTrain + " --map " + map,
      kTrain + " --map /nonexistent.yaml --out /tmp/x.model",
      kTrain + " --map " + map + " --out /tmp/x.model --profile turbo",
      kTrain + " --map " + map + " --out /tmp/x.model --episodes ten",
      kTrain + " --map " + map + " --out /tmp/x.model --episodes 0",
      kTrain + " --map " + map + " --out /tmp/x.model --frobnicate 1",
      kTrain + " --map " + map + " --out /nonexistent_dir_ln/x.model --episodes 5",
      kEval + " --map " + map,
      kEval + " --map " + map + " --model /nonexistent.model",
      kEval + " --map " + kDir + "../maps/bad_cycle.yaml --model /nonexistent.model",
  };
  for (const std::string& c : cases)
  {
    const CommandResult r = run(c);
    EXPECT_EQ(r.code, 2) << c << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << c;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c << "\n" << r.err;
  }
}

TEST(Cli, TrainSaysWhichRecipeItUsedAndReadsAUsersRecipeFile)
{
  const std::string stem = "/tmp/ln_cli_test_recipe_" + std::to_string(::getpid());
  const CommandResult fast =
      run(kTrain + " --map " + kDir + "tiny.yaml --profile fast --episodes 30 --seed 1 --out " + stem + ".model");
  ASSERT_EQ(fast.code, 0) << fast.err;
  EXPECT_NE(fast.err.find("train: profile fast: recipe fast (8 states; fewer than 200)"), std::string::npos)
      << fast.err;
  EXPECT_EQ(fast.lastLine().find("recipe:"), std::string::npos) << "a small map's config is described as before";
  std::ofstream(stem + ".yaml") << "name: mine\nbase: paper\nhidden: 12\n";
  const CommandResult mine =
      run(kTrain + " --map " + kDir + "tiny.yaml --profile " + stem + ".yaml --episodes 30 --out " + stem + ".model");
  ASSERT_EQ(mine.code, 0) << mine.err;
  EXPECT_NE(mine.lastLine().find("\"profile\":\"mine\""), std::string::npos) << mine.lastLine();
  EXPECT_NE(mine.lastLine().find("\"hidden\":12"), std::string::npos) << mine.lastLine();
  EXPECT_NE(mine.lastLine().find(",recipe:" + stem + ".yaml"), std::string::npos) << mine.lastLine();
  std::ofstream(stem + ".yaml") << "name: mine\nbase: paper\nvalue-cap: 1\n";
  const CommandResult bad =
      run(kTrain + " --map " + kDir + "tiny.yaml --profile " + stem + ".yaml --out " + stem + ".model");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find(stem + ".yaml: unknown key 'value-cap'"), std::string::npos) << bad.err;
  std::remove((stem + ".yaml").c_str());
  std::remove((stem + ".model").c_str());
}
