#include "ceiling_lamp_nav/ros/capture_ros.h"

#include <linux/videodev2.h>

#include <boost/make_shared.hpp>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace ceiling_lamp_nav
{
namespace
{
std::string fmt(double x, int prec = 2)
{
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << x;
  return s.str();
}

std::optional<PixelFormat> parseFormatName(const std::string& s)
{
  std::string l = s;
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (l == "yuyv" || l == "yuy2" || l == "yuv422_yuy2")
    return PixelFormat::Yuyv;
  if (l == "uyvy" || l == "yuv422")
    return PixelFormat::Uyvy;
  if (l == "grey" || l == "gray" || l == "mono8")
    return PixelFormat::Mono8;
  return std::nullopt;
}
}  // namespace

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

CaptureRos::CaptureRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(std::move(nh)), pnh_(std::move(pnh)), name_(name), it_(nh_), updater_(nh_, pnh_, name)
{
  std::vector<std::string> errors;
  device_path_ = pnh_.param<std::string>("device", "/dev/video0");
  frame_id_ = pnh_.param<std::string>("frame_id", "camera_optical_frame");
  const std::string camera_name = pnh_.param<std::string>("camera_name", "ceiling_webcam");
  output_mono8_ = pnh_.param("output_mono8", true);
  buffers_ = pnh_.param("buffers", 4);
  timestamp_latency_ = pnh_.param("timestamp_latency", 0.05);
  frame_timeout_ = pnh_.param("frame_timeout", 2.0);
  reconnect_period_ = pnh_.param("reconnect_period", 1.0);
  mode_switch_timeout_ = pnh_.param("mode_switch_timeout", 5.0);
  brightness_to_min_ = pnh_.param("brightness_to_min", true);
  contrast_to_max_ = pnh_.param("contrast_to_max", true);
  exposure_control_ = pnh_.param("exposure_control", true);
  initial_exposure_ = pnh_.param("initial_exposure", -1);

  std::vector<std::string> fmts;
  if (!pnh_.getParam("pixel_formats", fmts))
    fmts = {"yuyv", "uyvy", "grey"};
  for (const std::string& f : fmts)
  {
    if (auto p = parseFormatName(f))
      pixel_formats_.push_back(*p);
    else
      errors.push_back("~pixel_formats: unknown format '" + f + "' (valid: yuyv, uyvy, grey)");
  }
  if (pixel_formats_.empty() && errors.empty())
    errors.push_back("~pixel_formats is empty (valid: yuyv, uyvy, grey)");
  if (buffers_ < 2 || buffers_ > 32)
    errors.push_back("~buffers " + std::to_string(buffers_) + " not in [2, 32]");
  if (!(timestamp_latency_ >= 0.0 && timestamp_latency_ < 1.0))
    errors.push_back("~timestamp_latency " + fmt(timestamp_latency_, 3) + " s not in [0, 1)");
  if (!(frame_timeout_ > 0.0))
    errors.push_back("~frame_timeout " + fmt(frame_timeout_) + " s must be > 0");
  if (!(reconnect_period_ > 0.0))
    errors.push_back("~reconnect_period " + fmt(reconnect_period_) + " s must be > 0");

  const char* mode_names[] = {"low", "high"};
  const int default_w[] = {176, 352}, default_h[] = {144, 288};
  const double default_fps[] = {6.0, 3.0};
  for (int i = 0; i < 2; ++i)
  {
    Mode m;
    const std::string n = mode_names[i];
    m.name = n;
    m.width = static_cast<uint32_t>(std::max(0, pnh_.param(n + "_width", default_w[i])));
    m.height = static_cast<uint32_t>(std::max(0, pnh_.param(n + "_height", default_h[i])));
    m.frame_rate = pnh_.param(n + "_frame_rate", default_fps[i]);
    m.camera_info_url =
        pnh_.param<std::string>("camera_info_url_" + n, "package://ceiling_lamp_nav/config/camera_" + n + ".yaml");
    if (m.width == 0 || m.height == 0 || m.width % 2 != 0)
      errors.push_back("~" + n + "_width/~" + n + "_height " + std::to_string(m.width) + "x" +
                       std::to_string(m.height) + ": must be positive, width even (YUV 4:2:2)");
    if (!(m.frame_rate >= 0.0 && m.frame_rate <= 1000.0))
      errors.push_back("~" + n + "_frame_rate " + fmt(m.frame_rate) + " not in [0, 1000] (0 = driver default)");
    // One manager per mode, each in its own namespace (~low/set_camera_info, ~high/set_camera_info).
    m.info_manager = std::make_unique<camera_info_manager::CameraInfoManager>(ros::NodeHandle(pnh_, n),
                                                                                camera_name, m.camera_info_url);
    modes_.push_back(std::move(m));
  }
  const std::string initial = pnh_.param<std::string>("initial_mode", "low");
  active_mode_ = modes_.size();
  for (size_t i = 0; i < modes_.size(); ++i)
    if (modes_[i].name == initial)
      active_mode_ = i;
  if (active_mode_ == modes_.size())
  {
    errors.push_back("~initial_mode '" + initial + "' unknown (valid: low, high)");
    active_mode_ = 0;
  }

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
  const std::string ec_err = validateExposureConfig(ec);
  if (!ec_err.empty())
    errors.push_back("~exposure_*: " + ec_err);
  else
    exposure_ = std::make_unique<ExposureController>(ec);

  for (const std::string& e : errors)
    param_error_ += (param_error_.empty() ? "" : "; ") + e;

  updater_.setHardwareID(device_path_);
  updater_.add("camera capture", this, &CaptureRos::diagnose);
  resolution_srv_ = nh_.advertiseService("camera/set_resolution", &CaptureRos::setResolutionCb, this);
  diag_timer_ = nh_.createTimer(ros::Duration(0.5), &CaptureRos::diagTimerCb, this);
  if (!param_error_.empty())
  {
    ROS_ERROR("%s: invalid parameters, not capturing: %s", name_.c_str(), param_error_.c_str());
    running_ = false;
    return;
  }
  camera_pub_ = it_.advertiseCamera("camera/image_raw", 1);
  thread_ = std::thread(&CaptureRos::captureLoop, this);
}

CaptureRos::~CaptureRos()
{
  running_ = false;
  cv_.notify_all();
  if (thread_.joinable())
    thread_.join();
  camera_.reset();
}

void CaptureRos::sleepInterruptible(double seconds)
{
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::duration<double>(seconds),
               [this] { return !running_ || request_id_ > applied_id_; });
}

