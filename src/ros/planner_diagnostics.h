/// @file planner_diagnostics.h
/// dqn_planner's statuses on /diagnostics through diagnostic_updater (rules in docs/ros_api.md, "Diagnostics" of
/// dqn_planner): the model served and its test success, training, the robot's transform and node, the drive, and
/// blocked edges. The planner hands over what it knows in a PlannerHealth at each update.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <functional>
#include <memory>
#include <string>

#include "lifelong_nav/planner.h"

namespace lifelong_nav
{
/// What the planner knows at one diagnostics update.
struct PlannerHealth
{
  std::shared_ptr<const RoutePlanner> served;
  // training
  bool training = false;        ///< a train job is running
  int episode = 0, episodes = 0;
  double train_test_success = -1.0;  ///< at the job's last evaluation, -1 before the first
  bool has_last_job = false;    ///< a job has ended since start-up
  bool last_job_ok = true;      ///< it ran to its end (swapped or not) or was cancelled
  std::string last_job_message;
  // the robot
  bool has_pose = false;
  double tf_age = 0.0;          ///< s since the robot's transform's stamp
  std::string tf_error;
  std::string node;             ///< the node within ~node_tolerance, "" off the graph
  std::string nearest;          ///< the nearest node (when off the graph)
  double nearest_distance = 0.0;
  // the drive
  bool driving = false;
  std::string hold_reason;      ///< why the follower holds the robot now (FollowerStatus.stop_reason)
  std::string last_outcome;     ///< the last navigate goal's result message
  bool last_outcome_ok = true;
  // blocked corridors (Blockages, blockages.h)
  int blocked_count = 0;
  std::string blocked_detail;   ///< "V1-V2 (relearning), V3-D5 (cut)"
};

class PlannerDiagnostics
{
public:
  /// `health` is called once per update, on the caller's thread. `tf_max_age`: s, the robot's transform older than
  /// this is a WARN.
  PlannerDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& pnh, std::function<PlannerHealth()> health,
                     double tf_max_age);

  /// Publish when the updater's period (~diagnostic_period, 1 s) has passed; call it often.
  void update();

private:
  void diagModel(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagTraining(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagRobot(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagDrive(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagBlocked(diagnostic_updater::DiagnosticStatusWrapper& stat);

  std::function<PlannerHealth()> health_fn_;
  PlannerHealth health_;
  double tf_max_age_;
  diagnostic_updater::Updater updater_;
  const RoutePlanner* evaluated_ = nullptr;  ///< the planner whose test success is cached
  double test_success_ = 0.0;
  int test_pairs_ = 0, test_successes_ = 0;
};
}  // namespace lifelong_nav
