/// @file training_log.h
/// The CSV logs of a training or transfer run (docs/cli.md): one row per episode and one per evaluation, written
/// atomically (temporary file + rename). train and transfer write the same columns.
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit
/// (β is 0 and no step is experience when training from scratch). Throws ArgumentError naming the path.
void writeEpisodeCsv(const std::string& path, const TopoMap& map, const std::vector<EpisodeRecord>& episodes);
/// episode,test_success_rate,optimal_path_rate,wall_s. Throws ArgumentError naming the path.
void writeEvaluationCsv(const std::string& path, const std::vector<EvalRecord>& evals);
/// Write `text` to `path` atomically: a temporary file in the same folder, flushed, then renamed over `path`.
/// Throws ArgumentError naming the path; the old file, if any, stays.
void writeFileAtomically(const std::string& path, const std::string& text);
}  // namespace lifelong_nav
