// sim_bench: real-time factor of the Bullet world (no ROS) at ~real_time_factor 0, i.e. stepping as fast
// as possible, with the lidar on. The robot wanders: full speed ahead, turning away when the lidar sees
// a wall closer than 0.5 m in front, so physics, contacts and ray casts are all exercised.
//
//   sim_bench [--physics-rate HZ] [--scan-rate HZ] [--seconds SIM_S] WORLD.yaml [WORLD.yaml ...]
//
// Prints one JSON object per world on stdout. Timings are not assertions: see bench/run_sim_bench.sh.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lifelong_nav/sim/world.h"

namespace
{
using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d)
{
  return std::chrono::duration<double>(d).count();
}

int usage()
{
  std::fprintf(stderr, "usage: sim_bench [--physics-rate HZ] [--scan-rate HZ] [--seconds SIM_S] WORLD.yaml...\n");
  return 2;
}

struct Options
{
  double physics_rate = 200.0, scan_rate = 5.0, sim_seconds = 600.0;
  std::vector<std::string> worlds;
};

// False on a bad command line (the caller prints the usage).
bool parseOptions(int argc, char** argv, Options& o)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&](double& out) {
      if (i + 1 >= argc)
        return false;
      char* end = nullptr;
      out = std::strtod(argv[++i], &end);
      return end != argv[i] && *end == '\0' && std::isfinite(out) && out > 0.0;
    };
    if (a == "--physics-rate" || a == "--scan-rate" || a == "--seconds")
    {
      double v = 0.0;
      if (!value(v))
        return false;
      (a == "--physics-rate" ? o.physics_rate : a == "--scan-rate" ? o.scan_rate : o.sim_seconds) = v;
    }
    else if (!a.empty() && a[0] == '-')
      return false;
    else
      o.worlds.push_back(a);
  }
  return !o.worlds.empty();
}

// Wander: nearest return within ±30° of the front decides between driving and turning.
void wander(lifelong_nav::sim::World& world, const std::vector<float>& ranges, bool& turning)
{
  float front = INFINITY;
  for (int k = -30; k <= 30; ++k)
  {
    const float r = ranges[static_cast<size_t>((k + 360) % 360)];
    if (r < 0.0f)  // -inf: closer than range_min
      front = 0.0f;
    else
      front = std::min(front, r);
  }
  turning = front < (turning ? 0.8f : 0.5f);
  world.setCommand(turning ? 0.0 : 0.22, turning ? 1.5 : 0.0);
}

// One world's run: its JSON line on stdout.
void benchWorld(const std::string& path, const Options& o)
{
  const double dt = 1.0 / o.physics_rate;
  const long steps = std::lround(o.sim_seconds * o.physics_rate);
  const long steps_per_scan = std::max(1L, std::lround(o.physics_rate / o.scan_rate));
  const lifelong_nav::sim::WorldSpec spec = lifelong_nav::sim::loadWorldFile(path);
  const auto t_build = Clock::now();
  lifelong_nav::sim::World world(spec);
  const double build_s = seconds(Clock::now() - t_build);
  std::vector<float> ranges;
  Clock::duration physics{}, lidar{};
  long scans = 0;
  bool turning = false;
  world.scan(ranges);
  const auto t0 = Clock::now();
  for (long i = 0; i < steps; ++i)
  {
    const auto a = Clock::now();
    world.step(dt);
    const auto b = Clock::now();
    physics += b - a;
    if (i % steps_per_scan == 0)
    {
      world.scan(ranges);
      lidar += Clock::now() - b;
      ++scans;
      wander(world, ranges, turning);
    }
  }
  const double wall_s = seconds(Clock::now() - t0);
  const auto pose = world.robot().pose;
  std::printf(
      "{\"world\": \"%s\", \"walls\": %zu, \"obstacles\": %zu, \"physics_rate_hz\": %g, "
      "\"scan_rate_hz\": %g, \"beams\": %d, \"sim_s\": %.3f, \"wall_s\": %.4f, \"real_time_factor\": %.1f, "
      "\"us_per_step\": %.3f, \"us_per_scan\": %.2f, \"steps\": %ld, \"scans\": %ld, \"contacts\": %u, "
      "\"build_ms\": %.2f, \"final_pose\": [%.3f, %.3f, %.3f]}\n",
      path.c_str(), spec.walls.size(), spec.obstacles.size(), o.physics_rate, o.scan_rate, world.config().lidar.beams,
      world.time(), wall_s, world.time() / wall_s, 1e6 * seconds(physics) / static_cast<double>(steps),
      1e6 * seconds(lidar) / static_cast<double>(std::max(1L, scans)), steps, scans, world.contactCount(),
      1e3 * build_s, pose.x, pose.y, pose.yaw);
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv)
{
  Options options;
  if (!parseOptions(argc, argv, options))
    return usage();
  for (const std::string& path : options.worlds)
  {
    try
    {
      benchWorld(path, options);
    }
    catch (const std::exception& e)
    {
      std::fprintf(stderr, "sim_bench: %s\n", e.what());
      return 2;
    }
  }
  return 0;
}
