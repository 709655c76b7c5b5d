// CaptureSession's policy with a fake device and a fake clock: reconnects and their period, mode
// switches (driver-chosen sizes, missing device, superseded and timed-out requests), stalls, dropped
// frames, sequence gaps, the paper's controls and the exposure loop, configuration problems.
// Every test drives the session step by step; none sleeps.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "ceiling_lamp_nav/capture/capture_session.h"

using namespace ceiling_lamp_nav;

namespace
{
const char* kDevice = "/dev/video_fake";

struct FakeFrame
{
  FakeFrame(uint32_t seq = 0, bool bad = false, std::optional<size_t> used = std::nullopt)  // NOLINT: {7} reads well
    : sequence(seq), corrupt(bad), bytes(used)
  {
  }
  uint32_t sequence;
  bool corrupt;                 // the driver's error flag
  std::optional<size_t> bytes;  // bytes used; default: the whole buffer
};

// The fake camera's world, shared by the test and the devices the session makes and owns.
struct World
{
  double now = 1000.0;  // s, the session's clock
  bool present = true;
  int factory_calls = 0;
  int devices_alive = 0;
  std::string open_error = std::string(kDevice) + ": cannot open: No such file or directory";

  std::optional<std::pair<uint32_t, uint32_t>> forced_size;  // the driver's choice, whatever is asked
  double driver_fps = 0.0;                                  // 0: the driver does not say
  uint32_t row_padding = 32;                                // bytes at the end of each row
  std::vector<std::pair<uint32_t, uint32_t>> sizes_asked;
  std::vector<PixelFormat> preferred_asked;
  std::function<void()> on_set_format;

  std::map<uint32_t, ControlRange> controls;
  std::map<uint32_t, int32_t> values;
  std::vector<std::pair<uint32_t, int32_t>> writes;

  std::deque<FakeFrame> frames;  // delivered in order, one per waitFrame
  bool live = false;             // when `frames` is empty: a new frame at every wait
  uint32_t live_sequence = 0;
  double gain = 0.2;             // background luminance per exposure unit (levels)
  bool monotonic_stamps = true;
  double frame_period = 0.125;   // s the clock advances per frame delivered
  double wait_advance = 0.125;   // s the clock advances per wait without a frame
  std::string wait_error;        // not empty: waitFrame throws it
  int released = 0;

  void addControl(uint32_t id, int32_t min, int32_t max, int32_t value)
  {
    ControlRange r;
    r.id = id;
    r.minimum = min;
    r.maximum = max;
    controls[id] = r;
    values[id] = value;
  }
  std::vector<int32_t> writesOf(uint32_t id) const
  {
    std::vector<int32_t> out;
    for (const auto& w : writes)
      if (w.first == id)
        out.push_back(w.second);
    return out;
  }
};

class FakeDevice : public CaptureDevice
{
public:
  explicit FakeDevice(std::shared_ptr<World> w) : w_(std::move(w)) { ++w_->devices_alive; }
  ~FakeDevice() override { --w_->devices_alive; }

  const std::string& description() const override { return description_; }

  CaptureFormat setFormat(uint32_t width, uint32_t height, double /*frame_rate*/,
                          const std::vector<PixelFormat>& preferred) override
  {
    w_->sizes_asked.emplace_back(width, height);
    w_->preferred_asked = preferred;
    if (w_->on_set_format)
      w_->on_set_format();
    format_ = CaptureFormat();
    format_.width = w_->forced_size ? w_->forced_size->first : width;
    format_.height = w_->forced_size ? w_->forced_size->second : height;
    format_.format = preferred.at(0);
    format_.fourcc = *fourccOf(format_.format);
    format_.bytes_per_line = format_.width * static_cast<uint32_t>(bytesPerPixel(format_.format)) + w_->row_padding;
    format_.size_image = format_.bytes_per_line * format_.height;
    format_.frame_rate = w_->driver_fps;
    buffer_.assign(format_.size_image, 0);
    return format_;
  }

  void startStreaming(unsigned /*n_buffers*/) override {}

