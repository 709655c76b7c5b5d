#include "ceiling_lamp_nav/capture/capture_session.h"

#include <linux/videodev2.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace ceiling_lamp_nav
{
namespace
{
// Frame waits are short slices so that stop() and mode requests never wait long.
constexpr double kFrameWaitSlice = 0.1;  // s

std::string modeNames(const std::vector<CaptureMode>& modes)
{
  std::string names;
  for (const CaptureMode& m : modes)
    names += (names.empty() ? "" : ", ") + m.name;
  return names;
}

std::vector<std::string> checkModes(const CaptureConfig& c)
{
  const std::string& p = c.parameter_prefix;
  std::vector<std::string> errors;
  if (c.modes.empty())
    errors.push_back(p + "modes: none configured");
  for (const CaptureMode& m : c.modes)
  {
    const std::string& n = m.name;
    if (m.width == 0 || m.height == 0 || m.width % 2 != 0)
      errors.push_back(p + n + "_width/" + p + n + "_height " + std::to_string(m.width) + "x" +
                       std::to_string(m.height) + ": must be positive, width even (YUV 4:2:2)");
    if (!(m.frame_rate >= 0.0 && m.frame_rate <= 1000.0))
      errors.push_back(p + n + "_frame_rate " + formatFixed(m.frame_rate) + " not in [0, 1000] (0 = driver default)");
  }
  const bool known = std::any_of(c.modes.begin(), c.modes.end(),
                                 [&](const CaptureMode& m) { return m.name == c.initial_mode; });
  if (!known)
    errors.push_back(p + "initial_mode '" + c.initial_mode + "' unknown (valid: " + modeNames(c.modes) + ")");
  return errors;
}
}  // namespace

std::string formatFixed(double x, int precision)
{
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << x;
  return s.str();
}

std::optional<PixelFormat> parseCaptureFormatName(const std::string& name)
{
  std::string l = name;
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (l == "yuyv" || l == "yuy2" || l == "yuv422_yuy2")
    return PixelFormat::Yuyv;
  if (l == "uyvy" || l == "yuv422")
    return PixelFormat::Uyvy;
  if (l == "grey" || l == "gray" || l == "mono8")
    return PixelFormat::Mono8;
  return std::nullopt;
}

std::vector<std::string> validateCaptureConfig(const CaptureConfig& c)
{
  const std::string& p = c.parameter_prefix;
  std::vector<std::string> errors;
  for (const std::string& f : c.pixel_formats)
    if (!parseCaptureFormatName(f))
      errors.push_back(p + "pixel_formats: unknown format '" + f + "' (valid: yuyv, uyvy, grey)");
  if (c.pixel_formats.empty())
    errors.push_back(p + "pixel_formats is empty (valid: yuyv, uyvy, grey)");
  if (c.buffers < 2 || c.buffers > 32)
    errors.push_back(p + "buffers " + std::to_string(c.buffers) + " not in [2, 32]");
  if (!(c.timestamp_latency >= 0.0 && c.timestamp_latency < 1.0))
    errors.push_back(p + "timestamp_latency " + formatFixed(c.timestamp_latency, 3) + " s not in [0, 1)");
  const bool latency_ok = c.timestamp_latency >= 0.0 && c.timestamp_latency < 1.0;  // else reported above
  if (latency_ok && !(c.timestamp_max_latency >= c.timestamp_latency && c.timestamp_max_latency <= 2.0))
    errors.push_back(p + "timestamp_max_latency " + formatFixed(c.timestamp_max_latency, 3) + " s not in [" + p +
                     "timestamp_latency (" + formatFixed(c.timestamp_latency, 3) + " s), 2]");
  if (!(c.frame_timeout > 0.0))
    errors.push_back(p + "frame_timeout " + formatFixed(c.frame_timeout) + " s must be > 0");
  if (!(c.reconnect_period > 0.0))
    errors.push_back(p + "reconnect_period " + formatFixed(c.reconnect_period) + " s must be > 0");
  for (std::string& e : checkModes(c))
    errors.push_back(std::move(e));
  const std::string exposure = validateExposureConfig(c.exposure);
  if (!exposure.empty())
    errors.push_back(p + "exposure_*: " + exposure);
  return errors;
}

CaptureSession::CaptureSession(CaptureConfig config, CaptureSink* sink, DeviceFactory factory, Clock clock)
  : config_(std::move(config))
  , problems_(validateCaptureConfig(config_))
  , sink_(sink ? sink : &default_sink_)
  , factory_(std::move(factory))
  , clock_(std::move(clock))
  , frame_age_(config_.timestamp_latency, config_.timestamp_max_latency)
  , running_(problems_.empty())
{
  for (const std::string& f : config_.pixel_formats)
    if (auto p = parseCaptureFormatName(f))
      pixel_formats_.push_back(*p);
  for (size_t i = 0; i < config_.modes.size(); ++i)
    if (config_.modes[i].name == config_.initial_mode)
      stats_.mode = i;
  if (validateExposureConfig(config_.exposure).empty())
    exposure_ = std::make_unique<ExposureController>(config_.exposure);
}

const CaptureMode& CaptureSession::modeAt(size_t index) const
{
  static const CaptureMode kNone;
  return index < config_.modes.size() ? config_.modes[index] : kNone;
}

void CaptureSession::stop()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  cv_.notify_all();
}

