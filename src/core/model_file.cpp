#include "lifelong_nav/model_file.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
const char kMagic[] = "LNDQN";

uint64_t fnv1a(const char* data, size_t n, uint64_t h = 0xcbf29ce484222325ULL)
{
  for (size_t i = 0; i < n; ++i)
  {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string hex64(uint64_t v)
{
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string oneLine(const std::string& s)
{
  std::string out = s;
  for (char& c : out)
    if (c == '\n' || c == '\r' || c == '=')
      c = '_';
  return out;
}

bool littleEndian()
{
  const uint32_t x = 1;
  unsigned char c;
  std::memcpy(&c, &x, 1);
  return c == 1;
}

/// The header of a model file: key=value lines, each key once.
class Header
{
public:
  explicit Header(std::string path) : path_(std::move(path))
  {}

  [[noreturn]] void fail(const std::string& what) const
  {
    throw ModelError("model file " + path_ + ": " + what);
  }

  void add(const std::string& key, const std::string& value)
  {
    if (key.empty())
      fail("corrupted header line " + quoted("=" + value, 80));
    if (!kv_.emplace(key, value).second)
      fail("header key " + quoted(key) + " appears twice (corrupted header)");
  }

  std::string text(const std::string& key) const
  {
    const auto it = kv_.find(key);
    if (it == kv_.end())
      fail("header has no " + quoted(key));
    return it->second;
  }

  /// The value of an optional key, or `fallback` when the header has none.
  std::string textOr(const std::string& key, const std::string& fallback) const
  {
    const auto it = kv_.find(key);
    return it == kv_.end() ? fallback : it->second;
  }

  /// A decimal integer in [min, max]: optional '-', digits, nothing else.
  long long integer(const std::string& key, long long min, long long max) const
  {
    const std::string v = text(key);
    const size_t digits = v.find_first_not_of("0123456789", v.size() > 1 && v[0] == '-' ? 1 : 0);
    errno = 0;
    const long long n = std::strtoll(v.c_str(), nullptr, 10);
    if (v.empty() || v == "-" || digits != std::string::npos || errno == ERANGE || n < min || n > max)
      fail("bad value " + quoted(v, 40) + " for " + quoted(key) + " (an integer in [" + std::to_string(min) + ", " +
           std::to_string(max) + "] is expected)");
    return n;
  }

  /// An unsigned decimal integer: digits only.
  uint64_t unsignedInteger(const std::string& key) const
  {
    const std::string v = text(key);
    errno = 0;
    const unsigned long long n = std::strtoull(v.c_str(), nullptr, 10);
    if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || errno == ERANGE)
      fail("bad value " + quoted(v, 40) + " for " + quoted(key) + " (an unsigned integer is expected)");
    return n;
  }

  double real(const std::string& key) const
  {
    const std::string v = text(key);
    char* end = nullptr;
    const double d = v.empty() || std::isspace(static_cast<unsigned char>(v[0])) ? NAN : std::strtod(v.c_str(), &end);
    if (!std::isfinite(d) || end != v.c_str() + v.size())
      fail("bad value " + quoted(v, 40) + " for " + quoted(key) + " (a finite number is expected)");
    return d;
  }

private:
  std::string path_;
  std::map<std::string, std::string> kv_;
};

/// `what` follows the file's name: " is empty", ": bad version line".
[[noreturn]] void failModel(const std::string& shown, const std::string& what)
{
  throw ModelError("model file " + shown + what);
}

/// Checks the first line, "LNDQN <version>"; returns the position of its newline.
size_t checkMagicAndVersion(const std::string& data, const std::string& shown)
{
  if (data.empty())
    failModel(shown, " is empty");
  const size_t pos = data.find('\n');
  if (pos == std::string::npos || data.compare(0, sizeof kMagic - 1, kMagic) != 0)
    failModel(shown, " is not a lifelong_nav model (bad magic)");
  const std::string first = data.substr(sizeof kMagic - 1, pos - (sizeof kMagic - 1));
  if (first.size() < 2 || first[0] != ' ' || first.find_first_not_of("0123456789", 1) != std::string::npos ||
      first.size() > 10)
    failModel(shown, ": bad version line");
  const int version = std::atoi(first.c_str() + 1);
  if (version != kModelFileVersion)
    failModel(shown, " has format version " + std::to_string(version) + ", this build reads version " +
                     std::to_string(kModelFileVersion));
  return pos;
}

/// Where the header's checksum line and its payload are.
struct HeaderEnd
{
  size_t payload_start = 0;  ///< the byte after "end\n"
  size_t checksum_line = std::string::npos;
  std::string checksum;
};

/// Reads the header lines from `line_start` into `header`, up to "end".
HeaderEnd readHeaderLines(const std::string& data, size_t line_start, Header& header, const std::string& shown)
{
  // Header lines up to "checksum=...", which must be the last one before "end": the checksum then covers the
  // whole header (docs/cli.md).
  HeaderEnd end;
  bool ended = false;
  while (line_start < data.size())
  {
    const size_t nl = data.find('\n', line_start);
    if (nl == std::string::npos)
      break;
    const std::string line = data.substr(line_start, nl - line_start);
    if (line == "end")
    {
      line_start = nl + 1;
      ended = true;
      break;
    }
    if (end.checksum_line != std::string::npos)
      failModel(shown, ": header line " + quoted(line, 80) +
                       " after the checksum (corrupted header; the checksum is the last line)");
    const size_t eq = line.find('=');
    if (eq == std::string::npos || line.size() > 4096)
      failModel(shown, ": corrupted header line " + quoted(line, 80));
    const std::string key = line.substr(0, eq);
    if (key == "checksum")
    {
      end.checksum_line = line_start;
      end.checksum = line.substr(eq + 1);
    }
    else
      header.add(key, line.substr(eq + 1));
    line_start = nl + 1;
  }
  if (!ended || end.checksum_line == std::string::npos)
    failModel(shown, " is truncated (header incomplete)");
  end.payload_start = line_start;
  return end;
}

/// The header's values, each checked against its range.
void readInfo(const Header& header, const std::string& shown, ModelInfo& info)
{
  info.map_name = header.text("map");
  info.fingerprint = header.text("fingerprint");
  info.profile = header.text("profile");
  info.config = header.textOr("config", "");
  info.num_states = static_cast<int>(header.integer("states", 2, static_cast<long long>(kMaxMapNodes) + 1));
  info.num_goals = static_cast<int>(header.integer("goals", 1, info.num_states - 1));
  info.shape.inputs = static_cast<int>(header.integer("inputs", 1, 1000000));
  info.shape.hidden = static_cast<int>(header.integer("hidden", 1, 100000));
  info.shape.outputs = static_cast<int>(header.integer("outputs", 1, 64));
  info.fixed_goal = static_cast<int>(header.integer("fixed_goal", -1, info.num_states - 1));
  info.seed = header.unsignedInteger("seed");
  info.episodes = header.integer("episodes", 0, INT64_MAX);
  info.env_steps = header.integer("env_steps", 0, INT64_MAX);
  info.updates = header.integer("updates", 0, INT64_MAX);
  info.test_success_rate = header.real("test_success_rate");
  if (info.test_success_rate != -1.0 && !(info.test_success_rate >= 0.0 && info.test_success_rate <= 1.0))
    failModel(shown, ": bad value for 'test_success_rate' (-1 or a rate in [0, 1] is expected)");
}

/// The network's parameters after the header, once their count, length and checksum are right.
Mlp readPayload(const std::string& data, const HeaderEnd& end, const Header& header, const MlpShape& shape,
                const std::string& shown)
{
  const size_t params = static_cast<size_t>(header.integer("params", 1, INT64_MAX));
  const MlpLayout layout(shape);
  if (layout.total != params)
    failModel(shown, ": parameter count " + std::to_string(params) +
                     " does not match the network shape (corrupted header)");
  const size_t payload_bytes = params * sizeof(float);
  const size_t have = data.size() - end.payload_start;
  if (have < payload_bytes)
    failModel(shown, " is truncated: " + std::to_string(have) + " of " + std::to_string(payload_bytes) +
                     " parameter bytes");
  if (have > payload_bytes)
    failModel(shown, " is corrupted: " + std::to_string(have - payload_bytes) + " unexpected trailing bytes");
  const uint64_t sum = fnv1a(data.data() + end.payload_start, payload_bytes, fnv1a(data.data(), end.checksum_line));
  if (hex64(sum) != end.checksum)
    failModel(shown, " is corrupted (checksum mismatch)");
  if (!littleEndian())
    failModel(shown, ": only little-endian hosts are supported");
  Mlp net(shape);
  std::memcpy(net.params().data(), data.data() + end.payload_start, payload_bytes);
  return net;
}
}  // namespace

ModelInfo makeModelInfo(const TopoMap& map, const Mlp& network)
{
  ModelInfo info;
  info.map_name = map.name();
  info.fingerprint = map.fingerprint();
  info.num_states = map.numStates();
  info.num_goals = map.numGoals();
  info.shape = network.shape();
  return info;
}

std::string serializeModel(const ModelInfo& info, const Mlp& network)
{
  if (!littleEndian())
    throw ModelError("model files: only little-endian hosts are supported");
  std::ostringstream h;
  h << kMagic << ' ' << kModelFileVersion << '\n';
  h << "map=" << oneLine(info.map_name) << '\n';
  h << "fingerprint=" << oneLine(info.fingerprint) << '\n';
  h << "states=" << info.num_states << '\n';
  h << "goals=" << info.num_goals << '\n';
  h << "inputs=" << network.shape().inputs << '\n';
  h << "hidden=" << network.shape().hidden << '\n';
  h << "outputs=" << network.shape().outputs << '\n';
  h << "fixed_goal=" << info.fixed_goal << '\n';
  h << "profile=" << oneLine(info.profile.empty() ? "unknown" : info.profile) << '\n';
  if (!info.config.empty())
    h << "config=" << oneLine(info.config) << '\n';
  h << "seed=" << info.seed << '\n';
  h << "episodes=" << info.episodes << '\n';
  h << "env_steps=" << info.env_steps << '\n';
  h << "updates=" << info.updates << '\n';
  h << "test_success_rate=" << info.test_success_rate << '\n';
  h << "params=" << network.numParams() << '\n';
  std::string out = h.str();
  const char* payload = reinterpret_cast<const char*>(network.params().data());
  const size_t payload_bytes = network.numParams() * sizeof(float);
  // The checksum line is the last header line: it covers every byte before it and the payload.
  const uint64_t sum = fnv1a(payload, payload_bytes, fnv1a(out.data(), out.size()));
  out += "checksum=" + hex64(sum) + "\nend\n";
  out.append(payload, payload_bytes);
  return out;
}

void saveModel(const std::string& path, const ModelInfo& info, const Mlp& network)
{
  const std::string bytes = serializeModel(info, network);
  try
  {
    writeFileAtomically(path, bytes, "model file");
  }
  catch (const FileError& e)
  {
    throw ModelError(e.what());
  }
}

Model loadModel(const std::string& path)
{
  return modelFromBytes(readInputFile<ModelError>(path, "model file", kMaxModelFileBytes), path);
}

Model modelFromBytes(const std::string& data, const std::string& source)
{
  const std::string shown = printable(source, 4096);
  const size_t first_line_end = checkMagicAndVersion(data, shown);
  Header header(shown);
  const HeaderEnd end = readHeaderLines(data, first_line_end + 1, header, shown);
  Model model{ModelInfo(), Mlp(MlpShape{1, 1, 1})};
  readInfo(header, shown, model.info);
  model.network = readPayload(data, end, header, model.info.shape, shown);
  return model;
}

void checkModelMatchesMap(const ModelInfo& info, const TopoMap& map, const std::string& model_path)
{
  const std::string fp = map.fingerprint();
  const std::string model = "model " + printable(model_path, 4096);
  if (info.fingerprint != fp || info.num_states != map.numStates() || info.num_goals != map.numGoals())
    throw ModelError(model + " was trained for map " + quoted(info.map_name) + " (" + std::to_string(info.num_states) +
                     " states, " + std::to_string(info.num_goals) + " goals, fingerprint " +
                     printable(info.fingerprint.substr(0, 12)) + "), not for map " + quoted(map.name()) + " (" +
                     printable(map.source(), 4096) + ", " + std::to_string(map.numStates()) + " states, " +
                     std::to_string(map.numGoals()) + " goals, fingerprint " + fp.substr(0, 12) + ")");
  const int want_inputs = info.fixed_goal >= 0 ? map.numStates() : map.numStates() + map.numGoals();
  if (info.shape.inputs != want_inputs || info.shape.outputs != map.numActions())
    throw ModelError(model + ": network shape (" + std::to_string(info.shape.inputs) + " inputs, " +
                     std::to_string(info.shape.outputs) + " outputs) does not fit map " + quoted(map.name()) + " (" +
                     std::to_string(want_inputs) + " inputs, " + std::to_string(map.numActions()) + " actions)");
}
}  // namespace lifelong_nav
