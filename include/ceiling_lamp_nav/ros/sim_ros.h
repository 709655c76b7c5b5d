#pragma once
//! @file sim_ros.h
//! @brief SimRos (params, topics, tf, services) around the ROS-free Simulator; its messages are
//! built by sim_conversions.h (shared with the scenario recorder).

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/ros/sim_conversions.h"
#include "ceiling_lamp_nav/SetResolution.h"
#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/sim/simulator.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <image_transport/image_transport.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The simulator in a nodelet manager: cmd_vel (or the scenario's scripted path) in;
//! camera/image_raw + camera_info, joint_states, ground_truth/pose, tf map -> ground_truth and the
//! camera mount on /tf_static out; camera/set_resolution; real time on a WallTimer, or faster
//! publishing /clock itself. Parameters: config/sim.yaml.
class SimRos
{
public:
  SimRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~SimRos();

private:
  void tickCb(const ros::WallTimerEvent& ev);
  void cmdVelCb(const geometry_msgs::TwistConstPtr& msg);
  bool setResolutionCb(SetResolution::Request& req, SetResolution::Response& res);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  ros::Time toRos(double sim_t) const;
  void publishDue(double sim_t);
  //! @brief ~wait_for_subscribers (space- or comma-separated topics) and ~wait_timeout.
  void readWaitParams();
  //! @brief True once every ~wait_for_subscribers topic has a subscriber (the sim's own topics:
  //! a connected one; others: one registered at the master); else names those without in `missing`.
  bool subscribersReady(std::string* missing) const;
  //! @brief Before the start: true to start now (ready, or waited ~wait_timeout); logs the wait.
  bool readyToStart(const ros::WallTime& now);

  ros::NodeHandle nh_, pnh_;
  SimNames names_;
  std::unique_ptr<Simulator> sim_;
  std::mutex mutex_;  //!< the simulator and the queues: timer, cmd_vel and service run on several threads
  image_transport::ImageTransport it_;
  image_transport::CameraPublisher camera_pub_;
  ros::Publisher joint_pub_, truth_pub_, truth_lamps_pub_, clock_pub_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer resolution_srv_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster tf_static_;
  ros::WallTimer timer_;
  diagnostic_updater::Updater diagnostics_;

  struct Pending
  {
    double publish_time;
    sensor_msgs::ImagePtr image;
    sensor_msgs::CameraInfoPtr info;
    LampArrayPtr lamps;
  };
  std::deque<Pending> pending_;

  bool publish_clock_ = false;
  double rate_ = 1.0;           //!< sim seconds per wall second
  double period_ = 0.01;        //!< wall s between ticks
  double cmd_timeout_ = 0.5;    //!< (s) a stale cmd_vel stops the base
  double last_cmd_t_ = -1e300;
  bool started_ = false;
  std::vector<std::string> wait_for_;  //!< resolved topics that need a subscriber before the start
  double wait_timeout_ = 30.0;         //!< (wall s) then the simulation starts anyway
  ros::WallTime wait_start_, last_wait_check_;
  ros::WallTime wall_start_;
  ros::Time ros_start_;
  double sim_start_ = 0.0;
  uint64_t frames_published_ = 0, frames_since_diag_ = 0;
  ros::WallTime last_diag_;
  double measured_fps_ = 0.0;
};

}  // namespace ceiling_lamp_nav
