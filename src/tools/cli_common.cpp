#include "cli_common.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/route.h"

namespace lifelong_nav
{
namespace cli
{
Args::Args(int argc, char** argv, const std::set<std::string>& known, const std::set<std::string>& flags)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help")
    {
      help_ = true;
      continue;
    }
    if (a.size() < 3 || a.compare(0, 2, "--") != 0)
      throw UsageError("unexpected argument '" + a + "'");
    std::string key = a.substr(2), value;
    const size_t eq = key.find('=');
    bool inline_value = false;
    if (eq != std::string::npos)
    {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
      inline_value = true;
    }
    if (!known.count(key) && !flags.count(key))
      throw UsageError("unknown option '--" + key + "'");
    if (values_.count(key))
      throw UsageError("option '--" + key + "' given twice");
    if (flags.count(key))
    {
      if (inline_value)
        throw UsageError("option '--" + key + "' takes no value");
      values_[key] = "1";
      continue;
    }
    if (!inline_value)
    {
      if (i + 1 >= argc)
        throw UsageError("option '--" + key + "' needs a value");
      value = argv[++i];
    }
    values_[key] = value;
  }
}

bool Args::has(const std::string& key) const
{
  return values_.count(key) > 0;
}

std::string Args::str(const std::string& key, const std::string& fallback) const
{
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

std::string Args::required(const std::string& key) const
{
  const auto it = values_.find(key);
  if (it == values_.end() || it->second.empty())
    throw UsageError("missing required option '--" + key + "'");
  return it->second;
}

long long Args::integer(const std::string& key, long long fallback, long long min, long long max) const
{
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  const std::string& s = it->second;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE)
    throw UsageError("option '--" + key + "' needs an integer, got '" + s + "'");
  if (v < min || v > max)
    throw UsageError("option '--" + key + "' must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "], got " + s);
  return v;
}

double Args::real(const std::string& key, double fallback, double min, double max) const
{
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  const std::string& s = it->second;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError("option '--" + key + "' needs a number, got '" + s + "'");
  if (v < min || v > max)
    throw UsageError("option '--" + key + "' must be in [" + jsonNumber(min) + ", " + jsonNumber(max) + "], got " + s);
  return v;
}

bool Args::flag(const std::string& key) const
{
  return has(key);
}

std::string failuresJson(const TopoMap& map, const EvaluationResult& ev)
{
  std::string s = "[";
  bool first = true;
  for (const PairResult& r : ev.results)
  {
    if (r.optimal)
      continue;
    const std::vector<std::string> path = stateNames(map, r.path);
    JsonObject o;
    o.add("start", map.stateName(r.start))
        .add("goal", map.stateName(r.goal))
        .add("success", r.success)
        .add("steps", r.steps)
        .add("tree_distance", r.tree_distance)
        .add("path", path);
    s += (first ? "" : ",") + o.str();
    first = false;
  }
  return s + "]";
}

bool Progress::due(bool force)
{
  const auto now = Clock::now();
  if (force || std::chrono::duration<double>(now - last_).count() >= period_s_)
  {
    last_ = now;
    return true;
  }
  return false;
}
void requireWritable(const std::string& path, const std::string& option)
{
  const std::string probe = path + ".probe";
  std::ofstream p(probe);
  if (!p)
    throw UsageError("cannot write " + option + " " + path);
  p.close();
  std::remove(probe.c_str());
}

std::set<std::string> withOptions(std::set<std::string> own, const std::vector<ConfigOption>& options)
{
  for (const ConfigOption& o : options)
    own.insert(o.name);
  return own;
}

ConfigOverrides optionValues(const Args& args, const std::vector<ConfigOption>& options)
{
  ConfigOverrides out;
  for (const ConfigOption& o : options)
    if (args.has(o.name))
      out[o.name] = args.str(o.name);
  return out;
}

std::string optionsUsage(const std::vector<ConfigOption>& options)
{
  std::string s;
  for (const ConfigOption& o : options)
  {
    std::string name = std::string("  --") + o.name;
    name.resize(22, ' ');
    s += name + o.help + "\n";
  }
  return s;
}

int runTool(const char* tool, const std::function<int()>& body)
{
  try
  {
    return body();
  }
  catch (const UsageError& e)
  {
    std::cerr << tool << ": " << e.what() << " (see " << tool << " --help)" << std::endl;
    return 2;
  }
  catch (const LifelongNavError& e)
  {
    std::cerr << tool << ": " << e.what() << std::endl;
    return 2;
  }
  catch (const std::exception& e)
  {
    std::cerr << tool << ": internal error: " << e.what() << std::endl;
    return 1;
  }
}
}  // namespace cli
}  // namespace lifelong_nav