void CaptureRos::captureLoop()
{
  while (running_)
  {
    if (!camera_ && !openDevice())
    {
      SwitchResult r;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (request_id_ > applied_id_)
        {
          active_mode_ = requested_mode_;
          const Mode& m = modes_[active_mode_];
          r.message = "no camera (" + last_error_ + "); mode '" + m.name + "' will be used once " + device_path_ +
                      " opens";
          r.width = m.width;
          r.height = m.height;
          r.frame_rate = m.frame_rate;
        }
      }
      finishPendingRequest(r);
      sleepInterruptible(reconnect_period_);
      continue;
    }
    size_t wanted = 0;
    bool switch_now = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (request_id_ > applied_id_)
      {
        wanted = requested_mode_;
        switch_now = true;
      }
    }
    if (switch_now)
    {
      SwitchResult r;
      applyMode(wanted, &r);
      finishPendingRequest(r);
      continue;
    }
    try
    {
      CapturedFrame f;
      // Short slices so that the destructor and mode switches never wait long.
      if (!camera_->waitFrame(0.1, f))
      {
        const double silent = monotonicNow() - last_frame_mono_;
        if (silent > frame_timeout_)
        {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            ++stats_.timeouts;
          }
          ROS_WARN_THROTTLE(5.0, "%s: no frame from %s for %.1f s (camera/image_raw stalls); reopening after %.1f s",
                            name_.c_str(), device_path_.c_str(), silent, 3.0 * frame_timeout_);
          if (silent > 3.0 * frame_timeout_)
            throw std::runtime_error(device_path_ + ": no frame for " + fmt(silent, 1) +
                                     " s (the driver stalled; reopening the device)");
        }
        continue;
      }
      const ros::Time now = ros::Time::now();
      last_frame_mono_ = f.dequeue_monotonic;
      processFrame(f, now);
      camera_->releaseFrame(f);
    }
    catch (const std::exception& e)
    {
      deviceError(e.what());
    }
  }
  camera_.reset();
}

