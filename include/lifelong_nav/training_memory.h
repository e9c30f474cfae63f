/// @file training_memory.h
/// How much memory a DQN training run will allocate, computed from the map and the resolved configuration before
/// anything is allocated, so a run that cannot fit is refused up front with the size it would need (docs/cli.md)
/// instead of dying with bad_alloc hours or gigabytes later.
#pragma once

#include <cstddef>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// The large allocations of a run, bytes. Each is computed from the types that hold it (Transition, MlpLayout,
/// EpisodeRecord), so it follows them; small per-step vectors are left out, so the sum is a lower bound.
struct TrainingMemory
{
  double replay = 0.0;       ///< replay buffer: capacity × sizeof(Transition)
  double network = 0.0;      ///< online weights and gradients, Adam's two moments, the target network, the saved copy
  double workspace = 0.0;    ///< the batch activations of forward/backward
  double distances = 0.0;    ///< tree-distance tables of the evaluations (|nodes|² each)
  double episode_log = 0.0;  ///< the per-episode records the trainer keeps
  double total() const
  {
    return replay + network + workspace + distances + episode_log;
  }
  /// "68.4 GB (replay 64.0 GB, network and Adam 3.2 GB, ...)".
  std::string describe() const;
};

/// The allocations of training `config` on `map`; `extra_networks` counts networks held besides the trained one
/// (transfer keeps the source agent's).
TrainingMemory estimateTrainingMemory(const TopoMap& map, const DqnConfig& config, int extra_networks = 0);

/// Memory this process may use, bytes: physical memory, or a smaller cgroup limit; 0 when unknown.
double availableMemoryBytes();

/// Memory free for a new allocation now, bytes: MemAvailable of /proc/meminfo; 0 when unknown.
double freeMemoryBytes();

/// Throws ArgumentError naming the map, the profile and the size needed when the run would need more memory than
/// `limit_bytes` (negative: availableMemoryBytes()), or would produce a model larger than a model file may be
/// (kMaxModelFileBytes, file_io.h).
void checkTrainingFits(const TopoMap& map, const DqnConfig& config, int extra_networks = 0, double limit_bytes = -1.0);
}  // namespace lifelong_nav