  bool waitFrame(double /*timeout*/, CapturedFrame& frame) override
  {
    if (!w_->wait_error.empty())
      throw std::runtime_error(w_->wait_error);
    FakeFrame spec;
    if (!w_->frames.empty())
    {
      spec = w_->frames.front();
      w_->frames.pop_front();
    }
    else if (w_->live)
      spec.sequence = w_->live_sequence++;
    else
    {
      w_->now += w_->wait_advance;
      return false;
    }
    fill();
    w_->now += w_->frame_period;
    frame.data = buffer_.data();
    frame.bytes = spec.bytes ? *spec.bytes : buffer_.size();
    frame.sequence = spec.sequence;
    frame.timestamp_monotonic = w_->monotonic_stamps;
    frame.timestamp = w_->now - 0.02;
    frame.dequeue_monotonic = w_->now;
    frame.error_flag = spec.corrupt;
    return true;
  }

  void releaseFrame(const CapturedFrame& /*frame*/) override { ++w_->released; }

  std::optional<ControlRange> queryControl(uint32_t id) const override
  {
    const auto it = w_->controls.find(id);
    if (it == w_->controls.end())
      return std::nullopt;
    return it->second;
  }
  int32_t getControl(uint32_t id) const override { return w_->values.at(id); }
  void setControl(uint32_t id, int32_t value) override
  {
    w_->writes.emplace_back(id, value);
    w_->values[id] = value;
  }
  std::optional<ControlRange> enableManualExposure() override
  {
    if (queryControl(V4L2_CID_EXPOSURE_AUTO))
      setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL);
    if (auto c = queryControl(V4L2_CID_EXPOSURE_ABSOLUTE))
      return c;
    return queryControl(V4L2_CID_EXPOSURE);
  }

private:
  // A uniform ceiling whose luminance is proportional to the exposure (YUYV or UYVY or GREY).
  void fill()
  {
    const auto e = w_->values.find(V4L2_CID_EXPOSURE_ABSOLUTE);
    const double exposure = e != w_->values.end() ? e->second : 100.0;
    const uint8_t y = static_cast<uint8_t>(std::clamp(std::lround(w_->gain * exposure), 0L, 255L));
    const LumaView luma = makeLumaView(format_.format, buffer_.data(), static_cast<int>(format_.width),
                                       static_cast<int>(format_.height), format_.bytes_per_line);
    std::fill(buffer_.begin(), buffer_.end(), 128);
    for (int v = 0; v < luma.height; ++v)
      for (int u = 0; u < luma.width; ++u)
        buffer_[(luma.data - buffer_.data()) + v * luma.step + static_cast<size_t>(u) * luma.pixel_stride] = y;
  }

  std::shared_ptr<World> w_;
  std::string description_ = "Fake Camera / fake";
  CaptureFormat format_;
  std::vector<uint8_t> buffer_;
};

struct RecordingSink : CaptureSink
{
  bool want = true;
  int dequeued = 0;
  std::vector<double> ages;
  std::vector<uint8_t> first_luma;
  std::vector<std::pair<CaptureFormat, size_t>> formats;
  int opens = 0;
  std::vector<std::string> open_failures, device_errors;
  std::vector<double> stalls;
  std::vector<std::tuple<bool, size_t, size_t>> drops;
  std::vector<ModeSwitchResult> switches;

  void frameDequeued() override { ++dequeued; }
  bool wantsFrame() override { return want; }
  void frame(const CapturedFrame& f, const CaptureFormat& format, double age) override
  {
    ages.push_back(age);
    first_luma.push_back(f.data[format.format == PixelFormat::Uyvy ? 1 : 0]);
  }
  void formatChanged(const CaptureFormat& format, size_t mode) override { formats.emplace_back(format, mode); }
  void opened(const std::string& /*description*/, const CaptureFormat& /*format*/) override { ++opens; }
  void openFailed(const std::string& what) override { open_failures.push_back(what); }
  void deviceError(const std::string& what) override { device_errors.push_back(what); }
  void stalled(double silent) override { stalls.push_back(silent); }
  void frameDropped(bool corrupt, size_t bytes, size_t needed) override { drops.emplace_back(corrupt, bytes, needed); }
  void modeSwitched(const ModeSwitchResult& r) override { switches.push_back(r); }
};

