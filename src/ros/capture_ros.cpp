#include "ceiling_lamp_nav/ros/capture_ros.h"

#include <boost/make_shared.hpp>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace ceiling_lamp_nav
{
bool cameraInfoForSize(const sensor_msgs::CameraInfo& calibrated, uint32_t width, uint32_t height,
                       sensor_msgs::CameraInfo& out)
{
  out = calibrated;
  out.width = width;
  out.height = height;
  if (calibrated.width == width && calibrated.height == height)
    return true;
  if (calibrated.width == 0 || calibrated.height == 0 || calibrated.K[0] == 0.0)
    return false;
  const double sx = static_cast<double>(width) / calibrated.width;
  const double sy = static_cast<double>(height) / calibrated.height;
  if (std::abs(sx - sy) > 1e-6 * std::max(sx, sy))
    return false;  // another aspect ratio: a crop, not a scale; the calibration does not apply
  auto scaleRow = [](double* row, int n, double s, bool centre) {
    for (int i = 0; i < n; ++i)
      row[i] *= s;
    if (centre)
      row[2] += 0.5 * s - 0.5;  // c' = s (c + 0.5) - 0.5 with the homogeneous 1 of the last row
  };
  // K rows 0 and 1: fx 0 cx / 0 fy cy ; P rows 0 and 1 likewise plus Tx, Ty (scaled).
  scaleRow(&out.K[0], 3, sx, true);
  scaleRow(&out.K[3], 3, sy, true);
  scaleRow(&out.P[0], 4, sx, true);
  scaleRow(&out.P[4], 4, sy, true);
  out.roi = sensor_msgs::RegionOfInterest();
  return true;
}


CaptureRos::CaptureRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name,
                       CaptureSession::DeviceFactory factory)
  : nh_(std::move(nh)), pnh_(std::move(pnh)), name_(name), it_(nh_), updater_(nh_, pnh_, name)
{
  CaptureConfig config = readConfig();
  const std::string device = config.device;
  CaptureSink* sink = this;  // the base is private: converted here, where it is accessible
  session_ = std::make_unique<CaptureSession>(std::move(config), sink, std::move(factory));
  for (const std::string& e : session_->problems())
    param_error_ += (param_error_.empty() ? "" : "; ") + e;
  advertise(device);
}

CaptureRos::~CaptureRos()
{
  session_->stop();
  if (thread_.joinable())
    thread_.join();
  // session_ (and the device it holds) outlives the service, timer and publisher members, which
  // are destroyed first as they are declared after it.
}

CaptureConfig CaptureRos::readConfig()
{
  CaptureConfig c;
  c.parameter_prefix = "~";
  c.device = pnh_.param<std::string>("device", "/dev/video0");
  frame_id_ = pnh_.param<std::string>("frame_id", "camera_optical_frame");
  const std::string camera_name = pnh_.param<std::string>("camera_name", "ceiling_webcam");
  output_mono8_ = pnh_.param("output_mono8", true);
  c.buffers = pnh_.param("buffers", 4);
  c.timestamp_latency = pnh_.param("timestamp_latency", 0.05);
  c.timestamp_max_latency = pnh_.param("timestamp_max_latency", c.timestamp_max_latency);
  c.frame_timeout = pnh_.param("frame_timeout", 2.0);
  c.reconnect_period = pnh_.param("reconnect_period", 1.0);
  c.mode_switch_timeout = pnh_.param("mode_switch_timeout", 5.0);
  c.brightness_to_min = pnh_.param("brightness_to_min", true);
  c.contrast_to_max = pnh_.param("contrast_to_max", true);
  c.exposure_control = pnh_.param("exposure_control", true);
  c.initial_exposure = pnh_.param("initial_exposure", -1);
  if (!pnh_.getParam("pixel_formats", c.pixel_formats))
    c.pixel_formats = {"yuyv", "uyvy", "grey"};
  readModes(c, camera_name);
  c.initial_mode = pnh_.param<std::string>("initial_mode", "low");
  c.exposure = readExposureConfig();
  return c;
}

