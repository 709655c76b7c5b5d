#pragma once
//! @file base_controller_ros.h
//! @brief The unicycle base controller in the nodelet manager: the navigator's reference
//! (`navigate/reference`) in, `cmd_vel` out at a fixed rate, with the safety supervisor and the
//! limits applied last (so no upstream node can exceed them). The laws and the supervisor are the
//! ROS-free control/unicycle_control.h and control/base_supervisor.h; this class only moves
//! messages and reads tf (map -> base_link, latest). Parameters: config/navigation.yaml.

#include "ceiling_lamp_nav/BaseControllerStatus.h"
#include "ceiling_lamp_nav/BaseReference.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/control/base_supervisor.h"
#include "ceiling_lamp_nav/control/unicycle_control.h"
#include "ceiling_lamp_nav/navigation/navigation_params.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace ceiling_lamp_nav
{

class BaseControllerRos
{
public:
  //! @brief Reads parameters, subscribes, starts the control timer. With invalid parameters it
  //! logs every problem, publishes nothing and reports ERROR on /diagnostics.
  BaseControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "base_controller");
  BaseControllerRos(const BaseControllerRos&) = delete;
  BaseControllerRos& operator=(const BaseControllerRos&) = delete;

private:
  void referenceCb(const BaseReferenceConstPtr& msg);
  void odomCb(const nav_msgs::OdometryConstPtr& msg);
  void statusCb(const LocalizationStatusConstPtr& msg);
  void emergencyStopCb(const std_msgs::BoolConstPtr& msg);
  void timerCb(const ros::TimerEvent& e);
  void tick();  //!< one control step (mutex_ held)
  std::optional<Pose2d> robotPose();
  //! The command the laws ask for now (before the limits), and the status it leaves.
  UnicycleCommand lawCommand(const Pose2d& robot, BaseControllerStatus& status);
  bool atGoal(const Pose2d& robot) const;
  //! At the goal and stopped: true once an estimate from an image taken after the stop still says
  //! so; false while waiting for that image; an estimate outside the tolerances restarts the approach.
  bool confirmArrival(const std::optional<Pose2d>& robot, double now);
  void publish(const UnicycleCommand& cmd);  //!< cmd_vel and the statistics
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  NavigationParams params_;
  std::vector<std::string> errors_;

  std::mutex mutex_;  // guards everything below (callbacks and timer run on the MT handles)
  BaseReference reference_;
  bool have_reference_ = false;
  double reference_time_ = -1e9, odom_time_ = -1e9, status_time_ = -1e9;
  double status_stamp_ = -1e9;    // image time of the last localization status
  double stopped_since_ = -1.0;   // time the base stopped at the goal (-1: not stopped there)
  LocState loc_state_ = LocState::Unknown;
  bool estop_ = false;
  double odom_v_ = 0.0, odom_w_ = 0.0;  // measured base velocity
  PathTracker tracker_;
  CommandLimiter limiter_;
  double last_tick_ = -1.0;
  double holding_since_ = -1.0;  // time the base went to HOLD (zero commands for a while after)
  bool arrived_ = false;         // latched at the goal until a new reference path comes
  SupervisorDecision last_decision_;
  std::string last_stop_logged_;
  struct Stats
  {
    uint64_t commands = 0, stops = 0, tf_failures = 0, bad_references = 0;
    std::string last_tf_error, last_bad_reference;
    double max_v = 0.0, max_w = 0.0;
  } stats_;

  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber ref_sub_, odom_sub_, status_sub_, estop_sub_;
  ros::Publisher cmd_pub_, status_pub_;
  diagnostic_updater::Updater updater_;
  ros::Timer timer_;
};

}  // namespace ceiling_lamp_nav
