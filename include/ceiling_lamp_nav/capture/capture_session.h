#pragma once
//! @file capture_session.h
//! @brief The webcam's capture policy, ROS-free: the device is opened, and reopened every
//! reconnect_period while it is missing, at once after it failed, and when it stalled for more than
//! 3 x frame_timeout; the camera controls of the paper (section II) are set when it opens
//! (brightness to its minimum, contrast to its maximum, manual exposure regulated by
//! ExposureController on every frame); the configured modes are switched on request; frames are
//! accounted (driver sequence gaps, corrupt and short frames) and handed to a CaptureSink.
//!
//! Threads: step() and pause() run on one thread (the capture thread), which alone touches the
//! device and calls the sink; submitMode(), awaitMode(), requestMode(), modeRequestPending(),
//! stats() and stop() may be called from any thread. The ROS layer's capture thread is
//! `while (session.running()) session.pause(session.step());`; tests call step() with a fake device
//! and a fake clock, and never wait.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ceiling_lamp_nav/capture/capture_device.h"
#include "ceiling_lamp_nav/capture/exposure_controller.h"
#include "ceiling_lamp_nav/capture/frame_age.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/capture/v4l2_camera.h"

namespace ceiling_lamp_nav
{

//! @brief One resolution the camera can be switched to (paper, section II: "low" while
//! travelling, "high" near the goal). Its parameters are named <name>_width, <name>_height and
//! <name>_frame_rate in problem messages.
struct CaptureMode
{
  std::string name;
  uint32_t width = 0;       //!< pixels, even (YUV 4:2:2)
  uint32_t height = 0;      //!< pixels
  double frame_rate = 0.0;  //!< frames/s asked of the driver, 0 = the driver's default
};

//! @brief Everything CaptureSession is configured with; the field names are the parameter names
//! (config/capture.yaml documents each).
struct CaptureConfig
{
  std::string device = "/dev/video0";  //!< device node
  //! @brief Pixel formats asked of the device, preferred first: yuyv (yuy2), uyvy, grey (gray, mono8).
  std::vector<std::string> pixel_formats{"yuyv", "uyvy", "grey"};
  int buffers = 4;                    //!< driver buffers, 2..32
  double timestamp_latency = 0.05;    //!< s, frame age when the driver's stamp is not usable, [0, 1)
  //! @brief s, largest plausible least delay between the driver's stamp and the dequeue; beyond it
  //! (or below 0) the driver's clock is offset and corrected (FrameAgeEstimator), [timestamp_latency, 2]
  double timestamp_max_latency = 0.25;
  double frame_timeout = 2.0;         //!< s without a frame: a timeout; 3x this: the device is reopened
  double reconnect_period = 1.0;      //!< s between attempts to open a missing device
  double mode_switch_timeout = 5.0;   //!< s that requestMode() waits for the camera to restart
  std::vector<CaptureMode> modes{{"low", 176, 144, 6.0}, {"high", 352, 288, 3.0}};
  std::string initial_mode = "low";   //!< name of the mode used when the device first opens
  bool brightness_to_min = true;      //!< set the brightness control to its minimum on open
  bool contrast_to_max = true;        //!< set the contrast control to its maximum on open
  bool exposure_control = true;       //!< manual exposure regulated from the measured background
  int initial_exposure = -1;          //!< exposure written on open (device units, clamped); -1 = keep
  ExposureConfig exposure;            //!< the exposure controller's tuning (parameters exposure_*)
  //! @brief Put before every parameter name in problem messages ("~" for ROS private parameters).
  std::string parameter_prefix;
};

//! @brief The pixel format of a name in CaptureConfig::pixel_formats (case-insensitive), nullopt
//! when unknown.
std::optional<PixelFormat> parseCaptureFormatName(const std::string& name);

//! @brief Every problem of a configuration, one sentence each naming the parameter, the value and
//! the valid range; empty when the configuration is usable.
std::vector<std::string> validateCaptureConfig(const CaptureConfig& config);

//! @brief Fixed-point text of x with `precision` decimals (numbers in capture messages).
std::string formatFixed(double x, int precision = 2);

//! @brief How a mode request ended.
enum class ModeSwitchOutcome
{
  Pending,      //!< submitted, not applied yet (only in a ModeRequest's answer)
  Applied,      //!< the camera restarted in the mode (success false when the driver chose another size)
  Failed,       //!< the switch failed (device error); the mode is retried when the device reopens
  NoDevice,     //!< no device: the mode is used once it opens
  UnknownMode,  //!< no mode of that name
  NotRunning,   //!< invalid configuration, or the session was stopped
  TimedOut,     //!< the camera did not restart within the wait
  Superseded,   //!< a later request was applied instead
};

//! @brief Answer to a mode request (the fields of camera/set_resolution's response).
struct ModeSwitchResult
{
  ModeSwitchOutcome outcome = ModeSwitchOutcome::Pending;
  bool success = false;  //!< the camera runs the mode at the configured size
  std::string message;   //!< what happened, for the user
  uint32_t width = 0;    //!< pixels the camera runs (or will run)
  uint32_t height = 0;
  double frame_rate = 0.0;  //!< frames/s
};

//! @brief A submitted mode request.
struct ModeRequest
{
  uint64_t id = 0;  //!< 0: answered at once (answer is final)
  std::string mode;
  //! @brief The final answer when id == 0; otherwise the size running at submission (kept by
  //! awaitMode() when the request times out or is superseded).
  ModeSwitchResult answer;
};

//! @brief Snapshot of the session's state and counters (for diagnostics).
struct CaptureStats
{
  bool connected = false;      //!< the device is open and streaming
  std::string last_error;      //!< why it is not (empty when connected)
  std::string description;     //!< card / driver of the last device opened
  size_t mode = 0;             //!< index in CaptureConfig::modes of the active (or next) mode
  CaptureFormat format;        //!< the format last run
  uint64_t format_changes = 0;  //!< formats applied so far (a frame-rate window restarts on a change)
  uint64_t captured = 0;       //!< frames dequeued
  uint64_t published = 0;      //!< frames given to the sink
  uint64_t driver_drops = 0;   //!< frames the driver dropped (gaps in its sequence numbers)
  uint64_t error_frames = 0;   //!< frames dropped: flagged corrupt by the driver
  uint64_t short_frames = 0;   //!< frames dropped: fewer bytes than the format needs
  uint64_t timeouts = 0;       //!< frame waits (0.1 s each) beyond frame_timeout without a frame
  uint64_t device_errors = 0;  //!< failures of an open device (unplugged, stalled, ioctl errors)
  uint64_t opens = 0;          //!< successful opens (every one after the first is a reconnect)
  uint64_t exposure_writes = 0;  //!< exposure control writes
  FrameAgeSource stamp_source = FrameAgeSource::Fallback;  //!< where the last frame's age came from
  double driver_clock_offset = 0.0;  //!< s, estimated offset of the driver's stamps (when corrected)
  double driver_least_delay = 0.0;   //!< s, least (dequeue - driver stamp) of the recent frames
  uint64_t offset_frames = 0;        //!< frames whose stamp was corrected for a driver clock offset
  double background = -1.0;    //!< last measured background, levels (-1: none yet)
  double exposure = -1.0;      //!< exposure applied, device units (-1: not regulated)
  bool exposure_settled = false;  //!< the controller is within its hysteresis band
  int32_t brightness = 0;      //!< brightness set on open (when brightness_set)
  int32_t contrast = 0;        //!< contrast set on open (when contrast_set)
  bool brightness_set = false;
  bool contrast_set = false;
  std::string control_note;    //!< the controls the device lacks ("no contrast control; ...")