void CaptureRos::readModes(CaptureConfig& config, const std::string& camera_name)
{
  const char* mode_names[] = {"low", "high"};
  const int default_w[] = {176, 352}, default_h[] = {144, 288};
  const double default_fps[] = {6.0, 3.0};
  config.modes.clear();
  for (int i = 0; i < 2; ++i)
  {
    CaptureMode m;
    const std::string n = mode_names[i];
    m.name = n;
    m.width = static_cast<uint32_t>(std::max(0, pnh_.param(n + "_width", default_w[i])));
    m.height = static_cast<uint32_t>(std::max(0, pnh_.param(n + "_height", default_h[i])));
    m.frame_rate = pnh_.param(n + "_frame_rate", default_fps[i]);
    config.modes.push_back(m);
    ModeCalibration cal;
    cal.camera_info_url =
        pnh_.param<std::string>("camera_info_url_" + n, "package://ceiling_lamp_nav/config/camera_" + n + ".yaml");
    // One manager per mode, each in its own namespace (~low/set_camera_info, ~high/set_camera_info).
    cal.info_manager = std::make_unique<camera_info_manager::CameraInfoManager>(ros::NodeHandle(pnh_, n),
                                                                                  camera_name, cal.camera_info_url);
    calibrations_.push_back(std::move(cal));
  }
}

ExposureConfig CaptureRos::readExposureConfig()
{
  ExposureConfig ec;
  ec.target_background = pnh_.param("exposure_target_background", ec.target_background);
  ec.background_quantile = pnh_.param("exposure_background_quantile", ec.background_quantile);
  ec.lamp_threshold = pnh_.param("exposure_lamp_threshold", ec.lamp_threshold);
  ec.min_background_fraction = pnh_.param("exposure_min_background_fraction", ec.min_background_fraction);
  ec.sample_stride = pnh_.param("exposure_sample_stride", ec.sample_stride);
  ec.deadband = pnh_.param("exposure_deadband", ec.deadband);
  ec.resume_band = pnh_.param("exposure_resume_band", ec.resume_band);
  ec.kp = pnh_.param("exposure_kp", ec.kp);
  ec.ki = pnh_.param("exposure_ki", ec.ki);
  ec.max_step_ratio = pnh_.param("exposure_max_step_ratio", ec.max_step_ratio);
  ec.settle_updates = pnh_.param("exposure_settle_frames", ec.settle_updates);
  return ec;
}

void CaptureRos::advertise(const std::string& device)
{
  updater_.setHardwareID(device);
  updater_.add("camera capture", this, &CaptureRos::diagnose);
  resolution_srv_ = nh_.advertiseService("camera/set_resolution", &CaptureRos::setResolutionCb, this);
  diag_timer_ = nh_.createTimer(ros::Duration(0.5), &CaptureRos::diagTimerCb, this);
  if (!param_error_.empty())
  {
    ROS_ERROR("%s: invalid parameters, not capturing: %s", name_.c_str(), param_error_.c_str());
    return;
  }
  camera_pub_ = it_.advertiseCamera("camera/image_raw", 1);
  thread_ = std::thread(&CaptureRos::captureLoop, this);
}

void CaptureRos::captureLoop()
{
  while (session_->running())
    session_->pause(session_->step());
}

// --- CaptureSink: messages and logs (capture thread) ------------------------------------------------

void CaptureRos::frameDequeued()
{
  dequeue_stamp_ = ros::Time::now();
}

bool CaptureRos::wantsFrame()
{
  return camera_pub_.getNumSubscribers() > 0;
}

void CaptureRos::frame(const CapturedFrame& f, const CaptureFormat& cf, double age)
{
  const int w = static_cast<int>(cf.width), h = static_cast<int>(cf.height);
  const size_t row_bytes = static_cast<size_t>(cf.width) * bytesPerPixel(cf.format);
  auto img = boost::make_shared<sensor_msgs::Image>();
  img->header.stamp = dequeue_stamp_ - ros::Duration(age);
  img->header.frame_id = frame_id_;
  img->width = cf.width;
  img->height = cf.height;
  img->is_bigendian = 0;
  if (output_mono8_)
  {
    img->encoding = "mono8";
    img->step = cf.width;
    img->data.resize(static_cast<size_t>(w) * h);
    // The one pass over the frame: luminance straight from the mmap buffer into the message.
    extractLuminance(cf.format, f.data, w, h, cf.bytes_per_line, img->data.data(), img->step);
  }
  else
  {
    img->encoding = toEncoding(cf.format);
    img->step = static_cast<uint32_t>(row_bytes);
    img->data.resize(row_bytes * h);
    if (cf.bytes_per_line == row_bytes)
      std::memcpy(img->data.data(), f.data, row_bytes * h);
    else
      for (int v = 0; v < h; ++v)
        std::memcpy(img->data.data() + row_bytes * v, f.data + static_cast<size_t>(cf.bytes_per_line) * v, row_bytes);
  }
  auto info = boost::make_shared<sensor_msgs::CameraInfo>(info_template_);
  info->header = img->header;
  camera_pub_.publish(img, info);
}