void CaptureSession::pause(double seconds)
{
  if (!(seconds > 0.0))
    return;
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::duration<double>(seconds),
               [this] { return !running_ || request_id_ > applied_id_; });
}

double CaptureSession::step()
{
  if (!running_)
    return 0.0;
  if (!device_)
  {
    const double wait = open_failed_ ? next_open_ - clock_() : 0.0;
    if (wait > 0.0 && !modeRequestPending())
      return wait;
    if (!openDevice())
    {
      answerWhileMissing();
      open_failed_ = true;
      next_open_ = clock_() + config_.reconnect_period;
      return config_.reconnect_period;
    }
    open_failed_ = false;
  }
  uint64_t id = 0;
  size_t wanted = 0;
  if (takeRequest(id, wanted))
  {
    ModeSwitchResult r;
    applyMode(wanted, &r);
    finishRequest(id, r);
    return 0.0;
  }
  readFrame();
  return 0.0;
}

// --- opening the device -------------------------------------------------------------------------

bool CaptureSession::openDevice()
{
  try
  {
    device_ = factory_(config_.device);
    if (!device_)
      throw std::runtime_error(config_.device + ": cannot open: the device factory made no device");
    configureControls();
    size_t mode;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      mode = stats_.mode;
    }
    applyMode(mode, nullptr);
    if (!device_)
      return false;  // applyMode failed and recorded why
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.description = device_->description();
      ++stats_.opens;  // every open after the first is a reconnect
    }
    sink_->opened(device_->description(), format_);
    return true;
  }
  catch (const std::exception& e)
  {
    device_.reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.connected = false;
      stats_.last_error = e.what();
    }
    sink_->openFailed(e.what());
    return false;
  }
}

void CaptureSession::configureControls()
{
  // Paper, section II: brightness at its minimum and contrast at its maximum reduce the lamps'
  // reflections on the ceiling; exposure then follows the measured background.
  std::string note;
  int32_t brightness = 0, contrast = 0;
  bool b_set = false, c_set = false;
  if (config_.brightness_to_min)
  {
    if (auto r = device_->queryControl(V4L2_CID_BRIGHTNESS))
    {
      device_->setControl(V4L2_CID_BRIGHTNESS, r->minimum);
      brightness = r->minimum;
      b_set = true;
    }
    else
      note += "no brightness control; ";
  }
  if (config_.contrast_to_max)
  {
    if (auto r = device_->queryControl(V4L2_CID_CONTRAST))
    {
      device_->setControl(V4L2_CID_CONTRAST, r->maximum);
      contrast = r->maximum;
      c_set = true;
    }
    else
      note += "no contrast control; ";
  }
  setupExposure(note);
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.control_note = note;
  stats_.brightness = brightness;
  stats_.contrast = contrast;
  stats_.brightness_set = b_set;
  stats_.contrast_set = c_set;
  stats_.exposure = exposure_range_ ? exposure_value_ : -1.0;
}

void CaptureSession::setupExposure(std::string& note)
{
  exposure_range_.reset();
  if (!config_.exposure_control || !exposure_)
    return;
  exposure_range_ = device_->enableManualExposure();
  if (exposure_range_ && exposure_range_->maximum > exposure_range_->minimum)
  {
    exposure_->setRange(exposure_range_->minimum, exposure_range_->maximum, exposure_range_->step);
    int32_t e = device_->getControl(exposure_range_->id);
    if (config_.initial_exposure >= 0)
    {
      e = std::clamp<int32_t>(config_.initial_exposure, exposure_range_->minimum, exposure_range_->maximum);
      device_->setControl(exposure_range_->id, e);
    }
    exposure_value_ = e;
  }
  else
  {
    exposure_range_.reset();
    note += "no manual exposure control (exposure not regulated); ";
  }
}

// --- modes ----------------------------------------------------------------------------------------

