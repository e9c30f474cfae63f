// libFuzzer target: modelFromBytes on arbitrary bytes. Allowed failures: ModelError. A model that loads has a
// network of the shape its header gives, and checking it against a map never fails with anything but ModelError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lifelong_nav/model_file.h"
#include "lifelong_nav/text.h"

namespace
{
const lifelong_nav::TopoMap& tinyMap()
{
  static const lifelong_nav::TopoMap map = lifelong_nav::TopoMap::fromYaml(
      "name: tiny\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
      "  - {name: V1, kind: waypoint, x: 1, y: 0, parent: Home, branch: forward}\n"
      "  - {name: D1, kind: destination, x: 1, y: 1, parent: V1, branch: left}\n"
      "  - {name: V2, kind: waypoint, x: 2, y: 0, parent: V1, branch: forward}\n"
      "  - {name: D2, kind: destination, x: 2, y: -1, parent: V2, branch: right}\n"
      "  - {name: D3, kind: destination, x: 3, y: 0, parent: V2, branch: forward}\n"
      "  - {name: V3, kind: waypoint, x: 1, y: -1, parent: V1, branch: right}\n",
      "tiny");
  return map;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  using namespace lifelong_nav;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try
  {
    const Model m = modelFromBytes(bytes, "fuzz.model");
    if (m.network.numParams() != MlpLayout(m.info.shape).total || m.info.episodes < 0)
      __builtin_trap();
    checkModelMatchesMap(m.info, tinyMap(), "fuzz.model");
  }
  catch (const ModelError& e)
  {
    if (firstInvalidUtf8(e.what()) != std::string::npos)
      __builtin_trap();
  }
  return 0;
}
