#pragma once
//! @file vision_ros.h
//! @brief ROS wrapper of the vision core: parameters (vision_params.h), topics, tf, diagnostics
//! and dynamic_reconfigure. Used by VisionNodelet; the per-frame path (luminance, detector,
//! tracker, lamp shapes) is LampPipeline, shared with the offline pipeline and detect_lamps.
//!
//! Subscribes `camera/image_raw` + `camera/camera_info` (image_transport, exact stamps), publishes
//! `vision/lamps` (one LampArray per processed image, the image's header), `vision/dropped` (one
//! DroppedFrame per frame received and not processed, the image's header: an extension) and, only while someone
//! subscribes, `vision/debug_image` (rectified frame with the detections drawn) and
//! `camera/image_rect` (mono8, the rectified luminance, the image's header). Both are rectified
//! through ViSP (Rectifier: vpImageTools::remap, maps built once per lens, the frame's memory
//! wrapped without a copy); no work is done for them without a subscriber. See
//! config/vision.yaml for every parameter.
//!
//! Tracker prediction from odometry: with tf ~odom_frame -> ~base_frame at the previous and the
//! current image stamps, the camera mount (~base_frame -> the image's frame_id) and the
//! camera-to-lamp-plane distance (map plane height - camera height, or ~lamp_distance), the
//! tracker gets the rigid motion of the rectified image (image_motion.h); when any of them is
//! missing it extrapolates image velocity as before (throttled warning).
//!
//! Grid error maps (`~error_map_url`: a URL or a list, one map per resolution): a frame whose
//! size matches a map is measured through E instead of camera_info's distortion, and its
//! LampArray carries the map's ideal intrinsics in `intrinsics` (the pixel frame of its lamps);
//! other frames go through camera_info as before. A map that cannot be read stops the nodelet
//! from starting (startupErrors()).

#include "ceiling_lamp_nav/DroppedFrame.h"
#include "ceiling_lamp_nav/VisionConfig.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/localization/input_checks.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/rectifier.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_reconfigure/server.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/thread/recursive_mutex.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Why a frame was not processed (counted separately in /diagnostics).
enum class DropCause
{
  BadEncoding,      //!< encoding not in the accepted list
  Malformed,        //!< geometry of the image message unreadable (zero size, short data, step)
  BadCameraInfo,    //!< camera_info degenerate or with an unsupported model/binning/ROI
  SizeMismatch,     //!< image size differs from its camera_info
  DetectorError,    //!< the detector threw (reported with its message)
  Superseded,       //!< a newer image came while this one waited (processing slower than the camera)
  Count_
};

//! @brief Params, topics and per-frame work of the vision nodelet.
class VisionRos
{
public:
  //! @brief Reads parameters, advertises, subscribes. Never blocks. `name` prefixes the logs.
  VisionRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "vision");
  ~VisionRos();
  VisionRos(const VisionRos&) = delete;
  VisionRos& operator=(const VisionRos&) = delete;

  //! @brief Problems that keep the nodelet from starting (an error map that cannot be used):
  //! each names the parameter, the file and what is wrong. Non-empty: nothing is subscribed.
  const std::vector<std::string>& startupErrors() const { return errors_; }

  //! @brief The per-frame entry (public so that tools and tests can drive it without topics):
  //! hands the frame to the processing thread, which publishes its outputs (or its drop).
  void imageCb(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info);

