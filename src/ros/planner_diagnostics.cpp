#include "planner_diagnostics.h"

#include <diagnostic_msgs/DiagnosticStatus.h>

#include <cstdio>

#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
std::string fixed(double v, int digits = 2)
{
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}
}  // namespace

PlannerDiagnostics::PlannerDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& pnh,
                                       std::function<PlannerHealth()> health, double tf_max_age)
  : health_fn_(std::move(health)), tf_max_age_(tf_max_age), updater_(nh, pnh)
{
  updater_.setHardwareID("dqn_planner");
  updater_.add("model", this, &PlannerDiagnostics::diagModel);
  updater_.add("training", this, &PlannerDiagnostics::diagTraining);
  updater_.add("robot", this, &PlannerDiagnostics::diagRobot);
  updater_.add("navigate", this, &PlannerDiagnostics::diagDrive);
  updater_.add("blocked edges", this, &PlannerDiagnostics::diagBlocked);
}

void PlannerDiagnostics::update()
{
  health_ = health_fn_();
  updater_.update();
}

void PlannerDiagnostics::diagModel(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  const auto& planner = health_.served;
  if (!planner)
  {
    stat.summary(DiagnosticStatus::ERROR, "no model served");
    return;
  }
  if (evaluated_ != planner.get())
  {
    // Once per served model: a test evaluation plays every (start, goal) pair (bounded, docs/ros_api.md).
    const EvaluationResult e = planner->evaluate();
    evaluated_ = planner.get();
    test_success_ = e.testSuccessRate();
    test_pairs_ = e.pairs;
    test_successes_ = e.successes;
  }
  stat.add("model", planner->modelPath());
  stat.add("map", printable(planner->map().name()));
  stat.add("map file", planner->map().source());
  stat.add("test success", fixed(test_success_, 3));
  stat.add("test pairs reaching their goal", std::to_string(test_successes_) + " of " + std::to_string(test_pairs_));
  const std::string what = "test success " + fixed(test_success_, 3) + " on " + printable(planner->map().name());
  if (test_pairs_ > 0 && test_successes_ == test_pairs_)
    stat.summary(DiagnosticStatus::OK, what);
  else if (test_successes_ > 0)
    stat.summary(DiagnosticStatus::WARN, what + ": some goals' routes loop or leave the map and are refused");
  else
    stat.summary(DiagnosticStatus::ERROR, what + ": no goal but Home can be driven to");
}

void PlannerDiagnostics::diagTraining(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  stat.add("running", health_.training ? "yes" : "no");
  if (health_.training)
  {
    stat.add("episode", std::to_string(health_.episode) + " of " + std::to_string(health_.episodes));
    stat.add("test success at the last evaluation",
             health_.train_test_success < 0 ? std::string("-") : fixed(health_.train_test_success, 3));
  }
  if (health_.has_last_job)
    stat.add("last job", printable(health_.last_job_message, 300));
  if (health_.training)
    stat.summary(DiagnosticStatus::OK, "training: episode " + std::to_string(health_.episode) + " of " +
                                           std::to_string(health_.episodes));
  else if (health_.has_last_job && !health_.last_job_ok)
    stat.summary(DiagnosticStatus::WARN, "the last train job failed: " + printable(health_.last_job_message, 200));
  else
    stat.summary(DiagnosticStatus::OK, "idle");
}

void PlannerDiagnostics::diagRobot(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  if (!health_.has_pose)
  {
    stat.add("error", health_.tf_error);
    stat.summary(DiagnosticStatus::ERROR, "no robot transform: navigate goals are refused");
    return;
  }
  stat.add("tf age (s)", fixed(health_.tf_age));
  stat.add("tf_max_age (s)", fixed(tf_max_age_));
  stat.add("node", health_.node.empty() ? "none (off the graph)" : health_.node);
  if (health_.node.empty() && !health_.nearest.empty())
    stat.add("nearest node", health_.nearest + " at " + fixed(health_.nearest_distance) + " m");
  const std::string where = health_.node.empty()
                                ? "off the graph, " + fixed(health_.nearest_distance) + " m from " + health_.nearest
                                : "at " + health_.node;
  if (health_.tf_age > tf_max_age_)
    stat.summary(DiagnosticStatus::WARN, "robot transform " + fixed(health_.tf_age) + " s old (over ~tf_max_age); " +
                                             where);
  else
    stat.summary(DiagnosticStatus::OK, where + "; transform " + fixed(health_.tf_age) + " s old");
}

void PlannerDiagnostics::diagDrive(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  stat.add("driving", health_.driving ? "yes" : "no");
  if (!health_.hold_reason.empty())
    stat.add("the follower holds the robot", health_.hold_reason);
  if (!health_.last_outcome.empty())
    stat.add("last goal", printable(health_.last_outcome, 300));
  if (health_.driving && !health_.hold_reason.empty())
    stat.summary(DiagnosticStatus::WARN, "the follower holds the robot: " + health_.hold_reason);
  else if (health_.driving)
    stat.summary(DiagnosticStatus::OK, "driving");
  else if (!health_.last_outcome_ok)
    stat.summary(DiagnosticStatus::WARN, "the last goal failed: " + printable(health_.last_outcome, 200));
  else
    stat.summary(DiagnosticStatus::OK, "idle");
}

void PlannerDiagnostics::diagBlocked(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  stat.add("count", health_.blocked_count);
  if (!health_.blocked_detail.empty())
    stat.add("edges", health_.blocked_detail);
  if (health_.blocked_count > 0)
    stat.summary(DiagnosticStatus::WARN, std::to_string(health_.blocked_count) + " blocked edge(s)" +
                                             (health_.blocked_detail.empty() ? "" : " (" + health_.blocked_detail + ")"));
  else
    stat.summary(DiagnosticStatus::OK, "no blocked edges");
}
}  // namespace lifelong_nav
