// libFuzzer target: TopoMap::fromYaml on arbitrary bytes. The only allowed failure is a MapError; any other
// exception, a crash, a leak or undefined behaviour is a finding (ASan + UBSan, cmake/fuzz.cmake).
#include <cstddef>
#include <cstdint>
#include <string>

#include "lifelong_nav/text.h"
#include "lifelong_nav/topo_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  try
  {
    const lifelong_nav::TopoMap map = lifelong_nav::TopoMap::fromYaml(text, "fuzz.yaml");
    // A map that loads satisfies the contract of docs/map_format.md.
    if (map.numNodes() < 2 || map.numGoals() < 1 || map.home() < 0 || map.fingerprint().size() != 16)
      __builtin_trap();
    for (int s = 0; s < map.numNodes(); ++s)
    {
      if (!lifelong_nav::isValidName(map.node(s).name))
        __builtin_trap();
      // A tree map: every node but Home has a parent. A graph map: every node has an edge, at most kMaxDegree.
      if (!map.isGraph() && s != map.home() && map.parent(s) < 0)
        __builtin_trap();
      const size_t degree = map.slots(s).size();
      if (map.isGraph() && (degree < 1 || degree > static_cast<size_t>(lifelong_nav::kMaxDegree)))
        __builtin_trap();
    }
    if (static_cast<int>(map.edges().size()) != map.numNodes() - 1 + map.numCycles())
      __builtin_trap();
  }
  catch (const lifelong_nav::MapError& e)
  {
    if (lifelong_nav::firstInvalidUtf8(e.what()) != std::string::npos)
      __builtin_trap();  // messages are printable(): valid UTF-8 whatever the input
  }
  return 0;
}
