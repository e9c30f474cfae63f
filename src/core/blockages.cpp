/// @file blockages.cpp
/// The corridors found blocked and the map that takes them out (blockages.h).
#include "lifelong_nav/blockages.h"

#include <algorithm>

#include "lifelong_nav/map_edit.h"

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
}  // namespace lifelong_nav
