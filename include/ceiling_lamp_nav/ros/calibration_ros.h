#pragma once
//! @file calibration_ros.h
//! @brief ROS wrapper of the grid calibration (calibration/grid_calibration.h) for live
//! calibration from the camera (calibrate.launch). Used by CalibrationNodelet.
//!
//! Subscribes `camera/image_raw` (image_transport, any accepted encoding, read as luminance). The
//! image callback only hands the newest frame to a worker thread, at most `~detect_rate` times a
//! second, so the camera's rate is kept whatever detection costs; frames arriving meanwhile are
//! counted as skipped. The worker finds the grid (detectGrid), keeps the good views (at least
//! `~min_nodes` nodes, not a repeat of a kept one) per resolution, up to `~max_images` of each (a
//! better view replaces the kept one with the fewest nodes; a view keeps its nodes, not its
//! image), calibrates the kept views of the frame's resolution from their nodes
//! (calibrateDetections) at most every `~calibrate_period` s for the running residuals, and
//! publishes for rviz:
//! `calibration/nodes` (visualization_msgs/MarkerArray in the image's frame: measured nodes,
//! their ideal positions and magnified error vectors on the board plane at `~distance`),
//! `calibration/image` (sensor_msgs/Image bgr8, drawCalibration's picture, only while
//! subscribed) and `calibration/status` (std_msgs/String, one line: nodes, views, residuals).
//! Service `calibrate/save` (std_srvs/Trigger): calibrates every resolution from its kept views
//! and writes the error map (`~error_map_path`), the plumb_bob camera_calibration YAML
//! (`~plumb_bob_path`) and ViSP's camera XML (`~visp_camera_path`), the paths read again at each
//! save; `{size}` in a path becomes WIDTHxHEIGHT.
//! /diagnostics: frames received, detected, skipped, the last grid problem, views, residuals,
//! last save. Parameters: config/calibration.yaml.

#include "ceiling_lamp_nav/calibration/grid_calibration.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Header.h>
#include <std_srvs/Trigger.h>

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The nodelet's parameters (config/calibration.yaml gives units and meaning).
struct CalibrationNodeParams
{
  GridSpec grid;                 //!< ~rows, ~cols, ~spacing (m), ~distance (m)
  int max_images = 10;           //!< views kept per resolution
  int min_nodes = 12;            //!< fewer nodes found: the view is not kept
  double detect_rate = 2.0;      //!< (Hz) at most this many frames go to detection per second
  double calibrate_period = 5.0; //!< (s) running calibration of the kept views at most this often
  double arrow_scale = 10.0;     //!< error vectors drawn this many times their length
  std::string error_map_path;    //!< empty: $ROS_HOME/ceiling_lamp_nav/error_map_{size}.yaml
  std::string plumb_bob_path;    //!< empty: $ROS_HOME/ceiling_lamp_nav/camera_plumb_bob_{size}.yaml
  std::string visp_camera_path;  //!< empty: $ROS_HOME/ceiling_lamp_nav/camera_visp_{size}.xml
  double diagnostic_period = 1.0;  //!< (s)
  //! @brief Empty when usable, else every problem ("; "-separated), naming the parameter.
  std::string validate() const;
};

//! @brief `pattern` with `{size}` replaced by "WIDTHxHEIGHT".
std::string expandSizePattern(const std::string& pattern, int width, int height);

//! @brief Params, topics, worker and save service of the calibration nodelet.
class CalibrationRos
{
public:
  //! @brief Reads parameters, advertises, subscribes, starts the worker. Never blocks.
  //! @throws std::runtime_error naming the parameter when the grid parameters are unusable.
  CalibrationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "calibration");
  ~CalibrationRos();
  CalibrationRos(const CalibrationRos&) = delete;
  CalibrationRos& operator=(const CalibrationRos&) = delete;

  //! @brief What `calibrate/save` does (public for tests): success and the message.
  std::pair<bool, std::string> save();

private:
  using Size = std::pair<int, int>;  //!< (width, height) px
  struct View
  {
    GridDetection detection;  //!< the nodes found (the image itself is not kept)
    int found = 0;
    uint64_t seq = 0;  //!< order in which views were kept
  };
  struct OutputPaths
  {
    std::string error_map, plumb_bob, visp;
  };
  struct PinholeIntrinsics
  {
    double fx, fy, cx, cy;  //!< (px)
  };
  struct Frame
  {
    cv::Mat grey;
    std_msgs::Header header;
  };
  struct Stats
  {
    uint64_t received = 0, detected = 0, skipped = 0, dropped = 0, kept = 0;
    int last_found = 0, last_total = 0;
    std::string last_problem;  //!< why the last searched frame was not kept (empty: it was)
    std::string last_drop;     //!< why the last frame was dropped
    std::optional<ModelResiduals> e_residuals, plumb_residuals;
    int residual_views = 0;
    double detect_ms_last = 0.0, detect_ms_sum = 0.0;  //!< detectGrid wall time (ms)
    double calibrate_ms_last = 0.0;                    //!< last running calibrateDetections (ms)
    std::string last_save;
    bool last_save_ok = false;
  };

  void readParams();
  void imageCb(const sensor_msgs::ImageConstPtr& image);
  bool toGrey(const sensor_msgs::Image& image, cv::Mat& grey);
  void workerLoop();
  void process(const Frame& frame);
  //! Keeps the view when it is new and good enough; else `why` says why not.
  bool keepView(const GridDetection& detection, std::string* why);
  std::optional<GridCalibration> runningCalibration(const Size& size, bool kept);
  //! `ideal`: the running calibration's intrinsics (the nodes' ideal positions are then valid).
  void publishNodes(const std_msgs::Header& header, const GridDetection& detection, const PinholeIntrinsics* ideal);
  void publishImage(const std_msgs::Header& header, const cv::Mat& grey, const GridDetection& detection);
  void publishStatus(const GridDetection& detection, const Size& size);
  bool saveCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  std::string saveSize(const Size& size, const std::vector<GridDetection>& views, const OutputPaths& patterns,
                       bool* ok);
  std::string pathFor(const std::string& configured, const char* default_name, const Size& size, bool* ok,
                      std::string* problem) const;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CalibrationNodeParams params_;
  GridCalibrationOptions options_;          //!< for calibrate/save
  GridCalibrationOptions running_options_;  //!< for the running calibration (no ViSP fit)
  std::string image_topic_;

  // Frame hand-over to the worker: one slot, the newest frame wins.
  std::mutex slot_mutex_;
  std::condition_variable slot_cv_;
  std::optional<Frame> slot_;
  bool busy_ = false;
  bool stop_ = false;
  ros::WallTime last_handed_;
  std::thread worker_;

  // Kept views and the running calibration (per resolution).
  std::mutex views_mutex_;
  std::map<Size, std::vector<View>> views_;
  uint64_t view_seq_ = 0;
  std::map<Size, GridCalibration> running_;
  std::map<Size, ros::WallTime> running_time_;

  std::mutex save_mutex_;  //!< one save at a time

  image_transport::ImageTransport it_;
  image_transport::Subscriber image_sub_;
  image_transport::Publisher image_pub_;
  ros::Publisher nodes_pub_, status_pub_;
  ros::CallbackQueue save_queue_;  //!< calibrate/save only, served by save_spinner_
  std::unique_ptr<ros::AsyncSpinner> save_spinner_;
  ros::ServiceServer save_srv_;

  std::mutex stats_mutex_;
  Stats stats_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
};

}  // namespace ceiling_lamp_nav
