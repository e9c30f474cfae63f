// Backoff of a node that cannot start (include/lifelong_nav/respawn_backoff.h, docs/ros_api.md).
#include "lifelong_nav/respawn_backoff.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lifelong_nav/file_io.h"

namespace lifelong_nav
{
namespace
{
void makeParents(const std::string& file)
{
  const size_t slash = file.rfind('/');
  if (slash != std::string::npos && slash > 0)
    makeDirectories(file.substr(0, slash));  // errors show when the file is written
}
}  // namespace

double recordStartFailure(const std::string& state_file, double now_s)
{
  long failures = 0;
  double last = 0.0;
  {
    std::ifstream in(state_file);
    std::string a, b;
    if (!(in >> a >> failures >> b >> last) || a != "failures" || b != "last" || failures < 0 || failures > 1000 ||
        !std::isfinite(last))
      failures = 0;
  }
  if (!(now_s - last <= kRespawnBackoffReset && now_s >= last))
    failures = 0;  // long ago, or a clock that went back: a new series
  ++failures;
  try
  {
    makeParents(state_file);
    std::ostringstream out;
    out.precision(17);
    out << "failures " << failures << " last " << now_s << "\n";
    writeFileAtomically(state_file, out.str(), "respawn backoff state");
  }
  catch (const std::exception&)
  {
    // Without a state file every failure is the first: the node still waits, it only does not wait longer.
  }
  return std::min(kMaxRespawnDelay, kFirstRespawnDelay * std::pow(2.0, static_cast<double>(failures - 1)));
}

void clearStartFailures(const std::string& state_file)
{
  ::unlink(state_file.c_str());
}

std::string backoffStateFile(const std::string& node_name)
{
  std::string home;
  if (const char* h = std::getenv("ROS_HOME"))
    home = h;
  else
    home = std::string(std::getenv("HOME") ? std::getenv("HOME") : "/tmp") + "/.ros";
  std::string name = node_name;
  for (char& c : name)
    if (c == '/' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      c = '_';
  if (name.empty() || name == "." || name == "..")
    name = "_" + name;
  return home + "/lifelong_nav/backoff/" + name.substr(0, 200);
}
}  // namespace lifelong_nav
