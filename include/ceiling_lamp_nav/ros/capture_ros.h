#pragma once
//! @file capture_ros.h
//! @brief ROS wrapper of CaptureSession: camera/image_raw (mono8 luminance or the device's YUV 4:2:2)
//! and camera/camera_info from a webcam, camera/set_resolution, /diagnostics. The device policy
//! (reconnects, stalls, controls, exposure, mode switches, dropped frames) is CaptureSession's; this
//! class reads the parameters, builds and publishes the messages, serves the service, holds the
//! calibrations (camera_info_manager) and reports on /diagnostics. The session runs on a capture
//! thread that blocks on the device (video_stream_opencv style); the constructor returns at once.
//! Every parameter is documented in config/capture.yaml.

#include "ceiling_lamp_nav/capture/capture_session.h"
#include "ceiling_lamp_nav/SetResolution.h"

#include <camera_info_manager/camera_info_manager.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <cstdint>
#include <memory>
#include <mutex>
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

//! @brief Params, topics, service, calibrations, diagnostics and the capture thread of the capture
//! nodelet; the CaptureSink of its CaptureSession.
class CaptureRos : private CaptureSink
{
public:
  //! @brief Reads parameters, advertises, starts the capture thread; never blocks (the device is
  //! opened by the thread, and reopened every ~reconnect_period s while it is missing). `factory`
  //! makes the device (a V4L2 camera; tests pass one on a fake driver).
  CaptureRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "capture",
             CaptureSession::DeviceFactory factory = openV4l2Camera);
  //! @brief Stops the capture thread and joins it (at most one frame wait, 0.1 s, plus an ioctl).
  ~CaptureRos() override;
  CaptureRos(const CaptureRos&) = delete;
  CaptureRos& operator=(const CaptureRos&) = delete;

private:
  struct ModeCalibration
  {
    std::string camera_info_url;
    std::unique_ptr<camera_info_manager::CameraInfoManager> info_manager;
  };

  CaptureConfig readConfig();
  void readModes(CaptureConfig& config, const std::string& camera_name);
  ExposureConfig readExposureConfig();
  void advertise(const std::string& device);
  void captureLoop();

  // CaptureSink (capture thread)
  void frameDequeued() override;
  bool wantsFrame() override;
  void frame(const CapturedFrame& f, const CaptureFormat& format, double age) override;
  void formatChanged(const CaptureFormat& format, size_t mode) override;
  void opened(const std::string& description, const CaptureFormat& format) override;
  void openFailed(const std::string& what) override;
  void deviceError(const std::string& what) override;
  void stalled(double silent) override;
  void frameDropped(bool corrupt, size_t bytes, size_t needed) override;
  void modeSwitched(const ModeSwitchResult& result) override;

  bool setResolutionCb(SetResolution::Request& req, SetResolution::Response& res);
  void diagTimerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagnoseValues(diagnostic_updater::DiagnosticStatusWrapper& stat, const CaptureStats& s, double rate,
                      double expected, const std::string& info_note);

  ros::NodeHandle nh_, pnh_;
  std::string name_;

  // parameters of the ROS layer (read once in the constructor); the session has the others
  std::string frame_id_;
  bool output_mono8_ = true;
  std::vector<ModeCalibration> calibrations_;  // one per CaptureConfig::modes entry
  std::string param_error_;                     // every problem of the parameters, "; "-separated

  std::unique_ptr<CaptureSession> session_;

  // capture-thread state (only the capture thread touches these)
  sensor_msgs::CameraInfo info_template_;  // for the running format
  ros::Time dequeue_stamp_;                // ROS time when the frame being handled was dequeued

  std::mutex info_mutex_;  // guards the two below (written by the capture thread, read by diagnose)
  std::string info_note_;  // camera_info problems
  bool info_calibrated_ = true;  // camera_info has a K (false: vision cannot undistort)

  std::mutex diag_mutex_;  // guards the frame-rate window
  double window_start_ = -1.0;  // monotonic s
  uint64_t window_captured_ = 0;
  uint64_t window_format_changes_ = 0;  // the window restarts when the format changes

  image_transport::ImageTransport it_;
  image_transport::CameraPublisher camera_pub_;
  ros::ServiceServer resolution_srv_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
  std::thread thread_;
};

}  // namespace ceiling_lamp_nav
