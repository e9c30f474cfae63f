// libFuzzer target: sim::parseWorldYaml on arbitrary bytes, then a Bullet world built from what loads, stepped and
// scanned. Allowed failures: WorldError. A world that loads must keep the robot's pose finite: the physics rule
// (physicsCanHold, world_file.h) exists so that Bullet's single precision never turns a pose into inf or NaN.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lifelong_nav/sim/world.h"
#include "lifelong_nav/sim/world_file.h"
#include "lifelong_nav/text.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  using namespace lifelong_nav;
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::WorldSpec spec;
  try
  {
    spec = sim::parseWorldYaml(text, "fuzz_world.yaml");
  }
  catch (const WorldError& e)
  {
    if (firstInvalidUtf8(e.what()) != std::string::npos)
      __builtin_trap();
    return 0;
  }
  if (spec.walls.size() + spec.obstacles.size() > 200)
    return 0;  // the physics is not what is fuzzed; keep each input fast
  try
  {
    sim::World world(spec);
    std::vector<float> ranges;
    world.setCommand(0.22, 1.0);
    for (int i = 0; i < 20; ++i)
      world.step(0.01);
    world.scan(ranges);
    const sim::Pose2D p = world.robot().pose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw))
      __builtin_trap();
  }
  catch (const WorldError&)
  {
    // a spawn pose inside a wall: refused when the world is built
  }
  return 0;
}
