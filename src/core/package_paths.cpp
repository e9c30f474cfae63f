#include "lifelong_nav/package_paths.h"

#include <sys/stat.h>

#include <cstdlib>
#include <sstream>

namespace lifelong_nav
{
namespace
{
bool isRegular(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::vector<std::string> packageDirs()
{
  std::vector<std::string> dirs;
  // LN_PACKAGE_DIRS (set by cmake/core.cmake): the source tree and the install share folder, ':'-separated.
  std::istringstream built(LN_PACKAGE_DIRS);
  for (std::string d; std::getline(built, d, ':');)
    if (!d.empty())
      dirs.push_back(d);
  if (const char* rpp = std::getenv("ROS_PACKAGE_PATH"))
  {
    std::istringstream in(rpp);
    for (std::string d; std::getline(in, d, ':');)
      if (!d.empty())
      {
        dirs.push_back(d + "/lifelong_nav");
        dirs.push_back(d);
      }
  }
  return dirs;
}

std::string resolveMapArgument(const std::string& argument)
{
  if (argument.empty() || argument.find('/') != std::string::npos || argument.find('\0') != std::string::npos ||
      isRegular(argument) || argument.size() > 255)
    return argument;
  const bool has_ext = argument.size() > 5 && argument.compare(argument.size() - 5, 5, ".yaml") == 0;
  for (const std::string& dir : packageDirs())
  {
    const std::string candidate = dir + "/maps/" + argument + (has_ext ? "" : ".yaml");
    if (isRegular(candidate) && isRegular(dir + "/package.xml"))
      return candidate;
  }
  return argument;
}
}  // namespace lifelong_nav