private:
  struct Stats
  {
    uint64_t received = 0;   //!< images seen on the image topic (matched or not)
    uint64_t matched = 0;    //!< images that arrived with their camera_info
    uint64_t processed = 0;  //!< images that produced a LampArray
    uint64_t in_place = 0;   //!< of which read in place (mono8, step == width)
    uint64_t dropped[static_cast<int>(DropCause::Count_)] = {};
    double window_time_sum_us = 0.0, window_time_max_us = 0.0;  //!< since the last diagnostics
    uint64_t window_frames = 0;
    double total_time_sum_us = 0.0;
    std::string last_drop_reason;
    DetectorStats detector;
    uint64_t lamps_total = 0;
    uint64_t tracks_started = 0, tracks_ended = 0;
    uint64_t debug_published = 0;
    uint64_t rect_published = 0;
    uint64_t odom_predictions = 0;  //!< frames whose tracker prediction came from odometry
    uint64_t time_jumps = 0;        //!< image stamps that went back (bag looped): tf cleared
    size_t tracks_active = 0;
    int width = 0, height = 0;
    std::string encoding;
    bool recovery_on = false;
    bool error_map = false;  //!< last frame measured through a grid error map
  };

  void configCb(VisionConfig& config, uint32_t level);
  void debugConnectCb();
  void imageCountCb(const sensor_msgs::ImageConstPtr& image);
  //! @brief The processing thread: takes the frame in the slot, processes it, waits for the next.
  void processLoop();
  //! @brief The per-frame work on one image with its camera_info (process_mutex_ held).
  void processFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info);
  void diagTimerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  //! Counts the drop and announces it on `vision/dropped` (DroppedFrame, the image's header).
  void drop(DropCause cause, const std::string& reason, const std_msgs::Header& header);
  //! The frame's pixel format and camera model, or why it must be dropped (logged and counted).
  const CameraModel* acceptFrame(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                                 PixelFormat* format);
  //! (m) camera height above the floor from tf at the image time (map lamp sizes only).
  std::optional<double> cameraHeight(const std_msgs::Header& header);
  //! tf target <- source at `stamp` (or the latest when `latest_ok` and the stamp is not there).
  std::optional<Eigen::Isometry3d> lookup(const std::string& target, const std::string& source,
                                          const ros::Time& stamp, bool latest_ok, std::string* why);
  //! Gives the tracker the odometric image motion since the previous frame (see the file comment).
  void predictFromOdometry(const std_msgs::Header& header, int width, int height);
  //! Time went backwards at this image: clears tf (re-subscribed, /tf_static is latched) and the
  //! odometric prediction's previous pose; logged and counted.
  void checkTimeJump(const std_msgs::Header& header);
  //! The rectified luminance of the last frame (through rectifier_), published on
  //! camera/image_rect when `publish`; the debug image is drawn on it when wanted.
  void publishRectified(const GrayView& view, const sensor_msgs::Image& image, bool publish);
  void publishLamps(const sensor_msgs::ImageConstPtr& image);
  void recordFrame(const sensor_msgs::Image& image, double us);
  void publishDebug(const sensor_msgs::Image& rectified);
  void loadMapShape(const std::string& path);
  //! Reads ~error_map_url (a URL or a list) into the pipeline; problems go to errors_.
  void loadErrorMaps();
  void setUpDiagnostics();
  void advertiseAndSubscribe();

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::string image_topic_, info_topic_;
  VisionNodeParams params_;
  std::vector<std::string> errors_;           //!< startup problems (the nodelet refuses to start)
  std::vector<std::string> error_map_files_;  //!< the maps in use, one per resolution

  // The per-frame path and its buffers (allocated once, re-allocated on size change only).
  std::mutex process_mutex_;  //!< held while a frame is processed
  std::mutex pending_mutex_;
  std::condition_variable pending_cv_;
  bool stop_ = false;  //!< (pending_mutex_) the processing thread ends
  std::thread worker_;  //!< runs processLoop()
  sensor_msgs::ImageConstPtr pending_image_;  //!< the frame to process next (one slot; see imageCb)
  sensor_msgs::CameraInfoConstPtr pending_info_;
  LampPipeline pipeline_;
  Rectifier rectifier_;
  double map_plane_height_ = 0.0;  //!< (m) the map's lamp plane above the floor (with map sizes)
  // The odometric prediction: the robot pose at the previous frame.
  std::optional<Eigen::Isometry3d> prev_odom_base_;
  ros::Time prev_stamp_;
  //! Image stamps going back by more than 1 s (a bag played again): tf cleared, prediction reset.
  TimeJumpDetector time_jump_{ 1.0 };
  std::optional<CameraModel> last_camera_;  //!< last valid model converted (skip re-conversion)
  sensor_msgs::CameraInfo last_info_;       //!< its message (cheap comparison per frame)

  // dynamic_reconfigure: the server's callback writes pending_params_, the frame path applies it.
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<VisionConfig>> reconfigure_;
  std::mutex config_mutex_;
  LampDetectorParams pending_params_;
  bool params_dirty_ = false;

  // Lamp shapes from the map: the camera height comes from tf.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;

  // Topics.
  image_transport::ImageTransport it_;
  image_transport::CameraSubscriber camera_sub_;
  image_transport::Subscriber count_sub_;
  ros::Publisher lamps_pub_;
  ros::Publisher dropped_pub_;  //!< vision/dropped: one DroppedFrame per dropped frame
  std::mutex connect_mutex_;  //!< held across advertise so debugConnectCb sees a valid publisher
  image_transport::Publisher debug_pub_;
  std::atomic<bool> debug_wanted_{ false };
  image_transport::Publisher rect_pub_;  //!< camera/image_rect (on demand)
  bool report_address_ = false;
  ros::Publisher address_pub_;

  // Diagnostics.
  std::mutex stats_mutex_;
  Stats stats_;
  double min_freq_ = 0.0, max_freq_ = 0.0;  //!< referenced by freq_status_ (must outlive it)
  diagnostic_updater::Updater updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> freq_status_;
  ros::Timer diag_timer_;
};

}  // namespace ceiling_lamp_nav