  uint64_t reconnects() const { return opens > 0 ? opens - 1 : 0; }
};

//! @brief Where a session's frames and events go; called on the capture thread only, never with
//! the session's lock held. Every method has a default that ignores the call.
class CaptureSink
{
public:
  virtual ~CaptureSink() = default;

  //! @brief Right after a frame is dequeued, before anything else (the ROS layer reads its clock
  //! here: a frame's stamp is that time minus the age given to frame()).
  virtual void frameDequeued() {}
  //! @brief Whether frames are wanted now (no subscriber: no message built). Asked for every good
  //! frame; exposure is regulated whatever the answer.
  virtual bool wantsFrame() { return false; }
  //! @brief A good frame in the running format (valid during the call only); age: s between the
  //! frame's capture and its dequeue.
  virtual void frame(const CapturedFrame& /*frame*/, const CaptureFormat& /*format*/, double /*age*/) {}
  //! @brief The device runs a new format (after an open or a mode switch), in mode `mode` (index
  //! in CaptureConfig::modes).
  virtual void formatChanged(const CaptureFormat& /*format*/, size_t /*mode*/) {}
  //! @brief The device opened and streams `format`.
  virtual void opened(const std::string& /*description*/, const CaptureFormat& /*format*/) {}
  //! @brief Opening the device failed (retried after reconnect_period).
  virtual void openFailed(const std::string& /*what*/) {}
  //! @brief The open device failed and was closed (reopened at the next step).
  virtual void deviceError(const std::string& /*what*/) {}
  //! @brief No frame for `silent` s (> frame_timeout); reopened beyond 3 x frame_timeout.
  virtual void stalled(double /*silent*/) {}
  //! @brief A frame was dropped: corrupt (driver flag) or short (bytes < needed).
  virtual void frameDropped(bool /*corrupt*/, size_t /*bytes*/, size_t /*needed*/) {}
  //! @brief A mode request was applied: the camera restarted (outcome Applied).
  virtual void modeSwitched(const ModeSwitchResult& /*result*/) {}
};

//! @brief The capture policy of one camera (see the file comment).
class CaptureSession
{
public:
  //! @brief Makes the device for a device path; throws std::runtime_error when it cannot.
  using DeviceFactory = std::function<std::unique_ptr<CaptureDevice>(const std::string& device)>;
  //! @brief Monotonic time, s.
  using Clock = std::function<double()>;