void CaptureRos::deviceError(const std::string& what)
{
  camera_.reset();
  have_sequence_ = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connected_ = false;
    last_error_ = what;
    ++stats_.device_errors;
  }
  ROS_ERROR_THROTTLE(5.0, "%s: camera error, camera/image_raw stopped: %s; retrying every %.1f s", name_.c_str(),
                     what.c_str(), reconnect_period_);
}

bool CaptureRos::openDevice()
{
  try
  {
    camera_ = std::make_unique<V4l2Camera>(device_path_);
    configureControls();
    size_t mode;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      mode = active_mode_;
    }
    applyMode(mode, nullptr);
    if (!camera_)
      return false;  // applyMode failed and recorded why
    {
      std::lock_guard<std::mutex> lock(mutex_);
      description_ = camera_->description();
      ++stats_.opens;  // every open after the first is a reconnect
    }
    ROS_INFO("%s: %s (%s) streaming %ux%u %s at %.1f fps on camera/image_raw (%s)", name_.c_str(),
             device_path_.c_str(), camera_->description().c_str(), format_.width, format_.height,
             fourccToString(format_.fourcc).c_str(), format_.frame_rate, output_mono8_ ? "mono8" : toEncoding(format_.format));
    return true;
  }
  catch (const std::exception& e)
  {
    camera_.reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      connected_ = false;
      last_error_ = e.what();
    }
    ROS_ERROR_THROTTLE(10.0, "%s: %s; retrying every %.1f s", name_.c_str(), e.what(), reconnect_period_);
    return false;
  }
}

void CaptureRos::configureControls()
{
  // Paper, section II: brightness at its minimum and contrast at its maximum reduce the lamps'
  // reflections on the ceiling; exposure then follows the measured background.
  std::string note;
  int32_t brightness = 0, contrast = 0;
  bool b_set = false, c_set = false;
  if (brightness_to_min_)
  {
    if (auto r = camera_->queryControl(V4L2_CID_BRIGHTNESS))
    {
      camera_->setControl(V4L2_CID_BRIGHTNESS, r->minimum);
      brightness = r->minimum;
      b_set = true;
    }
    else
      note += "no brightness control; ";
  }
  if (contrast_to_max_)
  {
    if (auto r = camera_->queryControl(V4L2_CID_CONTRAST))
    {
      camera_->setControl(V4L2_CID_CONTRAST, r->maximum);
      contrast = r->maximum;
      c_set = true;
    }
    else
      note += "no contrast control; ";
  }
  exposure_range_.reset();
  if (exposure_control_ && exposure_)
  {
    exposure_range_ = camera_->enableManualExposure();
    if (exposure_range_ && exposure_range_->maximum > exposure_range_->minimum)
    {
      exposure_->setRange(exposure_range_->minimum, exposure_range_->maximum, exposure_range_->step);
      int32_t e = camera_->getControl(exposure_range_->id);
      if (initial_exposure_ >= 0)
      {
        e = std::clamp<int32_t>(initial_exposure_, exposure_range_->minimum, exposure_range_->maximum);
        camera_->setControl(exposure_range_->id, e);
      }
      exposure_value_ = e;
    }
    else
    {
      exposure_range_.reset();
      note += "no manual exposure control (exposure not regulated); ";
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.control_note = note;
  stats_.brightness = brightness;
  stats_.contrast = contrast;
  stats_.brightness_set = b_set;
  stats_.contrast_set = c_set;
  stats_.exposure = exposure_range_ ? exposure_value_ : -1.0;
}

void CaptureRos::applyMode(size_t mode_index, SwitchResult* result)
{
  const Mode& m = modes_[mode_index];
  try
  {
    const CaptureFormat f = camera_->setFormat(m.width, m.height, m.frame_rate, pixel_formats_);
    camera_->startStreaming(static_cast<unsigned>(buffers_));
    last_frame_mono_ = monotonicNow();
    have_sequence_ = false;
    if (exposure_)
      exposure_->reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_mode_ = mode_index;
      format_ = f;
      connected_ = true;
      last_error_.clear();
      stats_.window_start = -1.0;
    }
    updateCameraInfo();
    if (result)
    {
      result->width = f.width;
      result->height = f.height;
      result->frame_rate = f.frame_rate > 0.0 ? f.frame_rate : m.frame_rate;
      result->success = f.width == m.width && f.height == m.height;
      result->message = "mode '" + m.name + "': " + std::to_string(f.width) + "x" + std::to_string(f.height) + " " +
                        fourccToString(f.fourcc) + " at " + fmt(result->frame_rate, 1) + " fps";
      if (!result->success)
        result->message += " (asked " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                           ", the driver chose another size; camera_info is scaled to it)";
      ROS_INFO("%s: camera/set_resolution: %s", name_.c_str(), result->message.c_str());
    }
  }
  catch (const std::exception& e)
  {
    if (result)
    {
      result->success = false;
      result->message = std::string("switching to mode '") + m.name + "' failed: " + e.what();
      result->width = m.width;
      result->height = m.height;
      result->frame_rate = m.frame_rate;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_mode_ = mode_index;  // retried with this mode on reconnect
    }
    deviceError(e.what());
  }
}

void CaptureRos::updateCameraInfo()
{
  size_t mode;
  CaptureFormat f;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    mode = active_mode_;
    f = format_;
  }
  const Mode& m = modes_[mode];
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
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.info_note = note;
  stats_.info_calibrated = info_template_.K[0] != 0.0;
}