CaptureConfig testConfig()
{
  CaptureConfig c;
  c.device = kDevice;
  c.frame_timeout = 0.5;
  c.reconnect_period = 1.0;
  c.mode_switch_timeout = 5.0;
  return c;
}

// A session on a fake device with a fake clock.
struct Rig
{
  std::shared_ptr<World> world = std::make_shared<World>();
  RecordingSink sink;
  std::unique_ptr<CaptureSession> session;

  explicit Rig(const CaptureConfig& config = testConfig())
  {
    std::shared_ptr<World> w = world;
    auto factory = [w](const std::string& path) -> std::unique_ptr<CaptureDevice> {
      ++w->factory_calls;
      if (path != kDevice)
        throw std::runtime_error("opened " + path + " instead of " + kDevice);
      if (!w->present)
        throw std::runtime_error(w->open_error);
      return std::make_unique<FakeDevice>(w);
    };
    session = std::make_unique<CaptureSession>(config, &sink, factory, [w] { return w->now; });
  }
  CaptureStats stats() const { return session->stats(); }
  void steps(int n)
  {
    for (int i = 0; i < n; ++i)
      session->step();
  }
};

// Waits (bounded, real time) until another thread's request is submitted.
bool waitPending(const CaptureSession& s)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!s.modeRequestPending())
  {
    if (std::chrono::steady_clock::now() > end)
      return false;
    std::this_thread::yield();
  }
  return true;
}
}  // namespace

TEST(CaptureSession, MissingDeviceIsRetriedEveryReconnectPeriodAndReconnects)
{
  Rig rig;
  World& w = *rig.world;
  w.present = false;
  EXPECT_DOUBLE_EQ(rig.session->step(), 1.0);
  EXPECT_EQ(w.factory_calls, 1);
  CaptureStats s = rig.stats();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.last_error, w.open_error);
  ASSERT_EQ(rig.sink.open_failures.size(), 1u);
  EXPECT_EQ(s.device_errors, 0u);  // a device that never opened is not a device error

  // Within the period: not retried, the remaining time is returned.
  EXPECT_DOUBLE_EQ(rig.session->step(), 1.0);
  w.now += 0.75;
  EXPECT_DOUBLE_EQ(rig.session->step(), 0.25);
  EXPECT_EQ(w.factory_calls, 1);
  w.now += 0.25;
  EXPECT_DOUBLE_EQ(rig.session->step(), 1.0);
  EXPECT_EQ(w.factory_calls, 2);

  w.present = true;
  w.now += 1.0;
  EXPECT_DOUBLE_EQ(rig.session->step(), 0.0);
  EXPECT_EQ(w.factory_calls, 3);
  s = rig.stats();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.last_error.empty());
  EXPECT_EQ(s.description, "Fake Camera / fake");
  EXPECT_EQ(s.opens, 1u);
  EXPECT_EQ(s.reconnects(), 0u);
  EXPECT_EQ(rig.sink.opens, 1);
  EXPECT_EQ(s.format.width, 176u);
  EXPECT_EQ(s.format.height, 144u);

  // Unplugged while streaming: closed, and reopened at once (no period after a device error).
  w.wait_error = std::string(kDevice) + ": VIDIOC_DQBUF failed: No such device";
  rig.session->step();
  s = rig.stats();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.device_errors, 1u);
  EXPECT_EQ(s.last_error, w.wait_error);
  EXPECT_EQ(w.devices_alive, 0);
  w.wait_error.clear();
  EXPECT_DOUBLE_EQ(rig.session->step(), 0.0);
  EXPECT_EQ(w.factory_calls, 4);
  s = rig.stats();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.opens, 2u);
  EXPECT_EQ(s.reconnects(), 1u);
  EXPECT_EQ(w.devices_alive, 1);
}

