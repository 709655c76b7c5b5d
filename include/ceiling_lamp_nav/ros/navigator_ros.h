#pragma once
//! @file navigator_ros.h
//! @brief The navigator in the nodelet manager (the paper's section IV): the `navigate` action
//! (and `navigate/goal_node`, rviz's `move_base_simple/goal`), the mission on the graph, the
//! hop-by-hop reference for the base controller recomputed after every lamp correction, the
//! speed limit from the camera and the measured image rate, and the two resolution stages. The
//! planning is the ROS-free navigation/ core; this class moves messages, reads tf and keeps the
//! goal's bookkeeping. Parameters: config/navigation.yaml.

#include "ceiling_lamp_nav/BaseControllerStatus.h"
#include "ceiling_lamp_nav/BaseReference.h"
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/NavigateAction.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/navigation/navigation_params.h"

#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace ceiling_lamp_nav
{

class NavigatorRos
{
public:
  //! @brief Reads parameters and the map, subscribes (a goal sent before the robot is localized
  //! is kept and started once it is), starts the action server. With invalid parameters or map
  //! it logs every problem, refuses goals and reports ERROR on /diagnostics.
  NavigatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "navigator");
  ~NavigatorRos();
  NavigatorRos(const NavigatorRos&) = delete;
  NavigatorRos& operator=(const NavigatorRos&) = delete;

private:
  using Server = actionlib::SimpleActionServer<NavigateAction>;

  //! A goal being worked on.
  struct ActiveGoal
  {
    std::string goal;
    double start = 0.0;               // ros time (s)
    std::optional<Mission> mission;
    MissionProgress progress;
    Trajectory trajectory;
    bool trajectory_valid = false;
    double trajectory_time = -1.0;
    bool approach = false;            // posture stabilisation phase
    double unlocalized_since = -1.0;  // ros time the robot became LOST / not localized
    std::vector<std::string> passed;  // lamp ids passed, in order
    bool high_resolution = false;     // high resolution asked for
    std::string behaviour = "waiting_for_localization";
  };

  void readParams();
  //! Accepts new goals and handles cancels: the action server is polled from the timer only, so
  //! its lock and mutex_ never nest the other way round.
  void pollServer(double now);
  //! Ends the running goal as preempted, its result saying `message` (with lamps passed, duration).
  void preemptActive(const std::string& message, double now);
  void startGoal(const std::string& goal, double now);
  void goalNodeCb(const std_msgs::StringConstPtr& msg);
  void navGoalCb(const geometry_msgs::PoseStampedConstPtr& msg);
  void poseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg);
  void statusCb(const LocalizationStatusConstPtr& msg);
  void lampsCb(const LampArrayConstPtr& msg);
  void visionLampsCb(const LampArrayConstPtr& msg);
  void cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg);
  void baseStatusCb(const BaseControllerStatusConstPtr& msg);
  void timerCb(const ros::TimerEvent& e);

  // --- the goal's steps (mutex_ held) ---
  //! Sends `node` to the action server as a goal of its own, unless it repeats the goal already
  //! pending or running (a latched navigate/goal_node can arrive twice on one connection): a
  //! repeat would cancel that goal and restart it.
  void sendGoal(const std::string& node, const std::string& via);
  void tick(double now);
  bool localized() const;
  bool planMissionNow(double now);
  void updateProgress();
  void planTrajectory(double now);
  void finish(bool arrived, const std::string& message, double now);
  void publishReference(double now);
  void publishHold();
  void publishPath();
  void publishFeedback(double now);
  void requestResolution(const std::string& mode);
  CameraView cameraView();
  ProcessingRate processingRate() const;
  std::vector<int> remainingNodes() const;  //!< node indices still ahead, in order
  double distanceToGo() const;

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  NavigationParams params_;
  std::vector<std::string> errors_;
  std::unique_ptr<MapQueries> queries_;
  double lamp_plane_ = 0.0;  //!< most common lamp height of the map (m)

  std::mutex mutex_;  // guards everything below (callbacks, timer and action server threads)
  std::optional<ActiveGoal> active_;
  std::optional<Pose2d> pose_;
  double pose_sigma_ = 0.0;       // m, largest axis
  double last_correction_pose_dist_ = 0.0;  // m driven (estimate) since the last lamp correction
  std::optional<Pose2d> prev_pose_;
  LocalizationStatus status_;
  bool have_status_ = false;
  bool correction_ = false;       // a lamp correction since the last trajectory
  double prev_since_last_lamp_ = 1e9;
  std::set<std::string> identified_;  // lamp ids the localization identified during the goal
  BaseControllerStatus base_status_;
  bool have_base_status_ = false;
  std::optional<sensor_msgs::CameraInfo> camera_info_;
  std::deque<double> lamp_times_;     // receive times of vision/lamps (processed images)
  std::deque<double> lamp_delays_;    // receive time minus image stamp
  std::string resolution_ = "low";
  double last_feedback_ = -1e9, last_hold_ = -1e9;
  uint64_t goal_seq_ = 0;
  std::string pending_goal_;     // goal node sent to the server by sendGoal and not accepted yet
  double pending_since_ = -1e9;  // ros time it was sent (s); a pending goal expires after 2 s
  struct Stats
  {
    uint64_t goals = 0, arrived = 0, aborted = 0, preempted = 0, replans = 0, hops = 0, resolution_failures = 0;
    std::string last_result;
  } stats_;

  std::atomic<bool> resolution_busy_{ false };
  std::thread resolution_thread_;

  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<Server> server_;
  ros::Subscriber goal_node_sub_, nav_goal_sub_, pose_sub_, status_sub_, lamps_sub_, vision_sub_, info_sub_,
      base_sub_;
  ros::Publisher goal_pub_, reference_pub_, path_pub_, markers_pub_;
  diagnostic_updater::Updater updater_;
  ros::Timer timer_;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
};

}  // namespace ceiling_lamp_nav
