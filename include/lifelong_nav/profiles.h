/// @file profiles.h
/// The training profiles: `paper` (docs/profiles.md, the paper's Tables 2 and 4) and `fast` (ours).
#pragma once

#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// h of Table 4 for the paper's maps (house 48, hospital 128, maze 190, recognised by |S| and |G|),
/// ceil(1.5 · n) for any other map.
int paperHiddenSize(const TopoMap& map);
/// Training episodes of the paper (house 2200, hospital 12000, maze 56000); for other maps interpolated
/// as 2200 · (|S| / 15)^1.64 (the power law through the paper's house and maze), rounded up to 100, at least 2200.
int paperEpisodes(const TopoMap& map);

/// The paper's profile for a map.
DqnConfig paperProfile(const TopoMap& map);
/// Our profile: hindsight relabelling with every goal, lazy sparse Adam for W1, α = 0.002, batch 64, a short ε
/// schedule, periodic evaluation and stop at 100 % optimal paths (docs/dqn.md).
DqnConfig fastProfile(const TopoMap& map);
/// "paper" or "fast"; throws ArgumentError naming the profile otherwise.
DqnConfig profileByName(const std::string& name, const TopoMap& map);
}  // namespace lifelong_nav
