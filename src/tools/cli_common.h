/// @file cli_common.h
/// Shared helpers of the command-line tools: strict `--key value` parsing, the JSON pieces both print,
/// and a rate-limited progress line on stderr.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <vector>
#include <stdexcept>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
namespace cli
{
/// A bad command line; main prints the message and exits 2.
class UsageError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// `--key value` options; every key must be in `known`, `flags` take no value. Options of `bare_deprecated` (in
/// `known`) take 0|1 and, for one release, also their old bare form (`--warm-start` alone: 1, with a deprecation
/// line on stderr). Throws UsageError.
class Args
{
public:
  Args(int argc, char** argv, const std::set<std::string>& known, const std::set<std::string>& flags = {},
       const std::set<std::string>& bare_deprecated = {});
  bool has(const std::string& key) const;
  std::string str(const std::string& key, const std::string& fallback = "") const;
  /// Required option; throws UsageError naming it when missing.
  std::string required(const std::string& key) const;
  long long integer(const std::string& key, long long fallback, long long min, long long max) const;
  double real(const std::string& key, double fallback, double min, double max) const;
  bool flag(const std::string& key) const;
  bool helpRequested() const
  {
    return help_;
  }

private:
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

/// Runs a tool's body and maps what escapes it to the exit codes of docs/cli.md: a UsageError or a core error
/// (bad file, bad model, bad argument, a write error) → one message on stderr and 2, also when memory runs out or
/// stdout cannot be written; anything else → "internal error" and 1. SIGPIPE and SIGXFSZ are ignored, so a
/// closed pipe or a file-size limit is a write error with a message, not a signal. Messages are printable().
int runTool(const char* tool, const std::function<int()>& body);

/// Checks the output options a tool was given (those of `output_options` that are present, e.g. {"out", "log"})
/// before any work, against each other and `inputs` (file_io.h checkOutputPaths: not an input, regular or absent,
/// in an existing folder). Throws FileError naming the option. Inputs with an empty path are skipped.
void checkOutputs(const Args& args, const std::vector<std::string>& output_options,
                  const std::vector<NamedPath>& inputs);

/// The input files behind a loaded map, for checkOutputs: the map file (as `option`) and its world file.
std::vector<NamedPath> mapInputs(const std::string& option, const TopoMap& map);

/// The output files of one run: checked (checkOutputs) and opened as temporaries (file_io.h AtomicFile) before any
/// work, written when the results are there, renamed over their targets together by commit(). A run that throws
/// before commit() leaves every target as it was.
class OutputFiles
{
public:
  OutputFiles(const Args& args, const std::vector<std::string>& output_options, const std::vector<NamedPath>& inputs);
  /// Whether the output option was given.
  bool has(const std::string& option) const
  {
    return files_.count(option) > 0;
  }
  /// Write the contents of a given output (throws UsageError for one that was not given).
  void write(const std::string& option, const std::string& contents);
  void commit();

private:
  std::map<std::string, std::unique_ptr<AtomicFile>> files_;
};

/// `own` plus the names of every option in `options` (configOptions() of profiles.h by default), for Args.
std::set<std::string> withOptions(std::set<std::string> own,
                                  const std::vector<ConfigOption>& options = configOptions());
/// The options of `options` given on the command line, for resolveConfig() and
/// resolveTransferConfig().
ConfigOverrides optionValues(const Args& args, const std::vector<ConfigOption>& options = configOptions());
/// The names of the 0|1 options among `options` that still accept their bare form (ConfigOption::flag), added to
/// `own`.
std::set<std::string> flagsOf(const std::vector<ConfigOption>& options, std::set<std::string> own = {});
/// Usage lines of `options` ("  --name  help").
std::string optionsUsage(const std::vector<ConfigOption>& options = configOptions());

/// JSON array of the pairs that were not optimal: start, goal, success, steps, shortest steps, path.
std::string failuresJson(const TopoMap& map, const EvaluationResult& ev);

/// Prints at most one progress line per `period_s` seconds on stderr.
class Progress
{
public:
  explicit Progress(double period_s = 1.0) : period_s_(period_s), t0_(Clock::now()), last_(t0_)
  {}
  /// Whether a line is due now (always true when `force`).
  bool due(bool force = false);
  double elapsed() const
  {
    return std::chrono::duration<double>(Clock::now() - t0_).count();
  }

private:
  using Clock = std::chrono::steady_clock;
  double period_s_;
  Clock::time_point t0_, last_;
};
}  // namespace cli
}  // namespace lifelong_nav