TEST(CaptureSession, ModeSwitchToASizeTheDriverDoesNotOfferIsReported)
{
  Rig rig;
  World& w = *rig.world;
  rig.session->step();
  ASSERT_TRUE(rig.stats().connected);
  w.forced_size = std::make_pair(320u, 240u);
  const ModeRequest req = rig.session->submitMode("high");
  EXPECT_NE(req.id, 0u);
  EXPECT_TRUE(rig.session->modeRequestPending());
  rig.session->step();
  const ModeSwitchResult r = rig.session->awaitMode(req, 0.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::Applied);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.width, 320u);
  EXPECT_EQ(r.height, 240u);
  EXPECT_DOUBLE_EQ(r.frame_rate, 3.0);  // the driver does not say: the configured rate
  EXPECT_EQ(r.message, "mode 'high': 320x240 YUYV at 3.0 fps (asked 352x288, the driver chose another size; "
                       "camera_info is scaled to it)");
  EXPECT_EQ(w.sizes_asked.back(), std::make_pair(352u, 288u));
  ASSERT_EQ(rig.sink.formats.size(), 2u);
  EXPECT_EQ(rig.sink.formats.back().first.width, 320u);
  EXPECT_EQ(rig.sink.formats.back().second, 1u);
  ASSERT_EQ(rig.sink.switches.size(), 1u);
  EXPECT_EQ(rig.sink.switches[0].message, r.message);
  EXPECT_EQ(rig.stats().mode, 1u);

  w.forced_size.reset();
  w.driver_fps = 5.0;
  const ModeSwitchResult low = rig.session->awaitMode(rig.session->submitMode("low"), 0.0);
  EXPECT_EQ(low.outcome, ModeSwitchOutcome::TimedOut);  // nothing stepped yet
  rig.session->step();
  const ModeSwitchResult r2 = rig.sink.switches.back();
  EXPECT_TRUE(r2.success);
  EXPECT_EQ(r2.message, "mode 'low': 176x144 YUYV at 5.0 fps");
  EXPECT_EQ(rig.stats().mode, 0u);
}

TEST(CaptureSession, ModeSwitchWhileTheDeviceIsMissingIsUsedOnceItOpens)
{
  Rig rig;
  World& w = *rig.world;
  w.present = false;
  rig.session->step();
  const ModeRequest req = rig.session->submitMode("high");
  // A request is answered at once, without waiting for the reconnect period.
  EXPECT_DOUBLE_EQ(rig.session->step(), 1.0);
  EXPECT_EQ(w.factory_calls, 2);
  const ModeSwitchResult r = rig.session->awaitMode(req, 0.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::NoDevice);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.message, "no camera (" + w.open_error + "); mode 'high' will be used once " + kDevice + " opens");
  EXPECT_EQ(r.width, 352u);
  EXPECT_EQ(r.height, 288u);
  EXPECT_DOUBLE_EQ(r.frame_rate, 3.0);
  EXPECT_EQ(rig.stats().mode, 1u);
  EXPECT_FALSE(rig.session->modeRequestPending());

  w.present = true;
  w.now += 1.0;
  rig.session->step();
  ASSERT_TRUE(rig.stats().connected);
  ASSERT_EQ(w.sizes_asked.size(), 1u);
  EXPECT_EQ(w.sizes_asked[0], std::make_pair(352u, 288u));
  EXPECT_TRUE(rig.sink.switches.empty());  // an open is not a switch
}

TEST(CaptureSession, StallLongerThanThreeFrameTimeoutsReopensTheDevice)
{
  Rig rig;  // frame_timeout 0.5 s; each empty wait advances the clock 0.125 s
  World& w = *rig.world;
  rig.session->step();  // opens, then waits 0.125 s for nothing
  rig.steps(3);         // 0.5 s silent: not beyond frame_timeout
  EXPECT_EQ(rig.stats().timeouts, 0u);
  rig.steps(8);  // 1.5 s silent: 8 timed-out waits, not beyond 3 x frame_timeout
  CaptureStats s = rig.stats();
  EXPECT_EQ(s.timeouts, 8u);
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(w.factory_calls, 1);
  ASSERT_EQ(rig.sink.stalls.size(), 8u);
  EXPECT_DOUBLE_EQ(rig.sink.stalls.front(), 0.625);

  rig.session->step();  // 1.625 s
  s = rig.stats();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.device_errors, 1u);
  EXPECT_EQ(s.last_error, std::string(kDevice) + ": no frame for 1.6 s (the driver stalled; reopening the device)");
  EXPECT_EQ(w.devices_alive, 0);
  rig.session->step();
  EXPECT_EQ(w.factory_calls, 2);
  EXPECT_EQ(rig.stats().reconnects(), 1u);

  // A frame restarts the count.
  rig.steps(3);
  w.frames.push_back({7});
  rig.session->step();
  rig.steps(4);
  EXPECT_EQ(rig.stats().timeouts, 9u);
}

