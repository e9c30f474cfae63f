// planner_bench: how fast the running planner stack answers (bench/run_planner_bench.sh starts the stack).
//   planner_bench CALLS GOALS
// 1. dqn_planner/plan round trip over CALLS calls (persistent connection, loopback) on random (start, goal) pairs of
//    the served map: p50, p99, max in microseconds.
// 2. For GOALS navigate goals: the time from sending the goal (an upper bound of its acceptance: the server accepts
//    it on arrival, before the client hears so) to the first non-zero cmd_vel, in wall and in sim time; each goal is
//    cancelled once the robot moves, and the next goes from where it is.
// The last stdout line is one JSON object.
#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/Twist.h>
#include <lifelong_nav/NavigateAction.h>
#include <lifelong_nav/Plan.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "lifelong_nav/topo_map.h"

namespace
{
using Clock = std::chrono::steady_clock;

double percentile(std::vector<double> v, double p)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[k];
}

struct CmdWatch
{
  std::mutex mutex;
  bool armed = false;
  bool seen = false;
  Clock::time_point wall;
  ros::Time sim;
  void onCmd(const geometry_msgs::Twist::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (armed && !seen && (msg->linear.x != 0.0 || msg->angular.z != 0.0))
    {
      seen = true;
      wall = Clock::now();
      sim = ros::Time::now();
    }
  }
};

// The served map's start names (Home and every destination) and destination names.
struct StateNames
{
  std::vector<std::string> starts, dests;
};

StateNames stateNames(const lifelong_nav::TopoMap& map)
{
  StateNames n;
  n.starts.push_back(map.stateName(map.home()));
  for (int g : map.goals())
  {
    n.starts.push_back(map.stateName(g));
    n.dests.push_back(map.stateName(g));
  }
  return n;
}

// 1. plan round trips: `calls` timed ones (µs) after 50 that warm the connection and the caches.
struct PlanTimes
{
  std::vector<double> us;
  int failed = 0;
};

PlanTimes planRoundTrips(ros::NodeHandle& nh, const StateNames& names, int calls, std::mt19937& rng)
{
  ros::service::waitForService("/dqn_planner/plan", ros::Duration(120.0));
  ros::ServiceClient plan = nh.serviceClient<lifelong_nav::Plan>("/dqn_planner/plan", true);
  PlanTimes times;
  for (int i = 0; i < calls + 50; ++i)
  {
    lifelong_nav::Plan srv;
    srv.request.start = names.starts[rng() % names.starts.size()];
    do
      srv.request.goal = names.dests[rng() % names.dests.size()];
    while (srv.request.goal == srv.request.start);
    const auto t0 = Clock::now();
    const bool ok = plan.call(srv);
    const double dt = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (i >= 50)  // the first calls warm the connection and the caches
    {
      times.us.push_back(dt);
      times.failed += !(ok && srv.response.success);
    }
  }
  return times;
}

// 2. goal accepted -> first non-zero cmd_vel, wall and sim ms, for the goals that moved the robot.
struct MotionTimes
{
  std::vector<double> wall_ms, sim_ms;
  int no_motion = 0;
};

using NavigateClient = actionlib::SimpleActionClient<lifelong_nav::NavigateAction>;

// One goal: sent, timed until the robot moves (or 20 s pass, or the goal ends), then cancelled.
void timeFirstMotion(NavigateClient& nav, CmdWatch& watch, const std::string& dest, MotionTimes& times)
{
  lifelong_nav::NavigateGoal goal;
  goal.goal = dest;
  std::atomic<bool> active{ false };
  Clock::time_point accepted_wall;
  ros::Time accepted_sim;
  {
    std::lock_guard<std::mutex> lock(watch.mutex);
    watch.armed = true;
    watch.seen = false;
  }
  accepted_wall = Clock::now();
  accepted_sim = ros::Time::now();
  nav.sendGoal(goal, NavigateClient::SimpleDoneCallback(), [&] { active = true; });
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  bool moved = false;
  while (Clock::now() < deadline && ros::ok())
  {
    {
      std::lock_guard<std::mutex> lock(watch.mutex);
      if (watch.seen && active)
      {
        times.wall_ms.push_back(std::chrono::duration<double, std::milli>(watch.wall - accepted_wall).count());
        times.sim_ms.push_back((watch.sim - accepted_sim).toSec() * 1e3);
        moved = true;
        break;
      }
    }
    if (nav.getState().isDone())
      break;  // already there, or refused
    ros::WallDuration(0.0005).sleep();
  }
  times.no_motion += !moved;
  nav.cancelGoal();
  nav.waitForResult(ros::Duration(10.0));
  ros::WallDuration(0.3).sleep();
}

MotionTimes firstMotionTimes(ros::NodeHandle& nh, const StateNames& names, int goals, std::mt19937& rng)
{
  CmdWatch watch;
  ros::Subscriber cmd = nh.subscribe("/cmd_vel", 10, &CmdWatch::onCmd, &watch,
                                     ros::TransportHints().tcpNoDelay());
  NavigateClient nav("/dqn_planner/navigate", false);
  nav.waitForServer(ros::Duration(120.0));
  MotionTimes times;
  for (int i = 0; i < goals; ++i)
    timeFirstMotion(nav, watch, names.dests[rng() % names.dests.size()], times);
  return times;
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "planner_bench", ros::init_options::AnonymousName);
  const int calls = argc > 1 ? std::max(1, std::atoi(argv[1])) : 1000;
  const int goals = argc > 2 ? std::max(0, std::atoi(argv[2])) : 20;
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();

  const std_msgs::String::ConstPtr served =
      ros::topic::waitForMessage<std_msgs::String>("/dqn_planner/served_map", nh, ros::Duration(120.0));
  if (!served)
  {
    std::fprintf(stderr, "planner_bench: no /dqn_planner/served_map\n");
    return 3;
  }
  const lifelong_nav::TopoMap map = lifelong_nav::TopoMap::load(served->data);
  const StateNames names = stateNames(map);
  std::mt19937 rng(1);
  const PlanTimes plan = planRoundTrips(nh, names, calls, rng);
  const MotionTimes motion = firstMotionTimes(nh, names, goals, rng);
  const std::vector<double>& us = plan.us;
  std::printf("{\"map\":\"%s\",\"states\":%d,\"plan_calls\":%zu,\"plan_failed\":%d,\"plan_p50_us\":%.1f,"
              "\"plan_p99_us\":%.1f,\"plan_max_us\":%.1f,\"goals\":%zu,\"goals_without_motion\":%d,"
              "\"first_cmd_wall_ms_p50\":%.2f,\"first_cmd_wall_ms_max\":%.2f,\"first_cmd_sim_ms_p50\":%.2f,"
              "\"first_cmd_sim_ms_max\":%.2f}\n",
              map.name().c_str(), map.numStates(), us.size(), plan.failed, percentile(us, 0.5), percentile(us, 0.99),
              percentile(us, 1.0), motion.wall_ms.size(), motion.no_motion, percentile(motion.wall_ms, 0.5),
              percentile(motion.wall_ms, 1.0), percentile(motion.sim_ms, 0.5), percentile(motion.sim_ms, 1.0));
  return 0;
}
