// World-file loading (docs/world_format.md): the valid fixtures load, every malformed one is refused with a message
// that names the file and the key at fault.
#include <gtest/gtest.h>

#include <cmath>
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

TEST(WorldFile, StrictValuesAsInTheMapLoader)
{
  // docs/world_format.md: duplicate keys, quoted numbers, numeric names, null lists and an empty frame are refused.
  expectRefused("duplicate_key.yaml", "walls[0]: duplicate key 'x'");
  expectRefused("duplicate_top_key.yaml", "duplicate key 'walls'");
  expectRefused("quoted_number.yaml", "walls[0]: 'x' is a string, not a number: '1.0'");
  expectRefused("obstacle_name_number.yaml", "obstacles[0]: obstacle name is a number ('123')");
  expectRefused("empty_frame_id.yaml", "'frame_id' is empty");
  expectRefused("walls_null.yaml", "walls: is null; a list is expected");
  expectRefused("obstacles_empty_value.yaml", "obstacles: is null; a list is expected");
  expectRefused("infinite_yaw.yaml", "walls[0]: 'yaw' is not finite");
  expectRefused("not_utf8.yaml", "not UTF-8 text: byte 0xff at line 2");
}

TEST(WorldFile, RefusesNumbersThePhysicsCannotHold)
{
  // Finite in double, not in Bullet's float (1e39), or with no digit of the pose left (1e300 rad).
  expectRefused("huge_coordinate.yaml", "robot: 'x' = 1e+39 is beyond what the simulator can hold");
  expectRefused("huge_yaw.yaml", "robot: 'yaw' = 1e+300 is beyond what the simulator can hold");
  expectRefused("huge_size.yaml", "obstacles[0]: 'size_x' = 1e+30 is beyond what the simulator can hold");
  expectRefused("tiny_size.yaml", "walls[0]: 'length' = 1e-300 m is smaller than the 0.001 m");
}

TEST(WorldFile, ThePhysicsRuleIsExportedForTheServices)
{
  EXPECT_TRUE(physicsCanHold(0.0));
  EXPECT_TRUE(physicsCanHold(-kMaxPhysicsMagnitude));
  EXPECT_FALSE(physicsCanHold(std::nextafter(kMaxPhysicsMagnitude, 1e9)));
  EXPECT_FALSE(physicsCanHold(1e39));
  EXPECT_FALSE(physicsCanHold(std::nan("")));
  EXPECT_NO_THROW(validatePose({1.0, 2.0, 3.0}, "reset pose"));
  EXPECT_THROW(validatePose({0.0, 0.0, 1e300}, "reset pose"), WorldError);
  BoxSpec huge;
  huge.name = "slab";
  huge.x = 5.0;
  huge.size_x = 1e30;
  huge.size_y = 0.2;
  EXPECT_THROW(validateObstacle(huge, "add obstacle"), WorldError);
  // World::addObstacle (the add_obstacle service) applies the same rule: a 1e30 box that would swallow the robot
  // is refused before Bullet sees it, and the world is unchanged.
  World world(loadWorldFile(fixture("open_field.yaml")));
  try
  {
    world.addObstacle(huge);
    FAIL() << "a 1e30 m obstacle was accepted";
  }
  catch (const WorldError& e)
  {
    EXPECT_NE(std::string(e.what()).find("'size_x' = 1e+30"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(world.obstacleNames().empty());
}

TEST(WorldFile, FoldersAndDevicesAreRefusedByName)
{
  EXPECT_NE(errorOf(fixture("invalid")).find("is a directory, not a world file"), std::string::npos);
  EXPECT_NE(errorOf("/dev/zero").find("/dev/zero: is a character device"), std::string::npos);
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