TEST(CaptureSession, CorruptAndShortFramesAreDroppedAndCounted)
{
  Rig rig;
  World& w = *rig.world;
  rig.session->step();
  const CaptureFormat f = rig.stats().format;
  const size_t needed = static_cast<size_t>(f.bytes_per_line) * (f.height - 1) + f.width * 2;
  ASSERT_LT(needed, f.size_image);  // rows are padded: the last row's padding is not needed
  w.frames = {{1}, {2, true}, {3, false, needed - 1}, {4}, {5, false, needed}};
  rig.steps(5);
  const CaptureStats s = rig.stats();
  EXPECT_EQ(s.captured, 5u);
  EXPECT_EQ(s.error_frames, 1u);
  EXPECT_EQ(s.short_frames, 1u);
  EXPECT_EQ(s.published, 3u);
  EXPECT_EQ(s.driver_drops, 0u);
  EXPECT_EQ(rig.sink.ages.size(), 3u);
  EXPECT_EQ(rig.sink.dequeued, 5);
  EXPECT_EQ(w.released, 5);  // dropped frames go back to the driver too
  ASSERT_EQ(rig.sink.drops.size(), 2u);
  EXPECT_EQ(rig.sink.drops[0], std::make_tuple(true, static_cast<size_t>(f.size_image), needed));
  EXPECT_EQ(rig.sink.drops[1], std::make_tuple(false, needed - 1, needed));
  EXPECT_TRUE(s.connected);
}

TEST(CaptureSession, FramesCarryTheirAgeAndGoOutOnlyWhenWanted)
{
  CaptureConfig c = testConfig();
  c.timestamp_latency = 0.05;
  Rig rig(c);
  World& w = *rig.world;
  rig.session->step();
  w.frames = {{1}, {2}};
  rig.steps(1);
  w.monotonic_stamps = false;
  rig.steps(1);
  ASSERT_EQ(rig.sink.ages.size(), 2u);
  EXPECT_NEAR(rig.sink.ages[0], 0.02, 1e-9);  // the driver's monotonic stamp
  EXPECT_DOUBLE_EQ(rig.sink.ages[1], 0.05);   // no usable stamp: timestamp_latency
  EXPECT_EQ(rig.sink.first_luma[0], 20);      // gain 0.2 x exposure 100

  rig.sink.want = false;
  w.frames = {{3}, {4}};
  rig.steps(2);
  const CaptureStats s = rig.stats();
  EXPECT_EQ(s.captured, 4u);
  EXPECT_EQ(s.published, 2u);
  EXPECT_EQ(rig.sink.ages.size(), 2u);
}

TEST(CaptureSession, DriverSequenceGapsAreCountedAndForgottenOnReopen)
{
  Rig rig;
  World& w = *rig.world;
  rig.session->step();
  w.frames = {{10}, {11}, {14}, {20}};
  rig.steps(4);
  EXPECT_EQ(rig.stats().driver_drops, 7u);
  w.wait_error = "unplugged";
  rig.session->step();
  w.wait_error.clear();
  w.frames = {{100}, {101}, {103}};
  rig.steps(4);  // reopens, then three frames
  EXPECT_EQ(rig.stats().opens, 2u);
  EXPECT_EQ(rig.stats().driver_drops, 8u);  // 100 after 20 is a new device, not a gap
}