void CaptureRos::formatChanged(const CaptureFormat& f, size_t mode)
{
  const ModeCalibration& m = calibrations_[mode];
  const sensor_msgs::CameraInfo cal = m.info_manager->getCameraInfo();
  std::string note;
  if (cal.K[0] == 0.0)
    note = "no calibration loaded from " + m.camera_info_url + " (camera_info has K = 0; vision cannot undistort)";
  else if (!cameraInfoForSize(cal, f.width, f.height, info_template_))
    note = "calibration " + m.camera_info_url + " is " + std::to_string(cal.width) + "x" +
           std::to_string(cal.height) + ", the camera runs " + std::to_string(f.width) + "x" +
           std::to_string(f.height) + " (another aspect ratio): calibrate at this size";
  else if (cal.width != f.width || cal.height != f.height)
    note = "calibration " + m.camera_info_url + " scaled from " + std::to_string(cal.width) + "x" +
           std::to_string(cal.height);
  if (cal.K[0] == 0.0)
    cameraInfoForSize(cal, f.width, f.height, info_template_);
  info_template_.header.frame_id = frame_id_;
  if (!note.empty())
    ROS_WARN("%s: camera/camera_info: %s", name_.c_str(), note.c_str());
  std::lock_guard<std::mutex> lock(info_mutex_);
  info_note_ = note;
  info_calibrated_ = info_template_.K[0] != 0.0;
}

void CaptureRos::opened(const std::string& description, const CaptureFormat& f)
{
  ROS_INFO("%s: %s (%s) streaming %ux%u %s at %.1f fps on camera/image_raw (%s)", name_.c_str(),
           session_->config().device.c_str(), description.c_str(), f.width, f.height, fourccToString(f.fourcc).c_str(),
           f.frame_rate, output_mono8_ ? "mono8" : toEncoding(f.format));
}

void CaptureRos::openFailed(const std::string& what)
{
  ROS_ERROR_THROTTLE(10.0, "%s: %s; retrying every %.1f s", name_.c_str(), what.c_str(),
                     session_->config().reconnect_period);
}

void CaptureRos::deviceError(const std::string& what)
{
  ROS_ERROR_THROTTLE(5.0, "%s: camera error, camera/image_raw stopped: %s; retrying every %.1f s", name_.c_str(),
                     what.c_str(), session_->config().reconnect_period);
}

void CaptureRos::stalled(double silent)
{
  ROS_WARN_THROTTLE(5.0, "%s: no frame from %s for %.1f s (camera/image_raw stalls); reopening after %.1f s",
                    name_.c_str(), session_->config().device.c_str(), silent, 3.0 * session_->config().frame_timeout);
}

void CaptureRos::frameDropped(bool corrupt, size_t bytes, size_t needed)
{
  ROS_WARN_THROTTLE(5.0, "%s: dropped a frame from %s (%s: %zu of %zu bytes); camera/image_raw skips it", name_.c_str(),
                    session_->config().device.c_str(), corrupt ? "driver flagged it corrupt" : "short frame", bytes,
                    needed);
}

void CaptureRos::modeSwitched(const ModeSwitchResult& result)
{
  ROS_INFO("%s: camera/set_resolution: %s", name_.c_str(), result.message.c_str());
}

// --- service and diagnostics ----------------------------------------------------------------------

bool CaptureRos::setResolutionCb(SetResolution::Request& req, SetResolution::Response& res)
{
  const ModeSwitchResult r = session_->requestMode(req.mode);
  if (r.outcome == ModeSwitchOutcome::UnknownMode)
    ROS_WARN("%s: camera/set_resolution: %s", name_.c_str(), r.message.c_str());
  res.success = r.success;
  res.message = r.message;
  res.width = r.width;
  res.height = r.height;
  res.frame_rate = r.frame_rate;
  return true;
}

