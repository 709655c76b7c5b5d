#pragma once
//! @file capture_ros.h
//! @brief ROS wrapper of V4l2Camera + ExposureController: camera/image_raw (mono8 luminance or the
//! device's YUV 4:2:2) and camera/camera_info from a webcam, camera/set_resolution, /diagnostics.
//! The device is used only by the capture thread, which blocks on it (video_stream_opencv style);
//! the constructor returns at once. Every parameter is documented in config/capture.yaml.

#include "ceiling_lamp_nav/capture/exposure_controller.h"
#include "ceiling_lamp_nav/capture/v4l2_camera.h"
#include "ceiling_lamp_nav/SetResolution.h"

#include <camera_info_manager/camera_info_manager.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief camera_info for an image of width x height made from a calibration at another size with
//! the same aspect ratio (pixel-centre convention: u' + 0.5 = s (u + 0.5)); the calibration itself
//! when the size matches; false (info untouched but for the size) when it cannot be scaled.
bool cameraInfoForSize(const sensor_msgs::CameraInfo& calibrated, uint32_t width, uint32_t height,
                       sensor_msgs::CameraInfo& out);

//! @brief Params, topics, service, diagnostics and the capture thread of the capture nodelet.
class CaptureRos
{
public:
  //! @brief Reads parameters, advertises, starts the capture thread; never blocks (the device is
  //! opened by the thread, and reopened every ~reconnect_period s while it is missing).
  CaptureRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "capture");
  //! @brief Stops the capture thread and joins it (at most one poll slice, 0.1 s, plus an ioctl).
  ~CaptureRos();
  CaptureRos(const CaptureRos&) = delete;
  CaptureRos& operator=(const CaptureRos&) = delete;

private:
  struct Mode
  {
    std::string name;
    uint32_t width = 0, height = 0;
    double frame_rate = 0.0;  // frames/s asked of the driver
    std::string camera_info_url;
    std::unique_ptr<camera_info_manager::CameraInfoManager> info_manager;
  };
  struct SwitchResult
  {
    bool success = false;
    std::string message;
    uint32_t width = 0, height = 0;
    double frame_rate = 0.0;
  };

  void captureLoop();
  bool openDevice();  // capture thread only
  void configureControls();
  void applyMode(size_t mode_index, SwitchResult* result);
  void processFrame(const CapturedFrame& f, const ros::Time& dequeue_time);
  void deviceError(const std::string& what);
  void finishPendingRequest(const SwitchResult& r);
  void updateCameraInfo();
  void sleepInterruptible(double seconds);

  bool setResolutionCb(SetResolution::Request& req, SetResolution::Response& res);
  void diagTimerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;

  // parameters (read once in the constructor)
  std::string device_path_;
  std::string frame_id_;
  std::vector<PixelFormat> pixel_formats_;
  bool output_mono8_ = true;
  int buffers_ = 4;
  double timestamp_latency_ = 0.05;  // s
  double frame_timeout_ = 2.0;       // s
  double reconnect_period_ = 1.0;    // s
  double mode_switch_timeout_ = 5.0;  // s
  bool brightness_to_min_ = true;
  bool contrast_to_max_ = true;
  bool exposure_control_ = true;
  int initial_exposure_ = -1;
  std::vector<Mode> modes_;
  std::string param_error_;

  // capture-thread state (only the capture thread touches these)
  std::unique_ptr<V4l2Camera> camera_;
  std::unique_ptr<ExposureController> exposure_;
  std::optional<ControlRange> exposure_range_;
  double exposure_value_ = 0.0;
  double last_frame_mono_ = 0.0;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  sensor_msgs::CameraInfo info_template_;  // for the running format

  std::mutex mutex_;  // guards everything below, and the pending request
  std::condition_variable cv_;
  std::atomic<bool> running_{true};
  size_t active_mode_ = 0;
  bool connected_ = false;
  std::string last_error_;
  std::string description_;
  CaptureFormat format_;
  uint64_t request_id_ = 0, applied_id_ = 0;
  size_t requested_mode_ = 0;
  SwitchResult last_result_;
  struct Stats
  {
    uint64_t captured = 0, published = 0, driver_drops = 0, error_frames = 0, short_frames = 0, timeouts = 0,
             device_errors = 0, opens = 0, exposure_writes = 0;
    uint64_t window_captured = 0;
    double window_start = -1.0;  // monotonic s
    double background = -1.0;
    double exposure = -1.0;
    bool exposure_settled = false;
    int32_t brightness = 0, contrast = 0;
    bool brightness_set = false, contrast_set = false;
    std::string control_note;  // what the device lacks (no exposure control, ...)
    std::string info_note;     // camera_info problems
    bool info_calibrated = true;  // camera_info has a K (false: vision cannot undistort)
  } stats_;

  image_transport::ImageTransport it_;
  image_transport::CameraPublisher camera_pub_;
  ros::ServiceServer resolution_srv_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
  std::thread thread_;
};

}  // namespace ceiling_lamp_nav
