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
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "planner_bench", ros::init_options::AnonymousName);
  const int calls = argc > 1 ? std::max(1, std::atoi(argv[1])) : 1000;
  const int goals = argc > 2 ? std::max(0, std::atoi(argv[2])) : 20;
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();

  std::string map_path;
  const std_msgs::String::ConstPtr served =
      ros::topic::waitForMessage<std_msgs::String>("/dqn_planner/served_map", nh, ros::Duration(120.0));
  if (!served)
  {
    std::fprintf(stderr, "planner_bench: no /dqn_planner/served_map\n");
    return 3;
  }
  const lifelong_nav::TopoMap map = lifelong_nav::TopoMap::load(served->data);
  std::vector<std::string> starts{ map.stateName(map.home()) }, dests;
  for (int g : map.goals())
  {
    starts.push_back(map.stateName(g));
    dests.push_back(map.stateName(g));
  }

  // 1. plan round trips.
  ros::service::waitForService("/dqn_planner/plan", ros::Duration(120.0));
  ros::ServiceClient plan = nh.serviceClient<lifelong_nav::Plan>("/dqn_planner/plan", true);
  std::mt19937 rng(1);
  std::vector<double> us;
  int failed = 0;
  for (int i = 0; i < calls + 50; ++i)
  {
    lifelong_nav::Plan srv;
    srv.request.start = starts[rng() % starts.size()];
    do
      srv.request.goal = dests[rng() % dests.size()];
    while (srv.request.goal == srv.request.start);
    const auto t0 = Clock::now();
    const bool ok = plan.call(srv);
    const double dt = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (i >= 50)  // the first calls warm the connection and the caches
    {
      us.push_back(dt);
      failed += !(ok && srv.response.success);
    }
  }

  // 2. goal accepted -> first non-zero cmd_vel.
  CmdWatch watch;
  ros::Subscriber cmd = nh.subscribe("/cmd_vel", 10, &CmdWatch::onCmd, &watch,
                                     ros::TransportHints().tcpNoDelay());
  actionlib::SimpleActionClient<lifelong_nav::NavigateAction> nav("/dqn_planner/navigate", false);
  nav.waitForServer(ros::Duration(120.0));
  std::vector<double> wall_ms, sim_ms;
  int no_motion = 0;
  for (int i = 0; i < goals; ++i)
  {
    lifelong_nav::NavigateGoal goal;
    goal.goal = dests[rng() % dests.size()];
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
    nav.sendGoal(goal, actionlib::SimpleActionClient<lifelong_nav::NavigateAction>::SimpleDoneCallback(),
                 [&] { active = true; });
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    bool moved = false;
    while (Clock::now() < deadline && ros::ok())
    {
      {
        std::lock_guard<std::mutex> lock(watch.mutex);
        if (watch.seen && active)
        {
          wall_ms.push_back(std::chrono::duration<double, std::milli>(watch.wall - accepted_wall).count());
          sim_ms.push_back((watch.sim - accepted_sim).toSec() * 1e3);
          moved = true;
          break;
        }
      }
      if (nav.getState().isDone())
        break;  // already there, or refused
      ros::WallDuration(0.0005).sleep();
    }
    no_motion += !moved;
    nav.cancelGoal();
    nav.waitForResult(ros::Duration(10.0));
    ros::WallDuration(0.3).sleep();
  }
  std::printf("{\"map\":\"%s\",\"states\":%d,\"plan_calls\":%zu,\"plan_failed\":%d,\"plan_p50_us\":%.1f,"
              "\"plan_p99_us\":%.1f,\"plan_max_us\":%.1f,\"goals\":%zu,\"goals_without_motion\":%d,"
              "\"first_cmd_wall_ms_p50\":%.2f,\"first_cmd_wall_ms_max\":%.2f,\"first_cmd_sim_ms_p50\":%.2f,"
              "\"first_cmd_sim_ms_max\":%.2f}\n",
              map.name().c_str(), map.numStates(), us.size(), failed, percentile(us, 0.5), percentile(us, 0.99),
              percentile(us, 1.0), wall_ms.size(), no_motion, percentile(wall_ms, 0.5), percentile(wall_ms, 1.0),
              percentile(sim_ms, 0.5), percentile(sim_ms, 1.0));
  return 0;
}