void CaptureSession::applyMode(size_t mode_index, ModeSwitchResult* result)
{
  const CaptureMode& m = modeAt(mode_index);
  try
  {
    const CaptureFormat f = device_->setFormat(m.width, m.height, m.frame_rate, pixel_formats_);
    device_->startStreaming(static_cast<unsigned>(config_.buffers));
    last_frame_time_ = clock_();
    have_sequence_ = false;
    frame_age_.reset();  // a new stream may bring a new driver clock offset
    if (exposure_)
      exposure_->reset();
    format_ = f;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.mode = mode_index;
      stats_.format = f;
      stats_.connected = true;
      stats_.last_error.clear();
      ++stats_.format_changes;
    }
    sink_->formatChanged(f, mode_index);
    if (result)
    {
      describeSwitch(m, f, *result);
      sink_->modeSwitched(*result);
    }
  }
  catch (const std::exception& e)
  {
    if (result)
    {
      result->outcome = ModeSwitchOutcome::Failed;
      result->success = false;
      result->message = std::string("switching to mode '") + m.name + "' failed: " + e.what();
      result->width = m.width;
      result->height = m.height;
      result->frame_rate = m.frame_rate;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.mode = mode_index;  // retried with this mode on reconnect
    }
    deviceError(e.what());
  }
}

void CaptureSession::describeSwitch(const CaptureMode& m, const CaptureFormat& f, ModeSwitchResult& r) const
{
  r.outcome = ModeSwitchOutcome::Applied;
  r.width = f.width;
  r.height = f.height;
  r.frame_rate = f.frame_rate > 0.0 ? f.frame_rate : m.frame_rate;
  r.success = f.width == m.width && f.height == m.height;
  r.message = "mode '" + m.name + "': " + std::to_string(f.width) + "x" + std::to_string(f.height) + " " +
              fourccToString(f.fourcc) + " at " + formatFixed(r.frame_rate, 1) + " fps";
  if (!r.success)
    r.message += " (asked " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                 ", the driver chose another size; camera_info is scaled to it)";
}

void CaptureSession::answerWhileMissing()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (request_id_ <= applied_id_)
      return;
    stats_.mode = requested_mode_;
    const CaptureMode& m = modeAt(requested_mode_);
    ModeSwitchResult r;
    r.outcome = ModeSwitchOutcome::NoDevice;
    r.message = "no camera (" + stats_.last_error + "); mode '" + m.name + "' will be used once " + config_.device +
                " opens";
    r.width = m.width;
    r.height = m.height;
    r.frame_rate = m.frame_rate;
    applied_id_ = request_id_;
    last_result_ = r;
  }
  cv_.notify_all();
}

bool CaptureSession::takeRequest(uint64_t& id, size_t& mode)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (request_id_ <= applied_id_)
    return false;
  id = request_id_;
  mode = requested_mode_;
  return true;
}

void CaptureSession::finishRequest(uint64_t id, const ModeSwitchResult& r)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (id <= applied_id_)
      return;
    // A request that came during the switch stays pending and is applied at the next step.
    applied_id_ = id;
    last_result_ = r;
  }
  cv_.notify_all();
}

ModeRequest CaptureSession::submitMode(const std::string& mode)
{
  ModeRequest req;
  req.mode = mode;
  size_t index = config_.modes.size();
  for (size_t i = 0; i < config_.modes.size(); ++i)
    if (config_.modes[i].name == mode)
      index = i;
  ModeSwitchResult& a = req.answer;
  std::lock_guard<std::mutex> lock(mutex_);
  const CaptureMode& cur = modeAt(stats_.mode);
  a.width = stats_.connected ? stats_.format.width : cur.width;
  a.height = stats_.connected ? stats_.format.height : cur.height;
  a.frame_rate = stats_.connected && stats_.format.frame_rate > 0.0 ? stats_.format.frame_rate : cur.frame_rate;
  if (index == config_.modes.size())
  {
    a.outcome = ModeSwitchOutcome::UnknownMode;
    a.message = "unknown mode '" + mode + "' (valid: " + modeNames(config_.modes) + "); staying in '" + cur.name + "'";
    return req;
  }
  if (!problems_.empty() || !running_)
  {
    std::string joined;
    for (const std::string& p : problems_)
      joined += (joined.empty() ? "" : "; ") + p;
    a.outcome = ModeSwitchOutcome::NotRunning;
    a.message = "capture is not running (invalid parameters: " + joined + ")";
    return req;
  }
  req.id = ++request_id_;
  requested_mode_ = index;
  cv_.notify_all();  // wakes the capture thread's pause()
  return req;
}

