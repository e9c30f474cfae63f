// Memory estimate of a training run (include/lifelong_nav/training_memory.h).
#include "lifelong_nav/training_memory.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/mlp.h"
#include "lifelong_nav/replay_buffer.h"

namespace lifelong_nav
{
namespace
{
std::string gigabytes(double bytes)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
  return buf;
}
}  // namespace

std::string TrainingMemory::describe() const
{
  return gigabytes(total()) + " (replay " + gigabytes(replay) + ", network and Adam " + gigabytes(network) +
         ", batch workspace " + gigabytes(workspace) + ", shortest routes " + gigabytes(distances) + ", episode log " +
         gigabytes(episode_log) + ")";
}

TrainingMemory estimateTrainingMemory(const TopoMap& map, const DqnConfig& c, int extra_networks)
{
  TrainingMemory m;
  m.replay = static_cast<double>(c.replay_capacity) * sizeof(Transition);
  MlpShape shape;
  shape.inputs = c.fixed_goal >= 0 ? map.numStates() : map.numStates() + map.numGoals();
  shape.hidden = c.hidden;
  shape.outputs = map.numActions();
  const double params = static_cast<double>(MlpLayout(shape).total) * sizeof(float);
  // An Mlp holds weights and gradients; Adam two moments; a target network is a second Mlp; the model file is
  // built in memory once (serializeModel).
  const int mlps = 1 + (c.target_update_period > 0 ? 1 : 0) + extra_networks;
  m.network = params * (2.0 * mlps + 2.0 + 1.0);
  // Six hidden × columns activation buffers; a batch stacks s and s' into 2·B columns.
  m.workspace = 6.0 * c.hidden * 2.0 * c.batch_size * sizeof(float);
  // The trainer's evaluations and the tool's final one each build a ShortestPaths.
  // ShortestPaths, held by the trainer and the final evaluation: hop counts, and on a graph map lengths and first
  // actions too.
  const double per_pair = map.isGraph() ? sizeof(int) + sizeof(double) + sizeof(int8_t) : sizeof(int);
  m.distances = 2.0 * static_cast<double>(map.numNodes()) * map.numNodes() * per_pair;
  // A vector of one record per episode grows to up to twice its size.
  m.episode_log = 2.0 * static_cast<double>(c.episodes) * sizeof(EpisodeRecord);
  return m;
}

double availableMemoryBytes()
{
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  double bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * page : 0.0;
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");  // cgroup v2 limit of this container, "max" when none
  double limit = 0.0;
  if (cgroup >> limit && limit > 0.0 && (bytes == 0.0 || limit < bytes))
    bytes = limit;
  return bytes;
}

double freeMemoryBytes()
{
  std::ifstream meminfo("/proc/meminfo");
  double kb = 0.0, bytes = 0.0;
  std::string line;
  while (std::getline(meminfo, line))
    if (line.compare(0, 13, "MemAvailable:") == 0)
    {
      std::istringstream(line.substr(13)) >> kb;
      bytes = kb * 1024.0;
      break;
    }
  return bytes;
}

void checkTrainingFits(const TopoMap& map, const DqnConfig& c, int extra_networks, double limit_bytes)
{
  MlpShape shape;
  shape.inputs = c.fixed_goal >= 0 ? map.numStates() : map.numStates() + map.numGoals();
  shape.hidden = c.hidden;
  shape.outputs = map.numActions();
  const double model_bytes = static_cast<double>(MlpLayout(shape).total) * sizeof(float);
  const std::string what = "training map '" + map.name() + "' (" + std::to_string(map.numStates()) + " states, " +
                           std::to_string(map.numGoals()) + " goals) with profile " + c.profile + ", hidden " +
                           std::to_string(c.hidden) + ", replay " + std::to_string(c.replay_capacity);
  const TrainingMemory need = estimateTrainingMemory(map, c, extra_networks);
  const double have = limit_bytes >= 0.0 ? limit_bytes : availableMemoryBytes();
  if (have > 0.0 && need.total() > have)
    throw ArgumentError(what + " would need at least " + need.describe() + ", more than the " + gigabytes(have) +
                        " of memory here; use a smaller --replay or --hidden, or a smaller map");
  if (model_bytes > static_cast<double>(kMaxModelFileBytes))
    throw ArgumentError(what + " would make a model of " + gigabytes(model_bytes) +
                        ", more than a model file may have (" + gigabytes(static_cast<double>(kMaxModelFileBytes)) +
                        "); use a smaller --hidden");
}
}  // namespace lifelong_nav
