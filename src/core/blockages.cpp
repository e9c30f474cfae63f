/// @file blockages.cpp
/// The corridors found blocked and the map that takes them out (blockages.h).
#include "lifelong_nav/blockages.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "lifelong_nav/map_edit.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/yaml_rules.h"

namespace lifelong_nav
{
const char* toString(Blockage::State state)
{
  switch (state)
  {
    case Blockage::State::Relearning:
      return "relearning";
    case Blockage::State::Cut:
      return "cut";
    case Blockage::State::NoDetour:
      return "no detour";
    case Blockage::State::Failed:
      return "failed";
  }
  return "?";
}

Blockages::Blockages(TopoMap base) : base_(std::move(base))
{
}

int Blockages::edgeOf(const Blockage& b) const
{
  return edgeNamed(base_, b.from, b.to);
}

const Blockage& Blockages::add(Blockage b)
{
  const int edge = edgeOf(b);
  for (Blockage& listed : list_)
    if (edgeOf(listed) == edge)
    {
      listed.stamp = b.stamp;
      listed.x = b.x;
      listed.y = b.y;
      listed.yaw = b.yaw;
      listed.range = b.range;
      return listed;
    }
  std::vector<int> cut = cutEdges();
  cut.push_back(edge);
  const std::vector<int> off = cutOffWithout(base_, cut);
  if (off.empty())
  {
    b.state = Blockage::State::Relearning;
    b.message = "relearning the map without " + b.label();
  }
  else
  {
    b.state = Blockage::State::NoDetour;
    std::string names;
    for (size_t i = 0; i < off.size() && i < 8; ++i)
      names += (i ? ", " : "") + base_.stateName(off[i]);
    b.message = "no detour: without " + b.label() + " " + std::to_string(off.size()) +
                " node(s) have no way to Home (" + names + (off.size() > 8 ? ", ..." : "") + ")";
  }
  list_.push_back(std::move(b));
  return list_.back();
}

int Blockages::reopen(const std::string& a, const std::string& b)
{
  if (a.empty() && b.empty())
  {
    const int n = static_cast<int>(list_.size());
    list_.clear();
    return n;
  }
  const int edge = edgeNamed(base_, a, b);
  const auto it = std::find_if(list_.begin(), list_.end(), [&](const Blockage& x) { return edgeOf(x) == edge; });
  if (it == list_.end())
    throw ArgumentError(a + "-" + b + " is not blocked on map " + base_.name());
  list_.erase(it);
  return 1;
}

std::vector<int> Blockages::cutEdges() const
{
  std::vector<int> cut;
  for (const Blockage& b : list_)
    if (b.state == Blockage::State::Relearning || b.state == Blockage::State::Cut)
      cut.push_back(edgeOf(b));
  return cut;
}

std::vector<std::string> Blockages::cutLabels() const
{
  std::vector<std::string> labels;
  for (const Blockage& b : list_)
    if (b.state == Blockage::State::Relearning || b.state == Blockage::State::Cut)
      labels.push_back(b.label());
  return labels;
}

std::string Blockages::targetYaml() const
{
  std::string comment = base_.name() + " as the robot found it (dqn_planner, docs/lifelong.md \"Blocked corridors\")";
  const std::vector<std::string> labels = cutLabels();
  comment += labels.empty() ? ": nothing blocked" : ": blocked";
  for (const std::string& l : labels)
    comment += " " + l;
  comment += "\nmade from " + base_.source();
  return mapYamlWithout(base_, cutEdges(), comment);
}

std::string Blockages::targetFingerprint() const
{
  // Nothing cut: the target is the base itself (a tree map's YAML written by mapYamlWithout is its graph form, another
  // map by fingerprint, and relearning it would serve the same building under another file).
  if (cutEdges().empty())
    return base_.fingerprint();
  return TopoMap::fromYaml(targetYaml(), "blocked map").fingerprint();
}

bool Blockages::wantsRelearn(const std::string& served_fingerprint) const
{
  for (const Blockage& b : list_)
    if (b.state == Blockage::State::Relearning)
      return true;
  return served_fingerprint != targetFingerprint();
}

void Blockages::learned(const std::vector<std::string>& labels)
{
  for (Blockage& b : list_)
    if (b.state == Blockage::State::Relearning && std::find(labels.begin(), labels.end(), b.label()) != labels.end())
    {
      b.state = Blockage::State::Cut;
      b.message = "learned: the served map is cut at " + b.label();
    }
}

void Blockages::failed(const std::vector<std::string>& labels, const std::string& message)
{
  for (Blockage& b : list_)
    if (b.state == Blockage::State::Relearning && std::find(labels.begin(), labels.end(), b.label()) != labels.end())
    {
      b.state = Blockage::State::Failed;
      b.message = "relearning without " + b.label() + " failed: " + message;
    }
}

const Blockage* Blockages::crossed(const TopoMap& map, const std::vector<int>& node_path) const
{
  for (size_t k = 1; k < node_path.size(); ++k)
  {
    const std::string a = map.stateName(node_path[k - 1]), b = map.stateName(node_path[k]);
    for (const Blockage& x : list_)
      if ((x.from == a && x.to == b) || (x.from == b && x.to == a))
        return &x;
  }
  return nullptr;
}
namespace
{
const Blockage::State kStates[] = { Blockage::State::Relearning, Blockage::State::Cut, Blockage::State::NoDetour,
                                    Blockage::State::Failed };

void emitNumber(YAML::Emitter& e, const char* key, double v)
{
  e << YAML::Key << key << YAML::Value;
  if (std::isfinite(v))
    e << v;
  else
    e << YAML::Null;
}

double readNumberOrNull(const YAML::Node& entry, const char* key, const yaml::Where& at)
{
  const YAML::Node v = entry[key];
  if (!v || v.IsNull())
    return std::numeric_limits<double>::quiet_NaN();
  return yaml::number(v, quoted(key), at);
}
}  // namespace

std::string Blockages::toYaml() const
{
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap << YAML::Key << "base" << YAML::Value << YAML::DoubleQuoted << base_.source() << YAML::Key
    << "base_fingerprint" << YAML::Value << YAML::DoubleQuoted << base_.fingerprint() << YAML::Key << "blocked"
    << YAML::Value << YAML::BeginSeq;
  for (const Blockage& b : list_)
  {
    e << YAML::BeginMap << YAML::Key << "from" << YAML::Value << YAML::DoubleQuoted << b.from << YAML::Key << "to"
      << YAML::Value << YAML::DoubleQuoted << b.to << YAML::Key << "state" << YAML::Value << YAML::DoubleQuoted
      << toString(b.state) << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << b.message;
    emitNumber(e, "stamp", b.stamp);
    emitNumber(e, "x", b.x);
    emitNumber(e, "y", b.y);
    emitNumber(e, "yaw", b.yaw);
    emitNumber(e, "range", b.range);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string("# the corridors dqn_planner found blocked (docs/lifelong.md)\n") + e.c_str() + "\n";
}

Blockages Blockages::fromYaml(const std::string& text, const std::string& source)
{
  const yaml::Where file(printable(source, 4096), &yaml::throwAs<MapError>);
  const YAML::Node root = yaml::parseDocument(text, file);
  if (!root.IsMap() || !root["blocked"] || !root["blocked"].IsSequence())
    file.fail("a blocked record is a mapping with 'base', 'base_fingerprint' and a 'blocked' list");
  yaml::checkKeys(root, { "base", "base_fingerprint", "blocked" }, file);
  const std::string base_path = yaml::string(root["base"], "'base'", file, 4096);
  Blockages out(TopoMap::load(base_path));
  if (out.base_.fingerprint() != yaml::string(root["base_fingerprint"], "'base_fingerprint'", file, 64))
    file.fail("the map " + printable(base_path) + " is not the one the record was written on (its fingerprint " +
              out.base_.fingerprint() + " differs)");
  size_t k = 0;
  for (const YAML::Node& entry : root["blocked"])
  {
    const yaml::Where at = file / ("blocked[" + std::to_string(k++) + "]");
    if (!entry.IsMap())
      at.fail("a blockage is a mapping");
    yaml::checkKeys(entry, { "from", "to", "state", "message", "stamp", "x", "y", "yaw", "range" }, at);
    Blockage b;
    b.from = yaml::name(entry["from"], "'from'", at);
    b.to = yaml::name(entry["to"], "'to'", at);
    const std::string state = yaml::string(entry["state"], "'state'", at, 32);
    const auto known = std::find_if(std::begin(kStates), std::end(kStates),
                                    [&](Blockage::State s) { return state == toString(s); });
    if (known == std::end(kStates))
      at.fail("unknown state " + quoted(state));
    b.state = *known;
    b.message = entry["message"] ? yaml::string(entry["message"], "'message'", at, 4096, true) : std::string();
    b.stamp = readNumberOrNull(entry, "stamp", at);
    b.x = readNumberOrNull(entry, "x", at);
    b.y = readNumberOrNull(entry, "y", at);
    b.yaw = readNumberOrNull(entry, "yaw", at);
    b.range = readNumberOrNull(entry, "range", at);
    try
    {
      out.edgeOf(b);
    }
    catch (const LifelongNavError& e)
    {
      at.fail(e.what());
    }
    out.list_.push_back(b);
  }
  return out;
}
}  // namespace lifelong_nav
