#include "lifelong_nav/training_log.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "lifelong_nav/exceptions.h"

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

void writeFileAtomically(const std::string& path, const std::string& text)
{
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    throw ArgumentError("cannot write '" + path + "': " + std::strerror(errno));
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 &&
            ::fsync(::fileno(f)) == 0;
  const int err = errno;
  ok = std::fclose(f) == 0 && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const int e = ok ? errno : err;
    std::remove(tmp.c_str());
    throw ArgumentError("cannot write '" + path + "': " + std::strerror(e));
  }
}

void writeEpisodeCsv(const std::string& path, const TopoMap& map, const std::vector<EpisodeRecord>& episodes)
{
  std::ostringstream out;
  out << "episode,epsilon,beta,reward,success,steps,start,goal,choice_experience,choice_explore,choice_exploit\n";
  for (const EpisodeRecord& r : episodes)
    out << r.episode << ',' << fmt(r.epsilon) << ',' << fmt(r.beta) << ',' << fmt(r.reward) << ','
        << (r.success ? 1 : 0) << ',' << r.steps << ',' << map.stateName(r.start) << ',' << map.stateName(r.goal)
        << ',' << r.hook_steps << ',' << r.random_steps << ',' << r.steps - r.hook_steps - r.random_steps << '\n';
  writeFileAtomically(path, out.str());
}

void writeEvaluationCsv(const std::string& path, const std::vector<EvalRecord>& evals)
{
  std::ostringstream out;
  out << "episode,test_success_rate,optimal_path_rate,wall_s\n";
  for (const EvalRecord& e : evals)
    out << e.episode << ',' << fmt(e.test_success_rate) << ',' << fmt(e.optimal_path_rate) << ',' << fmt(e.wall_s)
        << '\n';
  writeFileAtomically(path, out.str());
}
}  // namespace lifelong_nav
