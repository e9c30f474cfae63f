// World-file loading (docs/world_format.md): the valid fixtures load, every malformed one is refused with a message
// that names the file and the key at fault.
#include <gtest/gtest.h>

#include <string>

#include "lifelong_nav/sim/world.h"
#include "lifelong_nav/sim/world_file.h"

using lifelong_nav::WorldError;
using namespace lifelong_nav::sim;

namespace
{
std::string fixture(const std::string& name)
{
  return std::string(LN_SOURCE_DIR) + "/test/fixtures/worlds/" + name;
}

// The WorldError message for a file, or "" if it loaded.
std::string errorOf(const std::string& path)
{
  try
  {
    loadWorldFile(path);
  }
  catch (const WorldError& e)
  {
    return e.what();
  }
  return "";
}

void expectRefused(const std::string& name, const std::string& needle)
{
  const std::string path = fixture("invalid/" + name);
  const std::string msg = errorOf(path);
  ASSERT_FALSE(msg.empty()) << name << " was accepted";
  EXPECT_NE(msg.find(path), std::string::npos) << "message does not name the file: " << msg;
  EXPECT_NE(msg.find(needle), std::string::npos) << "message does not mention '" << needle << "': " << msg;
}
}  // namespace

TEST(WorldFile, LoadsTheFixtures)
{
  const WorldSpec room = loadWorldFile(fixture("empty_room.yaml"));
  EXPECT_EQ(room.frame_id, "map");
  ASSERT_EQ(room.walls.size(), 4u);
  EXPECT_DOUBLE_EQ(room.walls[0].size_x, 6.1);
  EXPECT_DOUBLE_EQ(room.walls[0].size_y, 0.1);
  EXPECT_DOUBLE_EQ(room.walls[2].yaw, 1.5707963267948966);

  const WorldSpec ahead = loadWorldFile(fixture("wall_ahead.yaml"));
  ASSERT_EQ(ahead.obstacles.size(), 1u);
  EXPECT_EQ(ahead.obstacles[0].name, "crate");
  EXPECT_DOUBLE_EQ(ahead.obstacles[0].yaw, 0.3);

  const WorldSpec open = loadWorldFile(fixture("open_field.yaml"));
  EXPECT_TRUE(open.walls.empty());
  EXPECT_TRUE(open.obstacles.empty());
}

TEST(WorldFile, RefusesUnknownKeysNamingThem)
{
  expectRefused("unknown_top_key.yaml", "'wals'");
  expectRefused("unknown_wall_key.yaml", "'hieght'");
  expectRefused("unknown_wall_key.yaml", "walls[0]");
}

TEST(WorldFile, RefusesBadValues)
{
  expectRefused("missing_length.yaml", "'length'");
  expectRefused("nan_coordinate.yaml", "'x'");
  expectRefused("non_numeric.yaml", "'x'");
  expectRefused("negative_length.yaml", "'length'");
  expectRefused("duplicate_obstacle.yaml", "'box'");
  expectRefused("bad_obstacle_name.yaml", "a box");
  expectRefused("robot_not_mapping.yaml", "robot");
  expectRefused("walls_not_list.yaml", "walls");
}

TEST(WorldFile, RefusesNonWorlds)
{
  expectRefused("not_yaml.yaml", "YAML");
  expectRefused("empty.yaml", "empty");
  expectRefused("top_list.yaml", "mapping");
  const std::string missing = fixture("no_such_world.yaml");
  EXPECT_NE(errorOf(missing).find(missing), std::string::npos);
}

TEST(WorldFile, RefusesASpawnInsideAWall)
{
  const WorldSpec spec = loadWorldFile(fixture("invalid/spawn_in_wall.yaml"));
  try
  {
    World world(spec);
    FAIL() << "spawn inside a wall was accepted";
  }
  catch (const WorldError& e)
  {
    EXPECT_NE(std::string(e.what()).find("spawn_in_wall.yaml"), std::string::npos) << e.what();
  }
}
