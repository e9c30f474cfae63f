#include "lifelong_nav/sim/world_file.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace lifelong_nav
{
namespace sim
{
namespace
{
[[noreturn]] void fail(const std::string& source, const std::string& where, const std::string& what)
{
  throw WorldError(source + ": " + (where.empty() ? "" : where + ": ") + what);
}

// A YAML mapping whose keys must all be in `allowed`; a typo silently ignored would leave a wall out.
void checkKeys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& source,
               const std::string& where)
{
  if (!node.IsMap())
    fail(source, where, "expected a mapping");
  for (const auto& kv : node)
  {
    std::string key;
    try
    {
      key = kv.first.as<std::string>();
    }
    catch (const YAML::Exception&)
    {
      fail(source, where, "a key is not a string");
    }
    if (allowed.count(key) == 0)
    {
      std::string list;
      for (const auto& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      fail(source, where, "unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

double number(const YAML::Node& parent, const std::string& key, const std::string& source, const std::string& where,
              bool required, double fallback)
{
  const YAML::Node n = parent[key];
  if (!n)
  {
    if (required)
      fail(source, where, "missing key '" + key + "'");
    return fallback;
  }
  if (!n.IsScalar())
    fail(source, where, "'" + key + "' must be a number");
  double v = 0.0;
  try
  {
    v = n.as<double>();
  }
  catch (const YAML::Exception&)
  {
    fail(source, where, "'" + key + "' is not a number: '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v))
    fail(source, where, "'" + key + "' is not finite");
  return v;
}

std::string text(const YAML::Node& parent, const std::string& key, const std::string& source, const std::string& where)
{
  const YAML::Node n = parent[key];
  if (!n)
    fail(source, where, "missing key '" + key + "'");
  if (!n.IsScalar())
    fail(source, where, "'" + key + "' must be a string");
  return n.Scalar();
}

BoxSpec parseWall(const YAML::Node& n, const std::string& source, const std::string& where)
{
  checkKeys(n, {"x", "y", "length", "thickness", "yaw"}, source, where);
  BoxSpec b;
  b.x = number(n, "x", source, where, true, 0.0);
  b.y = number(n, "y", source, where, true, 0.0);
  b.size_x = number(n, "length", source, where, true, 0.0);
  b.size_y = number(n, "thickness", source, where, true, 0.0);
  b.yaw = number(n, "yaw", source, where, false, 0.0);
  if (b.size_x <= 0.0)
    fail(source, where, "'length' must be > 0");
  if (b.size_y <= 0.0)
    fail(source, where, "'thickness' must be > 0");
  return b;
}

BoxSpec parseObstacle(const YAML::Node& n, const std::string& source, const std::string& where)
{
  checkKeys(n, {"name", "x", "y", "size_x", "size_y", "yaw"}, source, where);
  BoxSpec b;
  b.name = text(n, "name", source, where);
  b.x = number(n, "x", source, where, true, 0.0);
  b.y = number(n, "y", source, where, true, 0.0);
  b.size_x = number(n, "size_x", source, where, true, 0.0);
  b.size_y = number(n, "size_y", source, where, true, 0.0);
  b.yaw = number(n, "yaw", source, where, false, 0.0);
  validateObstacle(b, source + ": " + where);
  return b;
}

WorldSpec parse(const YAML::Node& root, const std::string& source)
{
  if (!root || root.IsNull())
    fail(source, "", "empty world file");
  checkKeys(root, {"frame_id", "robot", "walls", "obstacles"}, source, "");
  WorldSpec w;
  w.source = source;
  if (root["frame_id"])
  {
    w.frame_id = text(root, "frame_id", source, "");
    if (w.frame_id.empty())
      fail(source, "", "'frame_id' is empty");
  }
  if (root["robot"])
  {
    const YAML::Node r = root["robot"];
    checkKeys(r, {"x", "y", "yaw"}, source, "robot");
    w.robot.x = number(r, "x", source, "robot", true, 0.0);
    w.robot.y = number(r, "y", source, "robot", true, 0.0);
    w.robot.yaw = number(r, "yaw", source, "robot", false, 0.0);
  }
  for (const char* list : {"walls", "obstacles"})
  {
    const YAML::Node items = root[list];
    if (!items || items.IsNull())
      continue;
    if (!items.IsSequence())
      fail(source, list, "expected a list");
    for (size_t i = 0; i < items.size(); ++i)
    {
      const std::string where = std::string(list) + "[" + std::to_string(i) + "]";
      if (std::string(list) == "walls")
        w.walls.push_back(parseWall(items[i], source, where));
      else
        w.obstacles.push_back(parseObstacle(items[i], source, where));
    }
  }
  std::set<std::string> names;
  for (const auto& o : w.obstacles)
    if (!names.insert(o.name).second)
      fail(source, "obstacles", "duplicate obstacle name '" + o.name + "'");
  return w;
}
}  // namespace

void validateObstacle(const BoxSpec& b, const std::string& context)
{
  if (b.name.empty())
    throw WorldError(context + ": obstacle name is empty");
  for (char c : b.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      throw WorldError(context + ": obstacle name '" + b.name + "' must match [A-Za-z0-9_]+");
  if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.yaw))
    throw WorldError(context + ": obstacle '" + b.name + "' has a non-finite pose");
  if (!std::isfinite(b.size_x) || !std::isfinite(b.size_y) || b.size_x <= 0.0 || b.size_y <= 0.0)
    throw WorldError(context + ": obstacle '" + b.name + "' sizes must be finite and > 0");
}

WorldSpec parseWorldYaml(const std::string& text, const std::string& source)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    fail(source, "", std::string("not valid YAML: ") + e.what());
  }
  try
  {
    return parse(root, source);
  }
  catch (const YAML::Exception& e)
  {
    // Structural surprises yaml-cpp detects itself (e.g. indexing a scalar) still name the file.
    fail(source, "", std::string("malformed world: ") + e.what());
  }
}

WorldSpec loadWorldFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw WorldError(path + ": cannot open world file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseWorldYaml(ss.str(), path);
}
}  // namespace sim
}  // namespace lifelong_nav