ModeSwitchResult CaptureSession::awaitMode(const ModeRequest& request, double timeout)
{
  if (request.id == 0)
    return request.answer;
  std::unique_lock<std::mutex> lock(mutex_);
  const bool done = cv_.wait_for(lock, std::chrono::duration<double>(timeout),
                                 [&] { return applied_id_ >= request.id || !running_; });
  ModeSwitchResult r = request.answer;
  r.success = false;
  if (!done || applied_id_ < request.id)
  {
    r.outcome = ModeSwitchOutcome::TimedOut;
    r.message = "mode '" + request.mode + "' requested but the camera did not restart within " +
                formatFixed(timeout, 1) + " s (it is applied when it does)";
    return r;
  }
  if (applied_id_ > request.id)
  {
    r.outcome = ModeSwitchOutcome::Superseded;
    r.message = "superseded by a later camera/set_resolution request";
    return r;
  }
  return last_result_;
}

ModeSwitchResult CaptureSession::requestMode(const std::string& mode)
{
  return awaitMode(submitMode(mode), config_.mode_switch_timeout);
}

bool CaptureSession::modeRequestPending() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return request_id_ > applied_id_;
}

CaptureStats CaptureSession::stats() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

// --- frames -------------------------------------------------------------------------------------

void CaptureSession::readFrame()
{
  try
  {
    CapturedFrame f;
    if (!device_->waitFrame(kFrameWaitSlice, f))
    {
      checkStall();
      return;
    }
    sink_->frameDequeued();
    last_frame_time_ = f.dequeue_monotonic;
    processFrame(f);
    device_->releaseFrame(f);
  }
  catch (const std::exception& e)
  {
    deviceError(e.what());
  }
}

void CaptureSession::checkStall()
{
  const double silent = clock_() - last_frame_time_;
  if (!(silent > config_.frame_timeout))
    return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.timeouts;
  }
  sink_->stalled(silent);
  if (silent > 3.0 * config_.frame_timeout)
    throw std::runtime_error(config_.device + ": no frame for " + formatFixed(silent, 1) +
                             " s (the driver stalled; reopening the device)");
}

bool CaptureSession::accountFrame(const CapturedFrame& f)
{
  uint64_t drops = 0;
  if (have_sequence_ && f.sequence > last_sequence_ + 1)
    drops = f.sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = f.sequence;
  const size_t row_bytes = static_cast<size_t>(format_.width) * bytesPerPixel(format_.format);
  const size_t needed = static_cast<size_t>(format_.bytes_per_line) * (format_.height - 1) + row_bytes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.captured;
    stats_.driver_drops += drops;
    if (f.error_flag)
      ++stats_.error_frames;
    else if (f.bytes < needed)
      ++stats_.short_frames;
  }
  if (f.error_flag || f.bytes < needed)
  {
    sink_->frameDropped(f.error_flag, f.bytes, needed);
    return false;
  }
  return true;
}

void CaptureSession::processFrame(const CapturedFrame& f)
{
  if (!accountFrame(f))
    return;
  const int w = static_cast<int>(format_.width), h = static_cast<int>(format_.height);

  // Exposure: measured on the device buffer itself (sparse samples, no copy), before the sink reads
  // the frame; the control is written after it, so that the frame goes out first.
  ExposureUpdate up;
  bool have_update = false;
  if (exposure_range_ && exposure_)
  {
    up = exposure_->update(makeLumaView(format_.format, f.data, w, h, format_.bytes_per_line), exposure_value_);
    have_update = true;
  }
  const double age = frame_age_.age(f);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.stamp_source = frame_age_.source();
    stats_.driver_clock_offset = frame_age_.offset();
    stats_.driver_least_delay = frame_age_.leastDelay();
    stats_.offset_frames += frame_age_.source() == FrameAgeSource::Corrected;
  }
  if (sink_->wantsFrame())
  {
    sink_->frame(f, format_, age);
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.published;
  }
  if (have_update)
    applyExposure(up);
}

void CaptureSession::applyExposure(const ExposureUpdate& up)
{
  if (up.changed)
  {
    device_->setControl(exposure_range_->id, static_cast<int32_t>(std::lround(up.exposure)));
    exposure_value_ = up.exposure;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.background = up.measurement.background;
  stats_.exposure = exposure_value_;
  stats_.exposure_settled = up.settled;
  stats_.exposure_writes += up.changed;
}

void CaptureSession::deviceError(const std::string& what)
{
  device_.reset();
  have_sequence_ = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.connected = false;
    stats_.last_error = what;
    ++stats_.device_errors;
  }
  sink_->deviceError(what);
}

}  // namespace ceiling_lamp_nav
