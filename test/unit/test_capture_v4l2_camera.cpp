// V4l2Camera: error paths on the real system calls (this machine has no webcam and no v4l2loopback,
// so only the failures a missing or wrong device produces), the frame-time helpers, and the whole
// ioctl sequence, format negotiation and faults against the fake UVC driver
// (test/support/fake_uvc_device.h) behind V4l2Io.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ceiling_lamp_nav/capture/v4l2_camera.h"
#include "fake_uvc_device.h"

using namespace ceiling_lamp_nav;
using testing_support::FakeCall;
using testing_support::FakeFrameFault;
using testing_support::FakeUvcConfig;
using testing_support::FakeUvcDevice;

namespace
{
std::string openError(const std::string& path)
{
  try
  {
    V4l2Camera cam(path);
  }
  catch (const std::runtime_error& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(V4l2Camera, NonexistentDeviceNamesThePathAndWhatToDo)
{
  const std::string err = openError("/dev/video_does_not_exist_93");
  ASSERT_FALSE(err.empty()) << "opening a nonexistent device did not throw";
  EXPECT_NE(err.find("/dev/video_does_not_exist_93"), std::string::npos) << err;
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
  EXPECT_NE(err.find("ls /dev/video*"), std::string::npos) << err;
}

TEST(V4l2Camera, CharacterDeviceThatIsNotVideoIsRefusedAtQueryCap)
{
  const std::string err = openError("/dev/null");
  ASSERT_FALSE(err.empty()) << "/dev/null was accepted as a camera";
  EXPECT_NE(err.find("/dev/null"), std::string::npos) << err;
  EXPECT_NE(err.find("VIDIOC_QUERYCAP"), std::string::npos) << err;
  EXPECT_NE(err.find("not a V4L2 video device"), std::string::npos) << err;
}

TEST(V4l2Camera, RegularFileIsRefused)
{
  const std::string path = testing::TempDir() + "cln_not_a_camera.txt";
  std::ofstream(path) << "hello";
  const std::string err = openError(path);
  std::remove(path.c_str());
  ASSERT_FALSE(err.empty());
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("not a video device"), std::string::npos) << err;
}

TEST(V4l2Camera, FourccsOfTheCaptureFormats)
{
  EXPECT_EQ(fourccOf(PixelFormat::Yuyv), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(fourccOf(PixelFormat::Uyvy), V4L2_PIX_FMT_UYVY);
  EXPECT_EQ(fourccOf(PixelFormat::Mono8), V4L2_PIX_FMT_GREY);
  EXPECT_FALSE(fourccOf(PixelFormat::Rgb8).has_value());
  EXPECT_EQ(fourccToString(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(fourccToString(V4L2_PIX_FMT_MJPEG), "MJPG");
}

TEST(FrameAge, UsesMonotonicDriverStampWhenPlausible)
{
  CapturedFrame f;
  f.timestamp_monotonic = true;
  f.timestamp = 100.0;
  f.dequeue_monotonic = 100.04;
  EXPECT_NEAR(frameAge(f, 0.25), 0.04, 1e-9);
  f.dequeue_monotonic = 99.0;  // stamp in the future: broken driver clock
  EXPECT_EQ(frameAge(f, 0.25), 0.25);
  f.dequeue_monotonic = 150.0;  // far too old: a different clock base
  EXPECT_EQ(frameAge(f, 0.25), 0.25);
  f.dequeue_monotonic = 100.04;
  f.timestamp_monotonic = false;  // CLOCK_REALTIME or unknown: configured latency
  EXPECT_EQ(frameAge(f, 0.25), 0.25);
  EXPECT_GT(monotonicNow(), 0.0);
}

// --- against the fake UVC driver ------------------------------------------------------------------

namespace
{
const std::vector<PixelFormat> kYuv{PixelFormat::Yuyv, PixelFormat::Uyvy, PixelFormat::Mono8};

std::shared_ptr<FakeUvcDevice> makeFake(FakeUvcConfig c = FakeUvcConfig())
{
  return std::make_shared<FakeUvcDevice>(std::move(c));
}

std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const std::runtime_error& e)
  {
    return e.what();
  }
  return "";
}

// Index of the first `name` in `log` at or after `from`; log.size() when absent.
size_t find(const std::vector<std::string>& log, const std::string& name, size_t from = 0)
{
  return static_cast<size_t>(std::find(log.begin() + static_cast<std::ptrdiff_t>(std::min(from, log.size())),
                                       log.end(), name) -
                             log.begin());
}
}  // namespace

TEST(V4l2CameraOnFakeUvc, PlaysTheDriverSequenceAndReleasesEverything)
{
  auto fake = makeFake();
  {
    V4l2Camera cam(FakeUvcConfig().path, fake);
    EXPECT_EQ(cam.description(), "Fake UVC Camera (cln:0001) / uvcvideo");
    const CaptureFormat f = cam.setFormat(176, 144, 6.0, kYuv);
    EXPECT_EQ(f.width, 176u);
    EXPECT_EQ(f.height, 144u);
    EXPECT_EQ(f.format, PixelFormat::Yuyv);
    EXPECT_DOUBLE_EQ(f.frame_rate, 6.0);
    cam.startStreaming(4);
    EXPECT_EQ(fake->allocatedBuffers(), 4);
    EXPECT_EQ(fake->mappedBuffers(), 4);
    EXPECT_TRUE(fake->streaming());
    const std::vector<std::string> log = fake->ioctlLog();
    // QUERYCAP < ENUM_FMT < S_FMT < G_PARM < S_PARM < REQBUFS < QUERYBUF < QBUF < STREAMON
    size_t at = 0;
    for (const char* step : {"VIDIOC_QUERYCAP", "VIDIOC_ENUM_FMT", "VIDIOC_S_FMT", "VIDIOC_G_PARM", "VIDIOC_S_PARM",
                             "VIDIOC_REQBUFS", "VIDIOC_QUERYBUF", "VIDIOC_QBUF", "VIDIOC_STREAMON"})
    {
      const size_t next = find(log, step, at);
      ASSERT_LT(next, log.size()) << step << " missing or out of order";
      at = next;
    }
    EXPECT_EQ(std::count(log.begin(), log.end(), "VIDIOC_QUERYBUF"), 4);

    uint32_t last_seq = 0;
    for (int i = 0; i < 10; ++i)
    {
      CapturedFrame fr;
      ASSERT_TRUE(cam.waitFrame(1.0, fr)) << "frame " << i;
      EXPECT_EQ(fr.bytes, 176u * 144u * 2u);
      EXPECT_TRUE(fr.timestamp_monotonic);
      EXPECT_FALSE(fr.error_flag);
      if (i > 0)
      {
        EXPECT_EQ(fr.sequence, last_seq + 1);
      }
      last_seq = fr.sequence;
      EXPECT_NEAR(fr.dequeue_monotonic - fr.timestamp, 0.03, 2e-6);  // the fake's latency
      EXPECT_NEAR(fr.dequeue_monotonic - fr.timestamp, frameAge(fr, 0.05), 1e-9);
      EXPECT_EQ(fr.data[0], 128);  // auto exposure: mid grey
      cam.releaseFrame(fr);
    }
  }
  EXPECT_EQ(fake->mappedBuffers(), 0) << "the camera leaked mappings";
  EXPECT_EQ(fake->allocatedBuffers(), 0) << "REQBUFS(0) not called";
  EXPECT_EQ(fake->openDescriptors(), 0) << "the camera leaked its descriptor";
}

TEST(V4l2CameraOnFakeUvc, DriverAdjustsSizeFrameRateAndStride)
{
  FakeUvcConfig c;
  c.row_padding = 64;
  auto fake = makeFake(c);
  V4l2Camera cam(c.path, fake);
  const auto sizes = cam.offeredSizes(V4L2_PIX_FMT_YUYV);
  ASSERT_EQ(sizes.size(), 5u);
  EXPECT_EQ(sizes[1], std::make_pair(176u, 144u));
  const CaptureFormat f = cam.setFormat(200, 150, 7.0, kYuv);  // not a size or rate it has
  EXPECT_EQ(f.width, 176u);
  EXPECT_EQ(f.height, 144u);
  EXPECT_EQ(f.bytes_per_line, 176u * 2u + 64u);
  EXPECT_EQ(f.size_image, (176u * 2u + 64u) * 144u);
  EXPECT_DOUBLE_EQ(f.frame_rate, 6.0);
  EXPECT_EQ(fake->frameRate(), 6.0);
}

TEST(V4l2CameraOnFakeUvc, FormatNegotiation)
{
  FakeUvcConfig c;
  c.formats = {{V4L2_PIX_FMT_MJPEG, {{640, 480}}}, {V4L2_PIX_FMT_UYVY, {{176, 144}, {352, 288}}}};
  auto fake = makeFake(c);
  V4l2Camera cam(c.path, fake);
  // YUYV is not offered: the next wanted one is used
  EXPECT_EQ(cam.setFormat(176, 144, 0.0, kYuv).format, PixelFormat::Uyvy);
  // a driver that answers another wanted format than the one asked: that format is used
  auto fake2 = makeFake();
  V4l2Camera cam2(c.path, fake2);
  fake2->forceFourcc(V4L2_PIX_FMT_GREY);
  // GREY is not among the fake's formats: it answers its default (YUYV) instead, which is wanted
  EXPECT_EQ(cam2.setFormat(176, 144, 0.0, {PixelFormat::Mono8, PixelFormat::Yuyv}).format, PixelFormat::Yuyv);
  // a driver that answers a format nobody wants, whatever is asked: a clear error
  fake2->forceFourcc(V4L2_PIX_FMT_MJPEG);
  const std::string err = errorOf([&] { cam2.setFormat(176, 144, 0.0, kYuv); });
  EXPECT_NE(err.find("asked YUYV, the driver chose MJPG"), std::string::npos) << err;
  EXPECT_NE(err.find("none of the wanted pixel formats"), std::string::npos) << err;
  fake2->forceFourcc(std::nullopt);
  EXPECT_EQ(cam2.setFormat(176, 144, 0.0, kYuv).format, PixelFormat::Yuyv);  // and it recovers
}

TEST(V4l2CameraOnFakeUvc, ResolutionSwitchWhileStreaming)
{
  auto fake = makeFake();
  V4l2Camera cam(FakeUvcConfig().path, fake);
  cam.setFormat(176, 144, 6.0, kYuv);
  cam.startStreaming(4);
  CapturedFrame fr;
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  cam.releaseFrame(fr);
  // S_FMT with buffers allocated is EBUSY in uvcvideo: setFormat must stop and free them first
  const CaptureFormat f = cam.setFormat(352, 288, 3.0, kYuv);
  EXPECT_EQ(f.width, 352u);
  EXPECT_FALSE(cam.streaming());
  EXPECT_EQ(fake->mappedBuffers(), 0);
  cam.startStreaming(4);
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_EQ(fr.bytes, 352u * 288u * 2u);
  EXPECT_EQ(fr.sequence, 0u);  // a new stream
  cam.releaseFrame(fr);
}

TEST(V4l2CameraOnFakeUvc, EintrOnEveryIoctlAndOnPollIsSurvived)
{
  auto fake = makeFake();
  for (unsigned long r : {VIDIOC_QUERYCAP, VIDIOC_ENUM_FMT, VIDIOC_S_FMT, VIDIOC_G_PARM, VIDIOC_S_PARM, VIDIOC_REQBUFS,
                          VIDIOC_QUERYBUF, VIDIOC_QBUF, VIDIOC_STREAMON, VIDIOC_DQBUF, VIDIOC_QUERYCTRL, VIDIOC_S_CTRL,
                          VIDIOC_G_CTRL})
    fake->failNext(FakeCall::Ioctl, EINTR, 2, r);
  V4l2Camera cam(FakeUvcConfig().path, fake);
  const CaptureFormat f = cam.setFormat(176, 144, 6.0, kYuv);
  EXPECT_DOUBLE_EQ(f.frame_rate, 6.0) << "an interrupted G_PARM skipped the frame rate";
  cam.startStreaming(4);
  ASSERT_TRUE(cam.enableManualExposure().has_value());
  EXPECT_EQ(fake->control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  cam.setControl(V4L2_CID_BRIGHTNESS, -64);
  EXPECT_EQ(cam.getControl(V4L2_CID_BRIGHTNESS), -64);
  CapturedFrame fr;
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  cam.releaseFrame(fr);
  // an interrupted poll is a wait without a frame, not an error
  fake->failNext(FakeCall::Poll, EINTR, 1);
  EXPECT_FALSE(cam.waitFrame(1.0, fr));
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  cam.releaseFrame(fr);
}

TEST(V4l2CameraOnFakeUvc, PollTimeoutIsNotAnError)
{
  auto fake = makeFake();
  V4l2Camera cam(FakeUvcConfig().path, fake);
  cam.setFormat(176, 144, 6.0, kYuv);
  cam.startStreaming(4);
  fake->stall(1.0);
  const double t0 = fake->monotonicNow();
  CapturedFrame fr;
  EXPECT_FALSE(cam.waitFrame(0.1, fr));
  EXPECT_NEAR(fake->monotonicNow() - t0, 0.1, 1e-6);
  EXPECT_TRUE(cam.waitFrame(2.0, fr));  // the stall ends
  cam.releaseFrame(fr);
}

TEST(V4l2CameraOnFakeUvc, UnplugMidStreamThenReplug)
{
  auto fake = makeFake();
  const std::string path = FakeUvcConfig().path;
  {
    V4l2Camera cam(path, fake);
    cam.setFormat(176, 144, 6.0, kYuv);
    cam.startStreaming(4);
    CapturedFrame fr;
    ASSERT_TRUE(cam.waitFrame(1.0, fr));
    cam.releaseFrame(fr);
    fake->unplug();
    const std::string err = errorOf([&] { cam.waitFrame(1.0, fr); });
    EXPECT_NE(err.find("VIDIOC_DQBUF failed: No such device"), std::string::npos) << err;
    EXPECT_NE(err.find("unplugged"), std::string::npos) << err;
    EXPECT_EQ(fake->mappedBuffers(), 4);  // the mappings outlive the device until munmap
  }
  EXPECT_EQ(fake->mappedBuffers(), 0);
  EXPECT_EQ(fake->openDescriptors(), 0);
  // the node is gone
  const std::string err = errorOf([&] { V4l2Camera cam(path, fake); });
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
  fake->replug();
  V4l2Camera cam(path, fake);
  cam.setFormat(176, 144, 6.0, kYuv);
  cam.startStreaming(4);
  CapturedFrame fr;
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  cam.releaseFrame(fr);
}

TEST(V4l2CameraOnFakeUvc, UnplugWhileIdleFailsTheNextIoctl)
{
  auto fake = makeFake();
  V4l2Camera cam(FakeUvcConfig().path, fake);
  fake->unplug();
  const std::string err = errorOf([&] { cam.setFormat(176, 144, 6.0, kYuv); });
  EXPECT_NE(err.find("No such device"), std::string::npos) << err;
}

TEST(V4l2CameraOnFakeUvc, BufferFlagsSequenceGapsAndOverruns)
{
  auto fake = makeFake();
  V4l2Camera cam(FakeUvcConfig().path, fake);
  cam.setFormat(176, 144, 6.0, kYuv);
  cam.startStreaming(2);
  fake->faultFrames(FakeFrameFault::Corrupt);
  fake->faultFrames(FakeFrameFault::Short);
  fake->faultFrames(FakeFrameFault::Dropped, 3);
  CapturedFrame fr;
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_TRUE(fr.error_flag);
  cam.releaseFrame(fr);
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_FALSE(fr.error_flag);
  EXPECT_EQ(fr.bytes, 176u * 144u * 2u / 4u);
  cam.releaseFrame(fr);
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_EQ(fr.sequence, 5u) << "three dropped frames: sequence 2..4 skipped";
  // holding both buffers: the driver overruns and the next frame shows the gap
  CapturedFrame held;
  ASSERT_TRUE(cam.waitFrame(1.0, held));
  fake->advance(1.0);  // 6 frames at 6 fps, no buffer queued
  cam.releaseFrame(fr);
  cam.releaseFrame(held);
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_GE(fr.sequence, held.sequence + 6);
  EXPECT_GE(fake->framesOverrun(), 5u);
  cam.releaseFrame(fr);
}

TEST(V4l2CameraOnFakeUvc, ControlsAndManualExposure)
{
  auto fake = makeFake();
  V4l2Camera cam(FakeUvcConfig().path, fake);
  const auto b = cam.queryControl(V4L2_CID_BRIGHTNESS);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->minimum, -64);
  EXPECT_EQ(b->name, "Brightness");
  EXPECT_FALSE(cam.queryControl(V4L2_CID_GAIN).has_value());
  const auto e = cam.enableManualExposure();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->id, static_cast<uint32_t>(V4L2_CID_EXPOSURE_ABSOLUTE));
  EXPECT_EQ(e->maximum, 2047);
  EXPECT_EQ(fake->control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  cam.setControl(V4L2_CID_EXPOSURE_ABSOLUTE, 100);
  cam.setFormat(176, 144, 6.0, kYuv);
  cam.startStreaming(4);
  CapturedFrame fr;
  ASSERT_TRUE(cam.waitFrame(1.0, fr));
  EXPECT_EQ(fr.data[0], 80);  // manual exposure: gain 0.8 x 100
  cam.releaseFrame(fr);
  fake->failNext(FakeCall::Ioctl, EIO, 1, VIDIOC_S_CTRL);
  const std::string err = errorOf([&] { cam.setControl(V4L2_CID_CONTRAST, 95); });
  EXPECT_NE(err.find("VIDIOC_S_CTRL failed: Input/output error"), std::string::npos) << err;
  EXPECT_NE(err.find("'Contrast' = 95 (range 0..95)"), std::string::npos) << err;
}

TEST(V4l2CameraOnFakeUvc, BusyDeviceAtOpenNamesTheFix)
{
  auto fake = makeFake();
  fake->failNext(FakeCall::Open, EBUSY);
  const std::string err = errorOf([&] { V4l2Camera cam(FakeUvcConfig().path, fake); });
  EXPECT_NE(err.find("Device or resource busy"), std::string::npos) << err;
  EXPECT_NE(err.find("fuser"), std::string::npos) << err;
  V4l2Camera cam(FakeUvcConfig().path, fake);  // the next open works
}
