#include "lifelong_nav/model_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "lifelong_nav/exceptions.h"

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

template <typename T>
T parseNumber(const std::map<std::string, std::string>& kv, const std::string& key, const std::string& path)
{
  const auto it = kv.find(key);
  if (it == kv.end())
    throw ModelError("model file " + path + ": header has no '" + key + "'");
  std::istringstream in(it->second);
  T v;
  if (!(in >> v) || !in.eof())
    throw ModelError("model file " + path + ": bad value '" + it->second + "' for '" + key + "'");
  return v;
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

void saveModel(const std::string& path, const ModelInfo& info, const Mlp& network)
{
  if (!littleEndian())
    throw ModelError("model file " + path + ": only little-endian hosts are supported");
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
  const std::string head = h.str();
  const char* payload = reinterpret_cast<const char*>(network.params().data());
  const size_t payload_bytes = network.numParams() * sizeof(float);
  const uint64_t sum = fnv1a(payload, payload_bytes, fnv1a(head.data(), head.size()));
  const std::string tail = "checksum=" + hex64(sum) + "\nend\n";

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    throw ModelError("cannot write model file " + path + ": " + std::strerror(errno));
  bool ok = std::fwrite(head.data(), 1, head.size(), f) == head.size() &&
            std::fwrite(tail.data(), 1, tail.size(), f) == tail.size() &&
            std::fwrite(payload, 1, payload_bytes, f) == payload_bytes && std::fflush(f) == 0 &&
            ::fsync(::fileno(f)) == 0;
  const int err = errno;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const int e = ok ? errno : err;
    std::remove(tmp.c_str());
    throw ModelError("cannot write model file " + path + ": " + std::strerror(e));
  }
}

Model loadModel(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ModelError("cannot open model file " + path);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.empty())
    throw ModelError("model file " + path + " is empty");
  size_t pos = data.find('\n');
  if (pos == std::string::npos || data.compare(0, sizeof kMagic - 1, kMagic) != 0)
    throw ModelError("model file " + path + " is not a lifelong_nav model (bad magic)");
  {
    std::istringstream first(data.substr(sizeof kMagic - 1, pos - (sizeof kMagic - 1)));
    int version = -1;
    if (!(first >> version))
      throw ModelError("model file " + path + ": bad version line");
    if (version != kModelFileVersion)
      throw ModelError("model file " + path + " has format version " + std::to_string(version) +
                       ", this build reads version " + std::to_string(kModelFileVersion));
  }
  std::map<std::string, std::string> kv;
  size_t line_start = pos + 1;
  size_t checksum_line = std::string::npos;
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
    const size_t eq = line.find('=');
    if (eq == std::string::npos || line.size() > 4096)
      throw ModelError("model file " + path + ": corrupted header line '" + line.substr(0, 80) + "'");
    if (line.compare(0, eq, "checksum") == 0)
      checksum_line = line_start;
    kv[line.substr(0, eq)] = line.substr(eq + 1);
    line_start = nl + 1;
  }
  if (!ended || checksum_line == std::string::npos)
    throw ModelError("model file " + path + " is truncated (header incomplete)");

  Model model{ModelInfo(), Mlp(MlpShape{1, 1, 1})};
  ModelInfo& info = model.info;
  info.map_name = kv["map"];
  info.fingerprint = kv["fingerprint"];
  info.profile = kv["profile"];
  info.config = kv.count("config") ? kv["config"] : "";
  info.num_states = parseNumber<int>(kv, "states", path);
  info.num_goals = parseNumber<int>(kv, "goals", path);
  info.shape.inputs = parseNumber<int>(kv, "inputs", path);
  info.shape.hidden = parseNumber<int>(kv, "hidden", path);
  info.shape.outputs = parseNumber<int>(kv, "outputs", path);
  info.fixed_goal = parseNumber<int>(kv, "fixed_goal", path);
  info.seed = parseNumber<uint64_t>(kv, "seed", path);
  info.episodes = parseNumber<int64_t>(kv, "episodes", path);
  info.env_steps = parseNumber<int64_t>(kv, "env_steps", path);
  info.updates = parseNumber<int64_t>(kv, "updates", path);
  info.test_success_rate = parseNumber<double>(kv, "test_success_rate", path);
  const size_t params = parseNumber<size_t>(kv, "params", path);
  if (info.shape.inputs <= 0 || info.shape.hidden <= 0 || info.shape.outputs <= 0 || info.shape.inputs > 1000000 ||
      info.shape.hidden > 100000 || info.shape.outputs > 64)
    throw ModelError("model file " + path + ": implausible network shape (corrupted header)");
  const MlpLayout layout(info.shape);
  if (layout.total != params)
    throw ModelError("model file " + path + ": parameter count " + std::to_string(params) +
                     " does not match the network shape (corrupted header)");
  const size_t payload_bytes = params * sizeof(float);
  const size_t have = data.size() - line_start;
  if (have < payload_bytes)
    throw ModelError("model file " + path + " is truncated: " + std::to_string(have) + " of " +
                     std::to_string(payload_bytes) + " parameter bytes");
  if (have > payload_bytes)
    throw ModelError("model file " + path + " is corrupted: " + std::to_string(have - payload_bytes) +
                     " unexpected trailing bytes");
  const uint64_t sum = fnv1a(data.data() + line_start, payload_bytes, fnv1a(data.data(), checksum_line));
  if (hex64(sum) != kv["checksum"])
    throw ModelError("model file " + path + " is corrupted (checksum mismatch)");
  if (!littleEndian())
    throw ModelError("model file " + path + ": only little-endian hosts are supported");
  Mlp net(info.shape);
  std::memcpy(net.params().data(), data.data() + line_start, payload_bytes);
  model.network = std::move(net);
  return model;
}

void checkModelMatchesMap(const ModelInfo& info, const TopoMap& map, const std::string& model_path)
{
  const std::string fp = map.fingerprint();
  if (info.fingerprint != fp || info.num_states != map.numStates() || info.num_goals != map.numGoals())
    throw ModelError("model " + model_path + " was trained for map '" + info.map_name + "' (" +
                     std::to_string(info.num_states) + " states, " + std::to_string(info.num_goals) +
                     " goals, fingerprint " + info.fingerprint.substr(0, 12) + "), not for map '" + map.name() + "' (" +
                     map.source() + ", " + std::to_string(map.numStates()) + " states, " +
                     std::to_string(map.numGoals()) + " goals, fingerprint " + fp.substr(0, 12) + ")");
  const int want_inputs = info.fixed_goal >= 0 ? map.numStates() : map.numStates() + map.numGoals();
  if (info.shape.inputs != want_inputs || info.shape.outputs != 4)
    throw ModelError("model " + model_path + ": network shape does not fit map '" + map.name() + "'");
}
}  // namespace lifelong_nav
