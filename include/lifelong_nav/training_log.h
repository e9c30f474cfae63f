/// @file training_log.h
/// The CSV logs of a training or transfer run (docs/cli.md): one row per episode and one per evaluation. train and
/// transfer write the same columns; the files go through file_io.h's atomic writer.
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit
/// (β is 0 and no step is experience when training from scratch).
std::string episodeCsv(const TopoMap& map, const std::vector<EpisodeRecord>& episodes);
/// episode,test_success_rate,optimal_path_rate,wall_s.
std::string evaluationCsv(const std::vector<EvalRecord>& evals);
}  // namespace lifelong_nav