void CaptureRos::diagTimerCb(const ros::TimerEvent&)
{
  updater_.update();
}

void CaptureRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  const CaptureStats s = session_->stats();
  std::string info_note;
  bool info_calibrated;
  {
    std::lock_guard<std::mutex> lock(info_mutex_);
    info_note = info_note_;
    info_calibrated = info_calibrated_;
  }
  double rate = 0.0;
  bool rate_valid;
  {
    std::lock_guard<std::mutex> lock(diag_mutex_);
    if (s.format_changes != window_format_changes_)
    {
      window_format_changes_ = s.format_changes;
      window_start_ = -1.0;  // a new format: the frames of the old one do not count
    }
    const double now = monotonicNow();
    if (window_start_ > 0.0 && now > window_start_)
      rate = static_cast<double>(s.captured - window_captured_) / (now - window_start_);
    rate_valid = window_start_ > 0.0 && now - window_start_ > 0.5;
    window_start_ = now;
    window_captured_ = s.captured;
  }
  const CaptureConfig& c = session_->config();
  const CaptureMode& m = c.modes[s.mode];
  const double expected = s.format.frame_rate > 0.0 ? s.format.frame_rate : m.frame_rate;

  if (!param_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters, not capturing: " + param_error_);
  else if (!s.connected)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "no camera: " + (s.last_error.empty() ? std::string("opening ") + c.device : s.last_error));
  else if (rate_valid && expected > 0.0 && rate < 0.5 * expected)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "frame rate " + formatFixed(rate, 1) +
                                                              " fps, below half the expected " +
                                                              formatFixed(expected, 1) + " fps");
  else if (!info_calibrated)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, info_note);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "streaming " + std::to_string(s.format.width) + "x" +
                                                            std::to_string(s.format.height) + " " +
                                                            fourccToString(s.format.fourcc));
  diagnoseValues(stat, s, rate, expected, info_note);
}

void CaptureRos::diagnoseValues(diagnostic_updater::DiagnosticStatusWrapper& stat, const CaptureStats& s, double rate,
                                double expected, const std::string& info_note)
{
  const CaptureConfig& c = session_->config();
  stat.add("device", c.device);
  stat.add("camera", s.description);
  stat.add("connected", s.connected ? "true" : "false");
  stat.add("last error", s.last_error);
  stat.add("mode", c.modes[s.mode].name);
  stat.add("width", s.format.width);
  stat.add("height", s.format.height);
  stat.add("pixel format", s.format.fourcc ? fourccToString(s.format.fourcc) : std::string());
  stat.add("output encoding", output_mono8_ ? std::string("mono8") : std::string(toEncoding(s.format.format)));
  stat.add("frame rate (fps)", formatFixed(rate, 2));
  stat.add("expected frame rate (fps)", formatFixed(expected, 2));
  stat.add("frames captured", s.captured);
  stat.add("frames published", s.published);
  stat.add("frames dropped by the driver (sequence gaps)", s.driver_drops);
  stat.add("frames dropped: corrupt", s.error_frames);
  stat.add("frames dropped: short", s.short_frames);
  stat.add("frame timeouts", s.timeouts);
  stat.add("time stamps", std::string(frameAgeSourceName(s.stamp_source)));
  stat.add("driver clock offset (s)", formatFixed(s.driver_clock_offset, 3));
  stat.add("frames with offset-corrected stamps", s.offset_frames);
  stat.add("device errors", s.device_errors);
  stat.add("reconnects", s.reconnects());
  stat.add("exposure control", c.exposure_control ? "on" : "off");
  stat.add("exposure", formatFixed(s.exposure, 0));
  stat.add("background (levels)", formatFixed(s.background, 1));
  stat.add("exposure settled", s.exposure_settled ? "true" : "false");
  stat.add("exposure writes", s.exposure_writes);
  stat.add("brightness", s.brightness_set ? std::to_string(s.brightness) : std::string("unchanged"));
  stat.add("contrast", s.contrast_set ? std::to_string(s.contrast) : std::string("unchanged"));
  stat.add("controls missing", s.control_note);
  stat.add("camera_info", info_note.empty() ? std::string("ok") : info_note);
}

}  // namespace ceiling_lamp_nav
