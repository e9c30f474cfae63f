// validate_map FILE — check a topological map against the contract and print its counts as JSON.
#include <csignal>
#include <iostream>
#include <new>
#include <string>

#include "lifelong_nav/json.h"
#include "lifelong_nav/package_paths.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/topo_map.h"

namespace
{
void usage(std::ostream& os)
{
  os << "usage: validate_map FILE.yaml\n"
        "Validates a lifelong_nav topological map and prints one JSON line:\n"
        "  {\"valid\", \"name\", \"nodes\", \"states\", \"goals\", \"waypoints\", \"depth\", ...}\n"
        "Exit 0 when valid, 2 with a message naming the file and node when not (the last line is then\n"
        "  {\"valid\": false, \"file\", \"error\"}). Every string in the JSON is valid UTF-8: bytes that are not\n"
        "  (and control characters) are shown as \\xNN.\n";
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
  std::signal(SIGPIPE, SIG_IGN);
  const std::string file = printable(argv[1], 4096);
  const auto refuse = [&](const std::string& error) {
    std::cerr << "validate_map: " << printable(error, 8192) << std::endl;
    std::cout << JsonObject().add("valid", false).add("file", file).add("error", printable(error, 8192)).str()
              << std::endl;
    return 2;
  };
  try
  {
    const TopoMap map = TopoMap::load(resolveMapArgument(argv[1]));
    std::vector<std::string> goals;
    for (int g : map.goals())
      goals.push_back(map.stateName(g));
    JsonObject json;
    json.add("valid", true)
        .add("file", file)
        .add("name", printable(map.name(), 4096))
        .add("frame_id", printable(map.frameId(), 4096))
        .add("nodes", map.numNodes())
        .add("states", map.numStates())
        .add("goals", map.numGoals())
        .add("destinations", map.numGoals())
        .add("waypoints", map.numWaypoints())
        .add("depth", map.depth())
        .add("graph", map.isGraph())
        .add("edges", static_cast<int>(map.edges().size()))
        .add("cycles", map.numCycles())
        .add("actions", map.numActions())
        .add("input_size", map.numStates() + map.numGoals())
        .add("goal_names", goals)
        .add("world", printable(map.worldPath(), 8192))
        .add("fingerprint", map.fingerprint());
    std::cout << json.str() << std::endl;
    if (!std::cout)
    {
      std::cerr << "validate_map: cannot write the result to standard output" << std::endl;
      return 2;
    }
    return 0;
  }
  catch (const LifelongNavError& e)
  {
    return refuse(e.what());
  }
  catch (const std::bad_alloc&)
  {
    return refuse(file + ": out of memory while reading the map");
  }
}
