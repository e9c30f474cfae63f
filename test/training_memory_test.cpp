// The training memory estimate: a run that cannot fit is refused before anything is allocated, with its size.
#include <gtest/gtest.h>

#include <string>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/training_memory.h"

using namespace lifelong_nav;

namespace
{
/// Home, then a forward chain of waypoints W1..Wk, each with a destination on its left: 2k + 1 nodes, k goals.
TopoMap comb(int k)
{
  std::string text = "name: comb\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  std::string parent = "Home";
  for (int i = 1; i <= k; ++i)
  {
    const std::string w = "W" + std::to_string(i);
    text += "  - {name: " + w + ", kind: waypoint, x: " + std::to_string(i) + ", y: 0, parent: " + parent +
            ", branch: forward}\n";
    text += "  - {name: D" + std::to_string(i) + ", kind: destination, x: " + std::to_string(i) +
            ", y: 1, parent: " + w + ", branch: left}\n";
    parent = w;
  }
  return TopoMap::fromYaml(text, "comb");
}

constexpr double k24GB = 24e9;  // the limit these tests assume, whatever this machine has

std::string refusal(const TopoMap& map, const DqnConfig& c)
{
  try
  {
    checkTrainingFits(map, c, 0, k24GB);
  }
  catch (const ArgumentError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TrainingMemory, FollowsTheReplayBufferAndTheNetwork)
{
  const TopoMap map = comb(3);
  DqnConfig c = paperProfile(map);
  const TrainingMemory a = estimateTrainingMemory(map, c);
  c.replay_capacity *= 2;
  const TrainingMemory b = estimateTrainingMemory(map, c);
  EXPECT_DOUBLE_EQ(b.replay, 2 * a.replay);
  EXPECT_DOUBLE_EQ(b.network, a.network);
  c.hidden *= 2;
  EXPECT_GT(estimateTrainingMemory(map, c).network, 2.5 * a.network);  // W2 grows with hidden²
  c.target_update_period = 100;
  EXPECT_GT(estimateTrainingMemory(map, c).network, estimateTrainingMemory(map, paperProfile(map)).network);
}

TEST(TrainingMemory, TheShippedProfilesFitOnTheShippedSizes)
{
  const TopoMap map = comb(50);  // 101 nodes, 50 goals: about the maze's size
  EXPECT_EQ(refusal(map, paperProfile(map)), "");
  EXPECT_EQ(refusal(map, fastProfile(map)), "");
}

TEST(TrainingMemory, ATenThousandNodeMapIsRefusedUpFrontWithTheSizeItWouldNeed)
{
  // 9 999 nodes and 4 999 goals: the fast profile's replay alone would be 64 * |S| * (|G| + 1) transitions.
  const TopoMap map = comb(4999);
  const DqnConfig c = fastProfile(map);
  const TrainingMemory need = estimateTrainingMemory(map, c);
  EXPECT_GT(need.replay, 60e9);
  const std::string msg = refusal(map, c);
  ASSERT_FALSE(msg.empty()) << "a " << need.describe() << " run was not refused";
  EXPECT_NE(msg.find("training map 'comb' (10000 states, 4999 goals) with profile fast"), std::string::npos) << msg;
  EXPECT_NE(msg.find("would need at least " + need.describe() + ", more than the 24.0 GB"), std::string::npos) << msg;
  // The paper profile there: 17 GB of network and Adam plus 7.5 GB of episode log (94 M episodes).
  EXPECT_NE(refusal(map, paperProfile(map)).find("with profile paper"), std::string::npos);
}

TEST(TrainingMemory, AModelLargerThanAModelFileMayBeIsRefused)
{
  const TopoMap map = comb(50);
  DqnConfig c = paperProfile(map);
  c.hidden = 17000;  // W2 alone: 289 M floats, 1.16 GB; the whole run still fits in 24 GB
  const std::string msg = refusal(map, c);
  EXPECT_NE(msg.find("would make a model of 1.2 GB, more than a model file may have"), std::string::npos) << msg;
}
