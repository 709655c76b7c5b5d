// V4l2Camera error paths (this machine has no webcam and no v4l2loopback, so only the failures a
// missing or wrong device produces are tested here) and the frame-time helpers.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "ceiling_lamp_nav/capture/v4l2_camera.h"

using namespace ceiling_lamp_nav;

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
