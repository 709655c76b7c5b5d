#pragma once
//! @file odometry_ros.h
//! @brief ROS wrapper of WheelOdometry: `joint_states` in, `odom` (nav_msgs/Odometry) and tf
//! `odom -> base_link` out, /diagnostics. All kinematics live in control/wheel_odometry.h; every
//! parameter is documented in config/odometry.yaml.

#include "ceiling_lamp_nav/control/wheel_odometry.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Frame names and the variance put on the axes a planar odometry does not observe.
struct OdometryMsgConfig
{
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  double unobserved_variance = 1e6;  //!< z, roll, pitch (and their rates): "unknown" (m^2, rad^2)
};

//! @brief Fills `msg` from the odometry's state: header (stamp, odom frame), child frame, pose,
//! the 6x6 pose and twist covariances (x, y, yaw blocks from the odometry, unobserved axes
//! large), body-frame twist.
void fillOdometryMsg(const WheelOdometry& odometry, const ros::Time& stamp, const OdometryMsgConfig& config,
                     nav_msgs::Odometry& msg);

//! @brief Params, topics, tf and diagnostics of the odometry nodelet.
class OdometryRos
{
public:
  //! @brief Reads parameters, advertises `odom`, subscribes `joint_states`. Never blocks. With
  //! invalid parameters it logs every problem, subscribes nothing and reports ERROR on /diagnostics.
  OdometryRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "odometry");
  OdometryRos(const OdometryRos&) = delete;
  OdometryRos& operator=(const OdometryRos&) = delete;

  //! @brief The per-message path (public so that tests and tools can drive it without topics).
  void jointStatesCb(const sensor_msgs::JointStateConstPtr& msg);

private:
  //! The wheel joints' indices, or false (counted, logged) when the layout is wrong (mutex_ held).
  bool acceptLayout(const sensor_msgs::JointState& msg, std::size_t* li, std::size_t* ri);
  void timerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::string left_joint_, right_joint_;
  OdometryMsgConfig msg_config_;
  bool publish_tf_ = true;
  double backwards_reset_ = 1.0;  // s
  double min_rate_ = 0.0;         // Hz
  std::string param_error_;
  std::atomic<bool> force_diagnostics_{ false };  // set when time went backwards

  std::mutex mutex_;  // guards everything below (callbacks and timer run on the MT handles)
  std::unique_ptr<WheelOdometry> odometry_;
  struct Stats
  {
    uint64_t received = 0, integrated = 0, missing_joints = 0, malformed = 0, zero_stamp = 0, restarts = 0;
    uint64_t stalls = 0;   // times the odometry went stale (no usable reading for stale_timeout)
    bool stalled = false;
    uint64_t window_integrated = 0;
    int window_jumps_start = 0;
    double window_start = -1.0;  // ros time (s) of the diagnostics window start
    std::string last_missing;    // "expected ..., got [...]"
    std::string last_malformed;
  } stats_;

  ros::Subscriber sub_;
  ros::Publisher pub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  diagnostic_updater::Updater updater_;
  ros::Timer timer_;
};

}  // namespace ceiling_lamp_nav