TEST(CaptureSession, ExposureIsRegulatedToTheTargetBackgroundAndSettles)
{
  CaptureConfig c = testConfig();
  c.exposure.target_background = 60.0;
  Rig rig(c);
  World& w = *rig.world;
  w.addControl(V4L2_CID_EXPOSURE_AUTO, 0, 3, V4L2_EXPOSURE_APERTURE_PRIORITY);
  w.addControl(V4L2_CID_EXPOSURE_ABSOLUTE, 1, 1000, 100);  // background 20 levels at 100
  w.live = true;
  rig.sink.want = false;  // regulated even when nobody subscribes
  rig.steps(80);
  const CaptureStats s = rig.stats();
  EXPECT_EQ(w.values[V4L2_CID_EXPOSURE_AUTO], V4L2_EXPOSURE_MANUAL);
  const std::vector<int32_t> writes = w.writesOf(V4L2_CID_EXPOSURE_ABSOLUTE);
  ASSERT_GE(writes.size(), 2u);
  EXPECT_EQ(s.exposure_writes, writes.size());
  EXPECT_EQ(writes.front(), 150);  // limited to x1.5 per update
  for (int32_t e : writes)
    EXPECT_TRUE(e >= 1 && e <= 1000) << e;
  EXPECT_TRUE(s.exposure_settled);
  EXPECT_NEAR(s.background, 60.0, c.exposure.deadband);
  EXPECT_DOUBLE_EQ(s.exposure, w.values[V4L2_CID_EXPOSURE_ABSOLUTE]);
  EXPECT_EQ(s.published, 0u);
  EXPECT_EQ(s.captured, 80u);  // the first step opens and reads a frame

  // Settled: more frames of the same scene write nothing.
  const size_t before = writes.size();
  rig.steps(20);
  EXPECT_EQ(w.writesOf(V4L2_CID_EXPOSURE_ABSOLUTE).size(), before);
}

TEST(CaptureSession, BrightnessToMinContrastToMaxAndInitialExposureWhenPresent)
{
  CaptureConfig c = testConfig();
  c.initial_exposure = 5000;  // clamped to the range
  Rig rig(c);
  World& w = *rig.world;
  w.addControl(V4L2_CID_BRIGHTNESS, -64, 64, 0);
  w.addControl(V4L2_CID_CONTRAST, 0, 95, 32);
  w.addControl(V4L2_CID_EXPOSURE, 3, 2047, 300);  // no EXPOSURE_ABSOLUTE: the plain control
  rig.session->step();
  const CaptureStats s = rig.stats();
  EXPECT_EQ(w.values[V4L2_CID_BRIGHTNESS], -64);
  EXPECT_EQ(w.values[V4L2_CID_CONTRAST], 95);
  EXPECT_EQ(w.values[V4L2_CID_EXPOSURE], 2047);
  EXPECT_TRUE(s.brightness_set);
  EXPECT_TRUE(s.contrast_set);
  EXPECT_EQ(s.brightness, -64);
  EXPECT_EQ(s.contrast, 95);
  EXPECT_DOUBLE_EQ(s.exposure, 2047.0);
  EXPECT_EQ(s.control_note, "");
}

TEST(CaptureSession, MissingControlsAreNotedAndNothingIsWritten)
{
  Rig rig;
  rig.world->live = true;
  rig.steps(5);
  const CaptureStats s = rig.stats();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.control_note,
            "no brightness control; no contrast control; no manual exposure control (exposure not regulated); ");
  EXPECT_FALSE(s.brightness_set);
  EXPECT_FALSE(s.contrast_set);
  EXPECT_DOUBLE_EQ(s.exposure, -1.0);
  EXPECT_EQ(s.exposure_writes, 0u);
  EXPECT_TRUE(rig.world->writes.empty());

  // Switched off: present controls are left alone and not noted.
  CaptureConfig c = testConfig();
  c.brightness_to_min = false;
  c.contrast_to_max = false;
  c.exposure_control = false;
  Rig off(c);
  off.world->addControl(V4L2_CID_BRIGHTNESS, -64, 64, 0);
  off.world->addControl(V4L2_CID_EXPOSURE_ABSOLUTE, 1, 1000, 100);
  off.world->live = true;
  off.steps(5);
  EXPECT_EQ(off.stats().control_note, "");
  EXPECT_TRUE(off.world->writes.empty());
  EXPECT_FALSE(off.stats().brightness_set);
}

