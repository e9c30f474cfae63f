// The world file loader (docs/world_format.md). Value rules (numbers, names, keys) are the map loader's too
// (yaml_rules.h); the physics bound below is the simulator's own.
#include "lifelong_nav/sim/world_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "lifelong_nav/file_io.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/yaml_rules.h"

namespace lifelong_nav
{
namespace sim
{
namespace
{
using yaml::Where;

std::string shortNumber(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// A number of the world: yaml_rules' number, and one the physics can hold. Absent: `fallback` unless required.
double number(const YAML::Node& parent, const std::string& key, const Where& where, bool required, double fallback)
{
  const YAML::Node n = parent[key];
  if (!n)
  {
    if (required)
      where.fail("missing key '" + key + "'");
    return fallback;
  }
  const double v = yaml::number(n, "'" + key + "'", where);
  const std::string problem = physicsProblem(v, "'" + key + "'");
  if (!problem.empty())
    where.fail(problem);
  return v;
}

double size(const YAML::Node& parent, const std::string& key, const Where& where)
{
  const double v = number(parent, key, where, true, 0.0);
  if (v <= 0.0)
    where.fail("'" + key + "' must be > 0, got " + shortNumber(v));
  if (v < kMinPhysicsSize)
    where.fail("'" + key + "' = " + shortNumber(v) + " m is smaller than the " + shortNumber(kMinPhysicsSize) +
               " m the simulator resolves");
  return v;
}

BoxSpec parseWall(const YAML::Node& n, const Where& where)
{
  yaml::checkKeys(n, {"x", "y", "length", "thickness", "yaw"}, where);
  BoxSpec b;
  b.x = number(n, "x", where, true, 0.0);
  b.y = number(n, "y", where, true, 0.0);
  b.size_x = size(n, "length", where);
  b.size_y = size(n, "thickness", where);
  b.yaw = number(n, "yaw", where, false, 0.0);
  return b;
}

BoxSpec parseObstacle(const YAML::Node& n, const Where& where)
{
  yaml::checkKeys(n, {"name", "x", "y", "size_x", "size_y", "yaw"}, where);
  BoxSpec b;
  if (!n["name"])
    where.fail("missing key 'name'");
  b.name = yaml::name(n["name"], "obstacle name", where);
  b.x = number(n, "x", where, true, 0.0);
  b.y = number(n, "y", where, true, 0.0);
  b.size_x = size(n, "size_x", where);
  b.size_y = size(n, "size_y", where);
  b.yaw = number(n, "yaw", where, false, 0.0);
  validateObstacle(b, where.prefix());
  return b;
}

void parseRobot(const YAML::Node& r, const Where& where, Pose2D& pose)
{
  yaml::checkKeys(r, {"x", "y", "yaw"}, where);
  pose.x = number(r, "x", where, true, 0.0);
  pose.y = number(r, "y", where, true, 0.0);
  pose.yaw = number(r, "yaw", where, false, 0.0);
}

WorldSpec parse(const YAML::Node& root, const Where& file, const std::string& source)
{
  if (!root || root.IsNull())
    file.fail("empty world file");
  yaml::checkKeys(root, {"frame_id", "robot", "walls", "obstacles"}, file);
  WorldSpec w;
  w.source = source;
  if (root["frame_id"])
    w.frame_id = yaml::string(root["frame_id"], "'frame_id'", file, kMaxNameLength);
  if (root["robot"])
    parseRobot(root["robot"], file / "robot", w.robot);
  for (const char* list : {"walls", "obstacles"})
  {
    const YAML::Node items = root[list];
    if (!items)
      continue;
    if (!items.IsSequence())
      (file / list)
          .fail(std::string("is ") + (items.IsNull() ? "null" : "not a list") +
                "; a list is expected (write [] for none)");
    for (size_t i = 0; i < items.size(); ++i)
    {
      const Where where = file / (std::string(list) + "[" + std::to_string(i) + "]");
      if (std::string(list) == "walls")
        w.walls.push_back(parseWall(items[i], where));
      else
        w.obstacles.push_back(parseObstacle(items[i], where));
    }
  }
  std::set<std::string> names;
  for (const auto& o : w.obstacles)
    if (!names.insert(o.name).second)
      (file / "obstacles").fail("duplicate obstacle name " + quoted(o.name));
  return w;
}
}  // namespace

bool physicsCanHold(double v)
{
  return std::isfinite(v) && std::fabs(v) <= kMaxPhysicsMagnitude;
}

std::string physicsProblem(double v, const std::string& label)
{
  if (physicsCanHold(v))
    return "";
  if (!std::isfinite(v))
    return label + " is not finite";
  return label + " = " + shortNumber(v) +
         " is beyond what the simulator can hold (|value| <= " + shortNumber(kMaxPhysicsMagnitude) +
         " m or rad; Bullet computes in single precision)";
}

void validatePose(const Pose2D& pose, const std::string& context)
{
  for (const auto& [label, v] : {std::pair<const char*, double>{"'x'", pose.x}, {"'y'", pose.y}, {"'yaw'", pose.yaw}})
  {
    const std::string problem = physicsProblem(v, label);
    if (!problem.empty())
      throw WorldError(context + ": " + problem);
  }
}

void validateObstacle(const BoxSpec& b, const std::string& context)
{
  if (!isValidName(b.name))
    throw WorldError(context + ": obstacle name " + quoted(b.name) + " must match [A-Za-z0-9_]+ (1 to " +
                     std::to_string(kMaxNameLength) + " characters)");
  const std::string who = context + ": obstacle " + quoted(b.name);
  validatePose({b.x, b.y, b.yaw}, who);
  for (const auto& [label, v] : {std::pair<const char*, double>{"'size_x'", b.size_x}, {"'size_y'", b.size_y}})
  {
    const std::string problem = physicsProblem(v, label);
    if (!problem.empty())
      throw WorldError(who + ": " + problem);
    if (v < kMinPhysicsSize)
      throw WorldError(who + ": sizes must be finite and at least " + shortNumber(kMinPhysicsSize) + " m, " + label +
                       " is " + shortNumber(v));
  }
}

WorldSpec parseWorldYaml(const std::string& text, const std::string& source)
{
  const Where file(printable(source, 4096), &yaml::throwAs<WorldError>);
  const YAML::Node root = yaml::parseDocument(text, file);
  try
  {
    return parse(root, file, source);
  }
  catch (const YAML::Exception& e)
  {
    // Structural surprises yaml-cpp detects itself (e.g. indexing a scalar) still name the file.
    file.fail("malformed world: " + printable(e.msg));
  }
}

WorldSpec loadWorldFile(const std::string& path)
{
  return parseWorldYaml(readInputFile<WorldError>(path, "world file", kMaxWorldFileBytes), path);
}
}  // namespace sim
}  // namespace lifelong_nav
