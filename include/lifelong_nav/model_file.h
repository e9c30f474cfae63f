/// @file model_file.h
/// Trained model files. Layout (version 1):
///   "LNDQN 1\n", then "key=value\n" header lines, then "end\n", then the float32 little-endian parameters.
/// The header carries the map name and fingerprint (TopoMap::fingerprint()), the network shape, the profile
/// and training statistics, and last `checksum=` (FNV-1a 64 over every header line before it and the payload), so
/// the checksum covers the whole header: a line after it, a repeated key or an out-of-range value is refused.
/// Files are written atomically (file_io.h). Loading reads at most kMaxModelFileBytes of a regular file, refuses
/// a truncated, corrupted or foreign file with ModelError and never returns half a model.
#pragma once

#include <cstdint>
#include <string>

#include "lifelong_nav/mlp.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
constexpr int kModelFileVersion = 1;

struct ModelInfo
{
  std::string map_name;
  std::string fingerprint;  ///< TopoMap::fingerprint() of the training map
  int num_states = 0;
  int num_goals = 0;
  MlpShape shape;
  int fixed_goal = -1;  ///< state index for a single-goal network, -1 for the goal-conditioned one
  std::string profile;
  std::string config;  ///< describeConfig() of the resolved training configuration (profiles.h); empty if unknown
  uint64_t seed = 0;
  int64_t episodes = 0;
  int64_t env_steps = 0;
  int64_t updates = 0;
  double test_success_rate = -1.0;  ///< at the end of training, -1 when unknown
};

struct Model
{
  ModelInfo info;
  Mlp network;
};

/// The bytes of a model file. A tool that writes several outputs puts them in AtomicFiles and commits them together.
std::string serializeModel(const ModelInfo& info, const Mlp& network);
/// Write atomically; throws ModelError naming the path on any I/O failure (the old file, if any, stays).
void saveModel(const std::string& path, const ModelInfo& info, const Mlp& network);
/// Read and verify; throws ModelError naming the path and what is wrong.
Model loadModel(const std::string& path);
/// Verify and decode the bytes of a model file; `source` names them in messages (loadModel is this after a
/// bounded read).
Model modelFromBytes(const std::string& bytes, const std::string& source);
/// Throws ModelError naming the model's map and `map` when the model was not trained on `map`.
void checkModelMatchesMap(const ModelInfo& info, const TopoMap& map, const std::string& model_path);
/// ModelInfo for a network trained on `map`.
ModelInfo makeModelInfo(const TopoMap& map, const Mlp& network);
}  // namespace lifelong_nav