TEST(CaptureSession, LaterRequestSupersedesOneNotYetApplied)
{
  Rig rig;
  World& w = *rig.world;
  rig.session->step();
  const ModeRequest first = rig.session->submitMode("high");
  const ModeRequest second = rig.session->submitMode("low");
  rig.session->step();
  const ModeSwitchResult r1 = rig.session->awaitMode(first, 0.0);
  EXPECT_EQ(r1.outcome, ModeSwitchOutcome::Superseded);
  EXPECT_FALSE(r1.success);
  EXPECT_EQ(r1.message, "superseded by a later camera/set_resolution request");
  EXPECT_EQ(r1.width, 176u);  // what ran when it was made
  const ModeSwitchResult r2 = rig.session->awaitMode(second, 0.0);
  EXPECT_EQ(r2.outcome, ModeSwitchOutcome::Applied);
  EXPECT_TRUE(r2.success);
  ASSERT_EQ(w.sizes_asked.size(), 2u);  // the open, then low: high was never applied
  EXPECT_EQ(w.sizes_asked[1], std::make_pair(176u, 144u));
}

TEST(CaptureSession, RequestMadeDuringASwitchIsAppliedNext)
{
  Rig rig;
  World& w = *rig.world;
  rig.session->step();
  ModeRequest during;
  bool submitted = false;
  w.on_set_format = [&] {
    if (!submitted)
      during = rig.session->submitMode("low");
    submitted = true;
  };
  const ModeRequest high = rig.session->submitMode("high");
  rig.session->step();
  const ModeSwitchResult r = rig.session->awaitMode(high, 0.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::Applied);
  EXPECT_EQ(r.width, 352u);
  EXPECT_TRUE(rig.session->modeRequestPending());
  rig.session->step();
  EXPECT_EQ(rig.session->awaitMode(during, 0.0).width, 176u);
  EXPECT_EQ(rig.stats().mode, 0u);
}

TEST(CaptureSession, RequestFromAnotherThreadBlocksUntilApplied)
{
  Rig rig;
  rig.session->step();
  ModeSwitchResult r;
  std::thread caller([&] { r = rig.session->requestMode("high"); });
  ASSERT_TRUE(waitPending(*rig.session));
  rig.session->step();
  caller.join();
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::Applied);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "mode 'high': 352x288 YUYV at 3.0 fps");
}

TEST(CaptureSession, UnansweredRequestTimesOutAndStopEndsTheWait)
{
  Rig rig;
  const ModeRequest req = rig.session->submitMode("high");
  const ModeSwitchResult r = rig.session->awaitMode(req, 0.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::TimedOut);
  EXPECT_EQ(r.message, "mode 'high' requested but the camera did not restart within 0.0 s (it is applied when it does)");
  EXPECT_EQ(r.width, 176u);  // not connected: the configured size of the active mode
  rig.session->step();         // applies it: a later wait gets the result
  EXPECT_EQ(rig.session->awaitMode(req, 0.0).outcome, ModeSwitchOutcome::Applied);

  Rig idle;
  ModeSwitchResult blocked;
  std::thread caller([&] { blocked = idle.session->requestMode("low"); });
  ASSERT_TRUE(waitPending(*idle.session));
  idle.session->stop();
  caller.join();
  EXPECT_EQ(blocked.outcome, ModeSwitchOutcome::TimedOut);
  EXPECT_FALSE(idle.session->running());
  EXPECT_DOUBLE_EQ(idle.session->step(), 0.0);
  EXPECT_EQ(idle.world->factory_calls, 0);
  const ModeSwitchResult after = idle.session->requestMode("low");
  EXPECT_EQ(after.outcome, ModeSwitchOutcome::NotRunning);
}

