// validate_map FILE — check a topological map against the contract and print its counts as JSON.
#include <iostream>
#include <string>

#include "lifelong_nav/json.h"
#include "lifelong_nav/topo_map.h"

namespace
{
void usage(std::ostream& os)
{
  os << "usage: validate_map FILE.yaml\n"
        "Validates a lifelong_nav topological map and prints one JSON line:\n"
        "  {\"valid\", \"name\", \"nodes\", \"states\", \"goals\", \"waypoints\", \"depth\", ...}\n"
        "Exit 0 when valid, 2 with a message naming the file and node when not.\n";
}
}  // namespace

int main(int argc, char** argv)
{
  using namespace lifelong_nav;
  if (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))
  {
    usage(std::cout);
    return 0;
  }
  if (argc != 2)
  {
    std::cerr << "validate_map: expected exactly one map file\n";
    usage(std::cerr);
    return 2;
  }
  try
  {
    const TopoMap map = TopoMap::load(argv[1]);
    std::vector<std::string> goals;
    for (int g : map.goals())
      goals.push_back(map.stateName(g));
    JsonObject json;
    json.add("valid", true)
        .add("file", std::string(argv[1]))
        .add("name", map.name())
        .add("frame_id", map.frameId())
        .add("nodes", map.numNodes())
        .add("states", map.numStates())
        .add("goals", map.numGoals())
        .add("destinations", map.numGoals())
        .add("waypoints", map.numWaypoints())
        .add("depth", map.depth())
        .add("input_size", map.numStates() + map.numGoals())
        .add("goal_names", goals)
        .add("world", map.worldPath())
        .add("fingerprint", map.fingerprint());
    std::cout << json.str() << std::endl;
    return 0;
  }
  catch (const LifelongNavError& e)
  {
    std::cerr << "validate_map: " << e.what() << std::endl;
    std::cout << JsonObject().add("valid", false).add("file", std::string(argv[1])).add("error", e.what()).str()
              << std::endl;
    return 2;
  }
}
