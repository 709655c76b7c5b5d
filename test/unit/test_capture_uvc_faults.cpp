// The whole capture stack below ROS (CaptureSession -> V4l2Camera -> V4l2Io) against the fake UVC
// driver (test/support/fake_uvc_device.h): every fault the driver can script, and the session
// survives, counts, reports and recovers. The fake's clock is simulated: the loop runs step(),
// then moves the clock on by the pause step() asks for, as the capture thread would sleep; no test
// sleeps and every run is the same.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ceiling_lamp_nav/capture/capture_session.h"
#include "ceiling_lamp_nav/capture/frame_age.h"
#include "ceiling_lamp_nav/capture/v4l2_camera.h"
#include "fake_uvc_device.h"

using namespace ceiling_lamp_nav;
using testing_support::FakeCall;
using testing_support::FakeFrameFault;
using testing_support::FakeUvcConfig;
using testing_support::FakeUvcDevice;

namespace
{
// Records what the session hands out; stamps are checked against the fake's true capture times.
struct Sink : CaptureSink
{
  std::shared_ptr<FakeUvcDevice> fake;
  std::function<void()> on_frame;  // e.g. processing time
  int frames = 0, opened_count = 0, open_failures = 0, device_errors = 0, stalls = 0, drops = 0;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;  // of the frames
  std::vector<double> stamp_errors;                  // s, (dequeue - age) - true start of exposure
  std::vector<double> naive_errors;                  // s, the same with the one-frame frameAge()
  std::string last_device_error, last_open_error;

  bool wantsFrame() override { return true; }
  void frame(const CapturedFrame& f, const CaptureFormat& format, double age) override
  {
    ++frames;
    sizes.emplace_back(format.width, format.height);
    if (auto t = fake->trueCaptureTime(f.sequence))
    {
      stamp_errors.push_back(f.dequeue_monotonic - age - *t);
      naive_errors.push_back(f.dequeue_monotonic - frameAge(f, 0.05) - *t);
    }
    if (on_frame)
      on_frame();
  }
  void opened(const std::string&, const CaptureFormat&) override { ++opened_count; }
  void openFailed(const std::string& what) override
  {
    ++open_failures;
    last_open_error = what;
  }
  void deviceError(const std::string& what) override
  {
    ++device_errors;
    last_device_error = what;
  }
  void stalled(double) override { ++stalls; }
  void frameDropped(bool, size_t, size_t) override { ++drops; }
};

CaptureConfig baseConfig()
{
  CaptureConfig c;
  c.device = FakeUvcConfig().path;
  c.reconnect_period = 1.0;
  c.frame_timeout = 2.0;
  return c;
}

// A session on a fake camera, driven in simulated time.
struct Rig
{
  explicit Rig(CaptureConfig config = baseConfig(), FakeUvcConfig fc = FakeUvcConfig())
    : fake(std::make_shared<FakeUvcDevice>(fc))
  {
    sink.fake = fake;
    auto io = fake;
    session = std::make_unique<CaptureSession>(
        config, &sink, [io](const std::string& d) { return openV4l2CameraWithIo(d, io); },
        [io] { return io->monotonicNow(); });
  }

  // Runs the capture loop for `seconds` of the fake's time.
  void run(double seconds)
  {
    const double end = fake->monotonicNow() + seconds;
    for (int guard = 0; fake->monotonicNow() < end && guard < 1000000; ++guard)
      fake->advance(std::min(session->step(), end - fake->monotonicNow()));
  }

  double maxAbsStampError(size_t skip = 0) const
  {
    double m = 0.0;
    for (size_t i = skip; i < sink.stamp_errors.size(); ++i)
      m = std::max(m, std::abs(sink.stamp_errors[i]));
    return m;
  }

  std::shared_ptr<FakeUvcDevice> fake;
  Sink sink;
  std::unique_ptr<CaptureSession> session;
};
}  // namespace