TEST(CaptureSession, UnknownModeIsAnsweredAtOnce)
{
  Rig rig;
  const ModeRequest req = rig.session->submitMode("medium");
  EXPECT_EQ(req.id, 0u);
  const ModeSwitchResult r = rig.session->awaitMode(req, 10.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::UnknownMode);
  EXPECT_EQ(r.message, "unknown mode 'medium' (valid: low, high); staying in 'low'");
  EXPECT_EQ(r.width, 176u);
  EXPECT_FALSE(rig.session->modeRequestPending());
}

TEST(CaptureSession, PixelFormatsAreAskedInTheConfiguredOrder)
{
  CaptureConfig c = testConfig();
  c.pixel_formats = {"GRAY", "yuy2", "UYVY"};
  Rig rig(c);
  rig.session->step();
  EXPECT_EQ(rig.world->preferred_asked,
            (std::vector<PixelFormat>{PixelFormat::Mono8, PixelFormat::Yuyv, PixelFormat::Uyvy}));
  EXPECT_EQ(parseCaptureFormatName("YUV422"), PixelFormat::Uyvy);
  EXPECT_FALSE(parseCaptureFormatName("mjpg").has_value());
}

TEST(CaptureSession, InvalidConfigListsEveryProblemAndNeverRuns)
{
  EXPECT_TRUE(validateCaptureConfig(testConfig()).empty());
  CaptureConfig c = testConfig();
  c.parameter_prefix = "~";
  c.pixel_formats = {"mjpg", "yuyv"};
  c.buffers = 1;
  c.timestamp_latency = 1.5;
  c.frame_timeout = 0.0;
  c.reconnect_period = -1.0;
  c.modes[0].width = 175;
  c.modes[1].frame_rate = 2000.0;
  c.initial_mode = "medium";
  c.exposure.kp = -1.0;
  const std::vector<std::string> p = validateCaptureConfig(c);
  ASSERT_EQ(p.size(), 9u);
  EXPECT_EQ(p[0], "~pixel_formats: unknown format 'mjpg' (valid: yuyv, uyvy, grey)");
  EXPECT_EQ(p[1], "~buffers 1 not in [2, 32]");
  EXPECT_EQ(p[2], "~timestamp_latency 1.500 s not in [0, 1)");
  EXPECT_EQ(p[3], "~frame_timeout 0.00 s must be > 0");
  EXPECT_EQ(p[4], "~reconnect_period -1.00 s must be > 0");
  EXPECT_EQ(p[5], "~low_width/~low_height 175x144: must be positive, width even (YUV 4:2:2)");
  EXPECT_EQ(p[6], "~high_frame_rate 2000.00 not in [0, 1000] (0 = driver default)");
  EXPECT_EQ(p[7], "~initial_mode 'medium' unknown (valid: low, high)");
  EXPECT_EQ(p[8], "~exposure_*: " + validateExposureConfig(c.exposure));
  EXPECT_NE(p[8].find("kp"), std::string::npos) << p[8];

  Rig rig(c);
  EXPECT_EQ(rig.session->problems(), p);
  EXPECT_FALSE(rig.session->running());
  EXPECT_DOUBLE_EQ(rig.session->step(), 0.0);
  EXPECT_EQ(rig.world->factory_calls, 0);
  const ModeSwitchResult r = rig.session->requestMode("high");
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::NotRunning);
  EXPECT_EQ(r.message.rfind("capture is not running (invalid parameters: ~pixel_formats: unknown format 'mjpg'", 0),
            0u)
      << r.message;
  EXPECT_NE(r.message.find("; ~buffers 1 not in [2, 32]; "), std::string::npos) << r.message;
  EXPECT_EQ(rig.session->requestMode("medium").outcome, ModeSwitchOutcome::UnknownMode);

  CaptureConfig e = testConfig();
  e.pixel_formats.clear();
  e.modes.clear();
  const std::vector<std::string> q = validateCaptureConfig(e);
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0], "pixel_formats is empty (valid: yuyv, uyvy, grey)");
  EXPECT_EQ(q[1], "modes: none configured");
  EXPECT_EQ(q[2], "initial_mode 'low' unknown (valid: )");
  Rig empty(e);
  EXPECT_EQ(empty.session->requestMode("low").outcome, ModeSwitchOutcome::UnknownMode);
}