  //! @brief Does not open the device (step() does). An invalid config (problems() not empty) makes
  //! a session that never runs but still answers requests and stats. sink may be null.
  explicit CaptureSession(CaptureConfig config, CaptureSink* sink = nullptr, DeviceFactory factory = openV4l2Camera,
                          Clock clock = monotonicNow);
  CaptureSession(const CaptureSession&) = delete;
  CaptureSession& operator=(const CaptureSession&) = delete;

  const CaptureConfig& config() const { return config_; }
  //! @brief validateCaptureConfig(config()).
  const std::vector<std::string>& problems() const { return problems_; }
  //! @brief False once stop() was called, and from the start when the config is invalid.
  bool running() const { return running_; }
  //! @brief Ends the session: running() turns false, pause() and awaitMode() return at once.
  void stop();

  //! @brief One iteration of the capture loop (capture thread): opens the device when it is
  //! missing and reconnect_period has passed since the last failed open (at once when a mode
  //! request waits), applies a pending mode request, or waits up to 0.1 s for a frame and handles
  //! it. Returns the time (s) to pause() before the next step: 0, or the time to the next open.
  double step();
  //! @brief Blocks up to `seconds` (real time), returning early on a mode request or stop().
  void pause(double seconds);

  //! @brief Submits a switch to the mode named `mode`; answered at once when the name is unknown
  //! or the session is not running. A later request supersedes one not yet applied.
  ModeRequest submitMode(const std::string& mode);
  //! @brief Waits up to `timeout` s (real time) for the request's result.
  ModeSwitchResult awaitMode(const ModeRequest& request, double timeout);
  //! @brief submitMode() then awaitMode() with mode_switch_timeout (camera/set_resolution).
  ModeSwitchResult requestMode(const std::string& mode);
  //! @brief A submitted request is not applied yet.
  bool modeRequestPending() const;

  //! @brief Thread-safe snapshot of the state and counters.
  CaptureStats stats() const;

private:
  bool openDevice();
  void configureControls();
  void setupExposure(std::string& note);
  void applyMode(size_t mode_index, ModeSwitchResult* result);
  void describeSwitch(const CaptureMode& m, const CaptureFormat& f, ModeSwitchResult& r) const;
  void answerWhileMissing();
  bool takeRequest(uint64_t& id, size_t& mode);
  void finishRequest(uint64_t id, const ModeSwitchResult& r);
  void readFrame();
  void checkStall();
  void processFrame(const CapturedFrame& f);
  bool accountFrame(const CapturedFrame& f);
  void applyExposure(const ExposureUpdate& up);
  void deviceError(const std::string& what);
  const CaptureMode& modeAt(size_t index) const;

  const CaptureConfig config_;
  const std::vector<std::string> problems_;
  std::vector<PixelFormat> pixel_formats_;
  CaptureSink default_sink_;
  CaptureSink* sink_;
  DeviceFactory factory_;
  Clock clock_;

  // capture thread only
  std::unique_ptr<CaptureDevice> device_;
  std::unique_ptr<ExposureController> exposure_;
  FrameAgeEstimator frame_age_;
  std::optional<ControlRange> exposure_range_;
  double exposure_value_ = 0.0;  // device units
  CaptureFormat format_;         // the running format
  double last_frame_time_ = 0.0;  // monotonic s of the last frame (or of the last format applied)
  double next_open_ = 0.0;        // monotonic s before which a missing device is not reopened
  bool open_failed_ = false;      // next_open_ applies
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable cv_;
  std::atomic<bool> running_;
  uint64_t request_id_ = 0, applied_id_ = 0;
  size_t requested_mode_ = 0;
  ModeSwitchResult last_result_;
  CaptureStats stats_;
};

}  // namespace ceiling_lamp_nav
