#include "lifelong_nav/training_log.h"

#include <cstdio>
#include <sstream>


namespace lifelong_nav
{
namespace
{
std::string fmt(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}
}  // namespace

std::string episodeCsv(const TopoMap& map, const std::vector<EpisodeRecord>& episodes)
{
  std::ostringstream out;
  out << "episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit\n";
  for (const EpisodeRecord& r : episodes)
    out << r.episode << ',' << fmt(r.epsilon) << ',' << fmt(r.beta) << ',' << fmt(r.reward) << ','
        << (r.success ? 1 : 0) << ',' << r.steps << ',' << map.stateName(r.start) << ',' << map.stateName(r.goal)
        << ',' << r.hook_steps << ',' << r.random_steps << ',' << r.steps - r.hook_steps - r.random_steps << '\n';
  return out.str();
}

std::string evaluationCsv(const std::vector<EvalRecord>& evals)
{
  std::ostringstream out;
  out << "episode,test_success_rate,optimal_path_rate,wall_s\n";
  for (const EvalRecord& e : evals)
    out << e.episode << ',' << fmt(e.test_success_rate) << ',' << fmt(e.optimal_path_rate) << ',' << fmt(e.wall_s)
        << '\n';
  return out.str();
}
}  // namespace lifelong_nav