TEST(CaptureOnFakeUvc, StreamsWithThePapersControlsAndRegulatesExposure)
{
  Rig rig;
  rig.run(10.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_TRUE(s.connected) << s.last_error;
  EXPECT_EQ(s.opens, 1u);
  EXPECT_EQ(s.format.width, 176u);
  EXPECT_EQ(s.format.frame_rate, 6.0);
  EXPECT_NEAR(static_cast<double>(s.captured), 60.0, 1.0);  // 6 fps for 10 s
  EXPECT_EQ(s.published, s.captured);
  EXPECT_EQ(s.driver_drops, 0u);
  EXPECT_EQ(rig.fake->control(V4L2_CID_BRIGHTNESS), -64);
  EXPECT_EQ(rig.fake->control(V4L2_CID_CONTRAST), 95);
  EXPECT_EQ(rig.fake->control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  // 156 x 0.8 = 125 levels at first; the controller brings the background to its target (60 +- 6)
  EXPECT_TRUE(s.exposure_settled);
  EXPECT_NEAR(s.background, 60.0, 6.5);
  EXPECT_NEAR(*rig.fake->control(V4L2_CID_EXPOSURE_ABSOLUTE) * 0.8, 60.0, 6.5);
  EXPECT_EQ(s.stamp_source, FrameAgeSource::Driver);
  EXPECT_LT(rig.maxAbsStampError(), 2e-6);  // the driver's stamps, to the microsecond
}

TEST(CaptureOnFakeUvc, UnplugMidStreamThenReplugReconnects)
{
  Rig rig;
  rig.run(2.0);
  const uint64_t before = rig.session->stats().captured;
  ASSERT_GT(before, 10u);
  rig.fake->unplug();
  rig.run(3.5);
  CaptureStats s = rig.session->stats();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.device_errors, 1u);
  EXPECT_NE(s.last_error.find("No such file or directory"), std::string::npos) << s.last_error;
  EXPECT_NE(rig.sink.last_device_error.find("VIDIOC_DQBUF failed: No such device"), std::string::npos)
      << rig.sink.last_device_error;
  EXPECT_EQ(rig.sink.open_failures, 4) << "reopen attempts at 0, 1, 2, 3 s (reconnect_period 1 s)";
  EXPECT_EQ(rig.fake->mappedBuffers(), 0) << "the dead device's buffers were not unmapped";
  EXPECT_EQ(rig.fake->openDescriptors(), 0);
  rig.fake->replug();
  rig.run(2.0);
  s = rig.session->stats();
  EXPECT_TRUE(s.connected) << s.last_error;
  EXPECT_EQ(s.reconnects(), 1u);
  EXPECT_TRUE(s.last_error.empty());
  EXPECT_GT(s.captured, before + 5);
  // the new device instance got the paper's controls again
  EXPECT_EQ(rig.fake->control(V4L2_CID_BRIGHTNESS), -64);
  EXPECT_EQ(rig.fake->control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(rig.fake->mappedBuffers(), 4);
  EXPECT_EQ(rig.fake->openDescriptors(), 1);
}

TEST(CaptureOnFakeUvc, TwentyUnplugCyclesLeakNothing)
{
  Rig rig;
  for (int i = 0; i < 20; ++i)
  {
    rig.run(1.0);
    rig.fake->unplug();
    rig.run(1.5);
    rig.fake->replug();
  }
  rig.run(2.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_TRUE(s.connected) << s.last_error;
  EXPECT_EQ(s.reconnects(), 20u);
  EXPECT_EQ(s.device_errors, 20u);
  EXPECT_EQ(rig.fake->openDescriptors(), 1);
  EXPECT_EQ(rig.fake->mappedBuffers(), 4);
}

TEST(CaptureOnFakeUvc, UnplugDuringAModeSwitchOpensInTheRequestedMode)
{
  Rig rig;
  rig.run(1.0);
  rig.fake->unplug();
  const ModeRequest req = rig.session->submitMode("high");
  rig.run(0.5);
  const ModeSwitchResult r = rig.session->awaitMode(req, 0.0);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.outcome == ModeSwitchOutcome::Failed || r.outcome == ModeSwitchOutcome::NoDevice) << r.message;
  rig.fake->replug();
  rig.run(2.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.format.width, 352u);
  EXPECT_EQ(s.format.frame_rate, 3.0);
}

TEST(CaptureOnFakeUvc, ResolutionSwitchAndADriverThatPicksAnotherSize)
{
  CaptureConfig c = baseConfig();
  c.modes = {{"low", 176, 144, 6.0}, {"high", 400, 300, 3.0}};  // the camera has no 400x300
  Rig rig(c);
  rig.run(1.0);
  ModeRequest req = rig.session->submitMode("high");
  rig.run(0.01);
  ModeSwitchResult r = rig.session->awaitMode(req, 0.0);
  EXPECT_EQ(r.outcome, ModeSwitchOutcome::Applied);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.width, 352u);
  EXPECT_EQ(r.height, 288u);
  EXPECT_NE(r.message.find("the driver chose another size"), std::string::npos) << r.message;
  const int frames_low = rig.sink.frames;
  rig.run(2.0);
  EXPECT_EQ(rig.sink.sizes.back(), std::make_pair(352u, 288u));
  EXPECT_NEAR(rig.sink.frames - frames_low, 6, 1);  // 3 fps
  req = rig.session->submitMode("low");
  rig.run(1.0);
  r = rig.session->awaitMode(req, 0.0);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_EQ(rig.sink.sizes.back(), std::make_pair(176u, 144u));
  EXPECT_EQ(rig.session->stats().device_errors, 0u);
}

TEST(CaptureOnFakeUvc, FormatNegotiationFallsBackToAnotherWantedFormat)
{
  FakeUvcConfig fc;
  fc.formats = {{V4L2_PIX_FMT_MJPEG, {{640, 480}}}, {V4L2_PIX_FMT_UYVY, {{176, 144}, {352, 288}}}};
  Rig rig(baseConfig(), fc);
  rig.run(2.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_TRUE(s.connected) << s.last_error;
  EXPECT_EQ(s.format.format, PixelFormat::Uyvy);
  EXPECT_TRUE(s.exposure_settled || s.exposure_writes > 0);  // UYVY luminance is measured too
}

TEST(CaptureOnFakeUvc, CompressedOnlyCameraIsReportedAndRetried)
{
  FakeUvcConfig fc;
  fc.formats = {{V4L2_PIX_FMT_MJPEG, {{640, 480}}}};
  Rig rig(baseConfig(), fc);
  rig.run(3.5);
  const CaptureStats s = rig.session->stats();
  EXPECT_FALSE(s.connected);
  EXPECT_NE(s.last_error.find("the device offers [MJPG]"), std::string::npos) << s.last_error;
  EXPECT_EQ(rig.fake->openDescriptors(), 0);
}

TEST(CaptureOnFakeUvc, EintrStormsAreNotDeviceErrors)
{
  Rig rig;
  rig.fake->failNext(FakeCall::Ioctl, EINTR, 200);  // any ioctl, opening included
  rig.run(2.0);
  rig.fake->failNext(FakeCall::Poll, EINTR, 20);
  rig.fake->failNext(FakeCall::Ioctl, EINTR, 50, VIDIOC_DQBUF);
  rig.fake->failNext(FakeCall::Ioctl, EINTR, 50, VIDIOC_QBUF);
  rig.run(3.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_TRUE(s.connected) << s.last_error;
  EXPECT_EQ(s.device_errors, 0u);
  EXPECT_EQ(s.opens, 1u);
  EXPECT_NEAR(static_cast<double>(s.captured), 30.0, 2.0);
}

TEST(CaptureOnFakeUvc, PollTimeoutsStallsAndTheReopen)
{
  Rig rig;
  rig.run(1.0);
  rig.fake->stall(1.5);  // shorter than frame_timeout: nothing to report
  rig.run(2.0);
  CaptureStats s = rig.session->stats();
  EXPECT_EQ(s.timeouts, 0u);
  EXPECT_EQ(s.device_errors, 0u);
  rig.fake->stall(30.0);  // the sensor stops: warnings after 2 s, reopen after 6 s
  rig.run(7.0);
  s = rig.session->stats();
  EXPECT_GT(s.timeouts, 0u);
  EXPECT_GT(rig.sink.stalls, 0);
  EXPECT_EQ(s.device_errors, 1u);
  EXPECT_NE(rig.sink.last_device_error.find("no frame for"), std::string::npos) << rig.sink.last_device_error;
  const uint64_t captured = s.captured;
  rig.run(2.0);  // the reopened stream delivers again
  s = rig.session->stats();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.reconnects(), 1u);
  EXPECT_GT(s.captured, captured + 5);
}

TEST(CaptureOnFakeUvc, CorruptShortAndDroppedFramesAreCountedAndSkipped)
{
  Rig rig;
  rig.run(1.0);
  rig.fake->faultFrames(FakeFrameFault::Corrupt, 3);
  rig.fake->faultFrames(FakeFrameFault::Short, 2);
  rig.fake->faultFrames(FakeFrameFault::Dropped, 4);
  const int frames = rig.sink.frames;
  rig.run(3.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_EQ(s.error_frames, 3u);
  EXPECT_EQ(s.short_frames, 2u);
  EXPECT_EQ(s.driver_drops, 4u);
  EXPECT_EQ(rig.sink.drops, 5);
  EXPECT_NEAR(rig.sink.frames - frames, 18 - 9, 1);  // 18 frames in 3 s, 9 faulty
  EXPECT_EQ(s.device_errors, 0u);
}

TEST(CaptureOnFakeUvc, EioOnDqbufReopensTheDevice)
{
  Rig rig;
  rig.run(1.0);
  rig.fake->failNext(FakeCall::Ioctl, EIO, 1, VIDIOC_DQBUF);
  rig.run(2.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_EQ(s.device_errors, 1u);
  EXPECT_NE(rig.sink.last_device_error.find("Input/output error"), std::string::npos) << rig.sink.last_device_error;
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.reconnects(), 1u);
}

// --- driver time stamps -> ROS time ----------------------------------------------------------------

namespace
{
// The stamp errors of a stream whose driver clock is off by `offset`, with processing jitter: the
// capture thread is sometimes late (0..80 ms after a frame) to dequeue the next one.
struct OffsetRun
{
  double offset = 0.0;
  double max_error = 0.0;       // s, |stamp - true start of exposure| after the first kMinFrames
  double spread = 0.0;          // s, max - min of the errors (the jitter left in the stamps)
  double naive_max_error = 0.0;  // s, what the one-frame frameAge() makes of the same stamps
  CaptureStats stats;
};

OffsetRun runWithOffset(double offset, bool monotonic = true)
{
  FakeUvcConfig fc;
  fc.clock_offset = offset;
  fc.monotonic_stamps = monotonic;
  Rig rig(baseConfig(), fc);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> late(0.0, 0.3);  // sometimes longer than a frame (1/6 s)
  rig.sink.on_frame = [&] {
    if (rng() % 2)
      rig.fake->advance(late(rng));  // processing time: the next frame waits in its buffer
  };
  rig.run(20.0);
  OffsetRun r;
  r.offset = offset;
  r.stats = rig.session->stats();
  double lo = 1e9, hi = -1e9;
  for (size_t i = FrameAgeEstimator::kMinFrames; i < rig.sink.stamp_errors.size(); ++i)
  {
    lo = std::min(lo, rig.sink.stamp_errors[i]);
    hi = std::max(hi, rig.sink.stamp_errors[i]);
  }
  r.max_error = rig.maxAbsStampError(FrameAgeEstimator::kMinFrames);
  r.spread = hi - lo;
  for (size_t i = FrameAgeEstimator::kMinFrames; i < rig.sink.naive_errors.size(); ++i)
    r.naive_max_error = std::max(r.naive_max_error, std::abs(rig.sink.naive_errors[i]));
  return r;
}
}  // namespace

TEST(CaptureTimestamps, TrustedDriverClockGivesTheTrueCaptureTime)
{
  const OffsetRun r = runWithOffset(0.0);
  EXPECT_EQ(r.stats.stamp_source, FrameAgeSource::Driver);
  EXPECT_EQ(r.stats.offset_frames, 0u);
  EXPECT_LT(r.max_error, 2e-6);  // the stamps survive the processing jitter exactly
  std::printf("[ figures ] driver clock trusted: max stamp error %.1f us\n", r.max_error * 1e6);
}

TEST(CaptureTimestamps, DriverClockOffsetHundredsOfMsIsDetectedAndCorrected)
{
  for (double offset : {-0.4, -0.25, 0.3, 0.8, -3.0})
  {
    const OffsetRun r = runWithOffset(offset);
    EXPECT_EQ(r.stats.stamp_source, FrameAgeSource::Corrected) << "offset " << offset;
    EXPECT_NEAR(r.stats.driver_clock_offset, offset + 0.02, 1e-3) << "offset " << offset;
    // corrected: the best-case frame is anchored at timestamp_latency (0.05 s) where the camera's
    // is 0.03 s, so every stamp is 20 ms early, and the driver's spacing (no jitter) is kept
    EXPECT_LT(r.max_error, 0.0201) << "offset " << offset;
    EXPECT_LT(r.spread, 1e-5) << "offset " << offset;
    EXPECT_GT(r.stats.offset_frames, 100u);
    std::printf("[ figures ] driver clock offset %+.2f s: estimated %+.4f s, max stamp error %.1f ms "
                "(one-frame frameAge(): %.1f ms), spread %.1f us\n",
                offset, r.stats.driver_clock_offset, r.max_error * 1e3, r.naive_max_error * 1e3, r.spread * 1e6);
  }
}

TEST(CaptureTimestamps, StampsOfAnotherClockFallBackToTheConfiguredLatency)
{
  const OffsetRun r = runWithOffset(0.0, false);
  EXPECT_EQ(r.stats.stamp_source, FrameAgeSource::Fallback);
  // dequeue time - timestamp_latency: off by the dequeue delay (< 0.3 s of processing) + 0.02 s
  EXPECT_LT(r.max_error, 0.3 + 0.021);
  EXPECT_GT(r.spread, 0.02) << "the fallback cannot remove the dequeue jitter";
  std::printf("[ figures ] stamps not monotonic: fallback, max stamp error %.1f ms, spread %.1f ms\n",
              r.max_error * 1e3, r.spread * 1e3);
}

TEST(CaptureTimestamps, OffsetIsEstimatedAfreshAfterAReplug)
{
  Rig rig;
  rig.run(3.0);
  EXPECT_EQ(rig.session->stats().stamp_source, FrameAgeSource::Driver);
  rig.fake->unplug();
  rig.run(1.5);
  rig.fake->setClockOffset(-0.5);  // the new device instance has the bug
  rig.fake->replug();
  rig.sink.stamp_errors.clear();
  rig.run(5.0);
  const CaptureStats s = rig.session->stats();
  EXPECT_EQ(s.stamp_source, FrameAgeSource::Corrected);
  EXPECT_NEAR(s.driver_clock_offset, -0.48, 1e-3);
  // the first frames of the new stream use the fallback latency (no offset known yet): at most the
  // 20 ms of the anchor; none is 500 ms off
  EXPECT_LT(rig.maxAbsStampError(), 0.0201);
}

TEST(CaptureTimestamps, AJumpOfTheDriverClockMidStreamIsFollowed)
{
  Rig rig;
  rig.run(3.0);
  for (double offset : {-0.5, -0.9, 0.4, 0.0})
  {
    rig.fake->setClockOffset(offset);
    rig.sink.stamp_errors.clear();
    rig.run(5.0);
    int wrong = 0;  // frames stamped more than the 20 ms anchor error off
    for (double e : rig.sink.stamp_errors)
      wrong += std::abs(e) > 0.0201;
    EXPECT_LE(wrong, static_cast<int>(FrameAgeEstimator::kMinFrames) - 1) << "offset " << offset;
    EXPECT_GE(rig.sink.stamp_errors.size(), 28u);
    const CaptureStats s = rig.session->stats();
    EXPECT_EQ(s.stamp_source, offset == 0.0 ? FrameAgeSource::Driver : FrameAgeSource::Corrected) << offset;
    if (offset != 0.0)
    {
      EXPECT_NEAR(s.driver_clock_offset, offset + 0.02, 1e-3);
    }
    std::printf("[ figures ] driver clock jumps to %+.1f s mid-stream: %d frame(s) stamped > 20 ms off\n", offset,
                wrong);
  }
}

TEST(FrameAgeEstimatorTest, OneLateFrameIsNotAnOffset)
{
  FrameAgeEstimator est(0.05, 0.25);
  CapturedFrame f;
  f.timestamp_monotonic = true;
  for (int i = 0; i < 40; ++i)
  {
    f.timestamp = 100.0 + 0.1 * i;
    f.dequeue_monotonic = f.timestamp + (i == 20 ? 0.6 : 0.03);  // frame 20 dequeued 600 ms late
    const double age = est.age(f);
    EXPECT_NEAR(age, f.dequeue_monotonic - f.timestamp, 1e-9) << i;
    EXPECT_EQ(est.source(), FrameAgeSource::Driver) << i;
  }
  f.timestamp_monotonic = false;
  EXPECT_EQ(est.age(f), 0.05);
  EXPECT_EQ(est.source(), FrameAgeSource::Fallback);
  EXPECT_STREQ(frameAgeSourceName(FrameAgeSource::Corrected), "driver, offset corrected");
}

TEST(CaptureConfigTest, TimestampMaxLatencyIsValidated)
{
  CaptureConfig c = baseConfig();
  c.parameter_prefix = "~";
  c.timestamp_max_latency = 0.01;  // below timestamp_latency
  const auto problems = validateCaptureConfig(c);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("~timestamp_max_latency 0.010 s not in [~timestamp_latency (0.050 s), 2]"),
            std::string::npos)
      << problems[0];
}
