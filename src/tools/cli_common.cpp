#include "cli_common.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <new>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace cli
{
Args::Args(int argc, char** argv, const std::set<std::string>& known, const std::set<std::string>& flags,
           const std::set<std::string>& bare_deprecated)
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
    const std::string next = i + 1 < argc ? argv[i + 1] : "";
    const bool bare = !inline_value && next != "0" && next != "1";
    if (bare_deprecated.count(key) && bare)
    {
      std::cerr << "warning: '--" << key << "' without a value is deprecated and will be refused in a later release; "
                << "give '--" << key << " 1'" << std::endl;
      values_[key] = "1";
      continue;
    }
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
  try
  {
    return parseIntegerOption(key, it->second, min, max);  // the core's rule (profiles.h), a usage error here
  }
  catch (const ArgumentError& e)
  {
    throw UsageError(e.what());
  }
}

double Args::real(const std::string& key, double fallback, double min, double max) const
{
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  try
  {
    return parseRealOption(key, it->second, min, max);
  }
  catch (const ArgumentError& e)
  {
    throw UsageError(e.what());
  }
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
        .add("shortest_steps", r.shortest_steps)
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

std::set<std::string> flagsOf(const std::vector<ConfigOption>& options, std::set<std::string> own)
{
  for (const ConfigOption& o : options)
    if (o.flag)
      own.insert(o.name);
  return own;
}

std::string optionsUsage(const std::vector<ConfigOption>& options)
{
  std::string s;
  for (const ConfigOption& o : options)
  {
    std::string name = std::string("  --") + o.name;
    name.resize(std::max<size_t>(25, name.size() + 2), ' ');
    s += name + o.help + "\n";
  }
  return s;
}

void checkOutputs(const Args& args, const std::vector<std::string>& output_options,
                  const std::vector<NamedPath>& inputs)
{
  std::vector<NamedPath> outputs;
  for (const std::string& option : output_options)
    if (args.has(option))
      outputs.push_back({"--" + option, args.str(option)});
  checkOutputPaths(outputs, inputs);
}

OutputFiles::OutputFiles(const Args& args, const std::vector<std::string>& output_options,
                         const std::vector<NamedPath>& inputs)
{
  checkOutputs(args, output_options, inputs);
  for (const std::string& o : output_options)
    if (args.has(o))
      files_[o] = std::make_unique<AtomicFile>(args.str(o), "--" + o);
}

void OutputFiles::write(const std::string& option, const std::string& contents)
{
  const auto it = files_.find(option);
  if (it == files_.end())
    throw UsageError("no output --" + option + " was given");
  it->second->write(contents);
}

void OutputFiles::commit()
{
  std::vector<AtomicFile*> all;
  for (auto& kv : files_)
    all.push_back(kv.second.get());
  commitAll(all);
}

std::vector<NamedPath> mapInputs(const std::string& option, const TopoMap& map)
{
  return {{option, map.source()}, {"the world file of " + option, map.worldPath()}};
}

int runTool(const char* tool, const std::function<int()>& body)
{
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  const auto report = [&](const std::string& message) {
    std::cerr << tool << ": " << printable(message, 8192) << std::endl;
    return 2;
  };
  int code = 0;
  try
  {
    code = body();
  }
  catch (const UsageError& e)
  {
    return report(std::string(e.what()) + " (see " + tool + " --help)");
  }
  catch (const LifelongNavError& e)
  {
    return report(e.what());
  }
  catch (const std::bad_alloc&)
  {
    return report("out of memory (the map or the options ask for more than this machine has)");
  }
  catch (const std::exception& e)
  {
    std::cerr << tool << ": internal error: " << printable(e.what(), 8192) << std::endl;
    return 1;
  }
  std::cout.flush();
  if (!std::cout)
    return report("cannot write the result to standard output");
  return code;
}
}  // namespace cli
}  // namespace lifelong_nav
