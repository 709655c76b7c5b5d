#pragma once
//! @file localization_ros.h
//! @brief ROS wrapper of the localization core: parameters (localization_params.h), topics, tf,
//! diagnostics. Used by LocalizationNodelet; the pending-image queue, the wait for odometry and the
//! estimation live in the core (LocalizationFrontEnd, LampLocalizer), shared with the offline pipeline.
//!
//! In: `vision/lamps` (LampArray, the image's header), `odom` (nav_msgs/Odometry) or tf
//! odom->base_link (`~odom_source`), `camera/camera_info` (intrinsics P of each image, by stamp;
//! P is replaced by the LampArray's own `intrinsics` when the vision nodelet measured the lamps
//! through a grid error map), tf base_link->camera frame (extrinsics, at the image stamp), `initialpose`.
//! Out: `lamps` (the same lamps with `id` filled, same header), `localization/pose`,
//! `localization/graph_position`, `localization/status` (one each per processed image),
//! tf map->odom (image stamp + `~transform_tolerance`), latched `localization/markers`,
//! /diagnostics. Every parameter is documented in config/localization.yaml.
//!
//! Input faults (doc/reliability.md): a lamps message with a non-finite field or more than
//! `~max_lamps` entries is dropped whole (the image still gets its outputs, from the prediction);
//! a non-finite odom is ignored; an odom jump (faster than `~odom_max_speed`) is removed (the
//! odometry continues from its last pose); time going backwards by more than `~time_jump_back`
//! (lamps or odom stamps, or the ROS clock: a bag played again) flushes the waiting images, clears
//! every buffer (tf too) and re-initialises at the start pose, or globally without one. Each is
//! logged (throttled) and counted on /diagnostics.

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/localization/input_checks.h"
#include "ceiling_lamp_nav/localization/localization_front_end.h"
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

class LocalizationRos
{
public:
  //! @brief Reads parameters and the map, advertises and subscribes. Never blocks. On an invalid
  //! map, start node or parameter it subscribes to nothing and startupErrors() lists why.
  LocalizationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "localization");
  ~LocalizationRos();
  LocalizationRos(const LocalizationRos&) = delete;
  LocalizationRos& operator=(const LocalizationRos&) = delete;

  //! @brief Empty when running; otherwise every problem found at start-up (map, start node, params).
  const std::vector<std::string>& startupErrors() const { return errors_; }

  void lampsCb(const ceiling_lamp_nav::LampArrayConstPtr& msg);
  void odomCb(const nav_msgs::OdometryConstPtr& msg);
  void cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg);
  void initialPoseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg);
  //! `global_localization` (std_srvs/Empty): forget the pose and localize globally, as amcl's.
  bool globalLocalizationCb(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);

private:
  struct StampedCamera
  {
    ros::Time stamp;
    std::string frame_id;
    CameraModel model;
  };

  void readParams();
  //! (Re)creates the front end at the start pose (or globally) with its sink and odometry lookup.
  void makeFrontEnd();
  //! Feeds `t` to the time-jump detector; on a jump back, restarts (see the file comment).
  void checkTimeJump(double t, const char* source);
  void restartAfterTimeJump(const std::string& what, double from, double to);
  //! The lamps of `msg`, or none when the message must be dropped whole (counted, logged).
  std::vector<LampDetection> checkedLamps(const ceiling_lamp_nav::LampArray& msg);
  //! Odometry stall: no odom (wall time) for ~odom_stall while images come (logged, counted).
  void checkOdomStall(double now_wall);
  void loadMap();
  void advertiseAndSubscribe();
  bool cameraFor(const std_msgs::Header& header, CameraGeometry* cam);
  void addOdomFromTf(const ros::Time& stamp);
  //! The front end's answer for the oldest pending image.
  void outputCb(const FrontEndOutput& out);
  //! One image's outputs: a new lamps message with the ids (the input is never modified), pose,
  //! graph position, status, tf and markers.
  void publishOutputs(const ceiling_lamp_nav::LampArrayConstPtr& msg, const LocalizationResult& r);
  void publishTf(const std_msgs::Header& header, const LocalizationResult& r);
  void logState(const std_msgs::Header& header, const LocalizationResult& r);
  void publishMarkers(const std::set<std::string>& highlighted, const ros::Time& stamp, bool force);
  void timerCb(const ros::WallTimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  //! The front end's clock: steady wall time (s). The wait for odometry bounds the time a message
  //! spends in transit, which passes in wall time whatever the ROS clock does: under simulated time
  //! a replay's clock may run many times faster than the messages travel (lock-step, rate 0) or
  //! stand still (paused, end of a bag), and a bound in that clock forces images before their
  //! odometry arrives, or never.
  static double now()
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::vector<std::string> errors_;

  LocalizationNodeParams params_;
  std::unique_ptr<MapQueries> queries_;
  std::unique_ptr<LocalizationFrontEnd> front_end_;
  Pose2d start_pose_;
  std::string start_name_;

  std::mutex mutex_;
  //! The lamps messages of the images the front end holds, oldest first (its outputs come in
  //! the same order).
  std::deque<ceiling_lamp_nav::LampArrayConstPtr> pending_msgs_;
  std::deque<StampedCamera> cameras_;
  double last_tf_stamp_ = -1.0;
  double last_odom_from_tf_ = -1.0;
  LocalizationState last_state_ = LocalizationState::Ok;
  std::set<std::string> last_highlighted_;
  ros::Time last_markers_;
  bool markers_dirty_ = false;
  std::set<std::string> markers_pending_;
  uint64_t no_camera_ = 0, no_extrinsics_ = 0;
  std::string last_problem_;
  // input faults
  //! one per source (lamps stamps, odom stamps, the ROS clock): sources lag each other
  std::map<std::string, TimeJumpDetector> time_jumps_;
  std::unique_ptr<OdometryJumpFilter> odom_jump_;
  uint64_t lamps_non_finite_ = 0, lamps_too_many_ = 0, odom_invalid_ = 0, time_resets_ = 0, odom_stalls_ = 0;
  std::string last_time_reset_;
  double last_odom_wall_ = -1.0, last_image_wall_ = -1.0;
  bool odom_stalled_ = false;
  std::atomic<bool> force_diagnostics_{ false };  //!< set on a time jump (the updater's schedule is then wrong)
  LocalizationResult last_result_;
  bool have_result_ = false;

  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;

  ros::Subscriber lamps_sub_, odom_sub_, info_sub_, initialpose_sub_;
  ros::Publisher lamps_pub_, pose_pub_, graph_pub_, status_pub_, markers_pub_;
  ros::ServiceServer global_srv_;
  ros::WallTimer timer_;
  ros::Timer diag_timer_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
};

}  // namespace ceiling_lamp_nav