void CaptureRos::processFrame(const CapturedFrame& f, const ros::Time& dequeue_time)
{
  const CaptureFormat& cf = format_;  // written only by this thread
  uint64_t drops = 0;
  if (have_sequence_ && f.sequence > last_sequence_ + 1)
    drops = f.sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = f.sequence;
  const size_t row_bytes = static_cast<size_t>(cf.width) * bytesPerPixel(cf.format);
  const size_t needed = static_cast<size_t>(cf.bytes_per_line) * (cf.height - 1) + row_bytes;
  const bool bad = f.error_flag || f.bytes < needed;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.captured;
    stats_.driver_drops += drops;
    if (f.error_flag)
      ++stats_.error_frames;
    else if (f.bytes < needed)
      ++stats_.short_frames;
  }
  if (bad)
  {
    ROS_WARN_THROTTLE(5.0, "%s: dropped a frame from %s (%s: %zu of %zu bytes); camera/image_raw skips it", name_.c_str(),
                      device_path_.c_str(), f.error_flag ? "driver flagged it corrupt" : "short frame", f.bytes, needed);
    return;
  }
  const int w = static_cast<int>(cf.width), h = static_cast<int>(cf.height);

  // Exposure: measured on the device buffer itself (sparse samples, no copy).
  ExposureUpdate up;
  bool have_update = false;
  if (exposure_range_ && exposure_)
  {
    up = exposure_->update(makeLumaView(cf.format, f.data, w, h, cf.bytes_per_line), exposure_value_);
    have_update = true;
  }

  if (camera_pub_.getNumSubscribers() > 0)
  {
    const double age = frameAge(f, timestamp_latency_);
    auto img = boost::make_shared<sensor_msgs::Image>();
    img->header.stamp = dequeue_time - ros::Duration(age);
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
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.published;
  }

  if (have_update)
  {
    if (up.changed)
    {
      camera_->setControl(exposure_range_->id, static_cast<int32_t>(std::lround(up.exposure)));
      exposure_value_ = up.exposure;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.background = up.measurement.background;
    stats_.exposure = exposure_value_;
    stats_.exposure_settled = up.settled;
    stats_.exposure_writes += up.changed;
  }
}

void CaptureRos::finishPendingRequest(const SwitchResult& r)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (request_id_ <= applied_id_)
      return;
    applied_id_ = request_id_;
    last_result_ = r;
  }
  cv_.notify_all();
}

