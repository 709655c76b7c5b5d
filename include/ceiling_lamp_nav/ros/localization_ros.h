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

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/localization/localization_front_end.h"
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <deque>
#include <functional>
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

private:
  struct StampedCamera
  {
    ros::Time stamp;
    std::string frame_id;
    CameraModel model;
  };

  void readParams();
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
  LocalizationResult last_result_;
  bool have_result_ = false;

  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;

  ros::Subscriber lamps_sub_, odom_sub_, info_sub_, initialpose_sub_;
  ros::Publisher lamps_pub_, pose_pub_, graph_pub_, status_pub_, markers_pub_;
  ros::WallTimer timer_;
  ros::Timer diag_timer_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
};

}  // namespace ceiling_lamp_nav
