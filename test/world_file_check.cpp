// world_file_check FILE — the simulator's world loader (sim::loadWorldFile, as tb3_sim_node's init calls it) on one
// file, without a ROS master: prints {"valid": ...} and exits 0 when the file loads, 2 with the loader's message
// when it does not. Used by test/python/test_entry_points.py.
#include <iostream>
#include <string>

#include "lifelong_nav/sim/world_file.h"

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::cerr << "usage: world_file_check FILE.yaml\n";
    return 2;
  }
  try
  {
    const lifelong_nav::sim::WorldSpec spec = lifelong_nav::sim::loadWorldFile(argv[1]);
    std::cout << "{\"valid\": true, \"walls\": " << spec.walls.size() << ", \"obstacles\": " << spec.obstacles.size()
              << "}" << std::endl;
    return 0;
  }
  catch (const lifelong_nav::LifelongNavError& e)
  {
    std::cerr << "world_file_check: " << e.what() << std::endl;
    std::cout << "{\"valid\": false}" << std::endl;
    return 2;
  }
}