bool CaptureRos::setResolutionCb(SetResolution::Request& req, SetResolution::Response& res)
{
  std::string valid;
  size_t index = modes_.size();
  for (size_t i = 0; i < modes_.size(); ++i)
  {
    valid += (valid.empty() ? "" : ", ") + modes_[i].name;
    if (modes_[i].name == req.mode)
      index = i;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  const Mode& cur = modes_[active_mode_];
  res.width = connected_ ? format_.width : cur.width;
  res.height = connected_ ? format_.height : cur.height;
  res.frame_rate = connected_ && format_.frame_rate > 0.0 ? format_.frame_rate : cur.frame_rate;
  if (index == modes_.size())
  {
    res.success = false;
    res.message = "unknown mode '" + req.mode + "' (valid: " + valid + "); staying in '" + cur.name + "'";
    ROS_WARN("%s: camera/set_resolution: %s", name_.c_str(), res.message.c_str());
    return true;
  }
  if (!param_error_.empty() || !running_)
  {
    res.success = false;
    res.message = "capture is not running (invalid parameters: " + param_error_ + ")";
    return true;
  }
  const uint64_t id = ++request_id_;
  requested_mode_ = index;
  cv_.notify_all();
  const bool done = cv_.wait_for(lock, std::chrono::duration<double>(mode_switch_timeout_),
                                 [this, id] { return applied_id_ >= id || !running_; });
  if (!done || applied_id_ < id)
  {
    res.success = false;
    res.message = "mode '" + req.mode + "' requested but the camera did not restart within " +
                  fmt(mode_switch_timeout_, 1) + " s (it is applied when it does)";
    return true;
  }
  if (applied_id_ > id)
  {
    // a later request overtook this one
    res.success = false;
    res.message = "superseded by a later camera/set_resolution request";
    return true;
  }
  res.success = last_result_.success;
  res.message = last_result_.message;
  res.width = last_result_.width;
  res.height = last_result_.height;
  res.frame_rate = last_result_.frame_rate;
  return true;
}

void CaptureRos::diagTimerCb(const ros::TimerEvent&)
{
  updater_.update();
}

void CaptureRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = monotonicNow();
  double rate = 0.0;
  if (stats_.window_start > 0.0 && now > stats_.window_start)
    rate = static_cast<double>(stats_.captured - stats_.window_captured) / (now - stats_.window_start);
  const bool rate_valid = stats_.window_start > 0.0 && now - stats_.window_start > 0.5;
  stats_.window_start = now;
  stats_.window_captured = stats_.captured;
  const Mode& m = modes_[active_mode_];
  const double expected = format_.frame_rate > 0.0 ? format_.frame_rate : m.frame_rate;

  if (!param_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters, not capturing: " + param_error_);
  else if (!connected_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "no camera: " + (last_error_.empty() ? std::string("opening ") + device_path_ : last_error_));
  else if (rate_valid && expected > 0.0 && rate < 0.5 * expected)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "frame rate " + fmt(rate, 1) + " fps, below half the expected " + fmt(expected, 1) + " fps");
  else if (!stats_.info_calibrated)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, stats_.info_note);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "streaming " + std::to_string(format_.width) + "x" +
                                                            std::to_string(format_.height) + " " +
                                                            fourccToString(format_.fourcc));
  stat.add("device", device_path_);
  stat.add("camera", description_);
  stat.add("connected", connected_ ? "true" : "false");
  stat.add("last error", last_error_);
  stat.add("mode", m.name);
  stat.add("width", format_.width);
  stat.add("height", format_.height);
  stat.add("pixel format", format_.fourcc ? fourccToString(format_.fourcc) : std::string());
  stat.add("output encoding", output_mono8_ ? std::string("mono8") : std::string(toEncoding(format_.format)));
  stat.add("frame rate (fps)", fmt(rate, 2));
  stat.add("expected frame rate (fps)", fmt(expected, 2));
  stat.add("frames captured", stats_.captured);
  stat.add("frames published", stats_.published);
  stat.add("frames dropped by the driver (sequence gaps)", stats_.driver_drops);
  stat.add("frames dropped: corrupt", stats_.error_frames);
  stat.add("frames dropped: short", stats_.short_frames);
  stat.add("frame timeouts", stats_.timeouts);
  stat.add("device errors", stats_.device_errors);
  stat.add("reconnects", stats_.opens > 0 ? stats_.opens - 1 : 0);
  stat.add("exposure control", exposure_control_ ? "on" : "off");
  stat.add("exposure", fmt(stats_.exposure, 0));
  stat.add("background (levels)", fmt(stats_.background, 1));
  stat.add("exposure settled", stats_.exposure_settled ? "true" : "false");
  stat.add("exposure writes", stats_.exposure_writes);
  stat.add("brightness", stats_.brightness_set ? std::to_string(stats_.brightness) : std::string("unchanged"));
  stat.add("contrast", stats_.contrast_set ? std::to_string(stats_.contrast) : std::string("unchanged"));
  stat.add("controls missing", stats_.control_note);
  stat.add("camera_info", stats_.info_note.empty() ? std::string("ok") : stats_.info_note);
}

}  // namespace ceiling_lamp_nav
