// CaptureRos (the capture nodelet's ROS layer) on the fake UVC driver, in real time: it streams
// camera/image_raw with stamps corrected for a driver clock 0.4 s off, reports an unplug on
// /diagnostics, keeps running, streams again after the replug, and switches resolution. Every wait
// is bounded; nothing passes on timing alone.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "ceiling_lamp_nav/SetResolution.h"
#include "ceiling_lamp_nav/capture/v4l2_camera.h"
#include "ceiling_lamp_nav/ros/capture_ros.h"
#include "fake_uvc_device.h"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

using namespace ceiling_lamp_nav;
using testing_support::FakeUvcConfig;
using testing_support::FakeUvcDevice;

namespace
{
std::shared_ptr<FakeUvcDevice> g_fake;

bool waitFor(const std::function<bool()>& pred, double timeout)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    if (pred())
      return true;
    ros::WallDuration(0.02).sleep();
  }
  return pred();
}

class CaptureFakeUvcTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &CaptureFakeUvcTest::diagCb, this);
    image_sub_ = nh_.subscribe("camera/image_raw", 5, &CaptureFakeUvcTest::imageCb, this);
    spinner_.start();
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
    {
      if (s.name.find("camera capture") == std::string::npos)
        continue;
      level_ = s.level;
      message_ = s.message;
      for (const auto& kv : s.values)
        values_[kv.key] = kv.value;
      ++diag_count_;
    }
  }

  void imageCb(const sensor_msgs::ImageConstPtr& img)
  {
    const ros::Time now = ros::Time::now();
    std::lock_guard<std::mutex> lock(mutex_);
    ++images_;
    width_ = img->width;
    // how old the stamp says the frame is when it arrives: the fake's latency (30 ms) plus
    // transport, never the driver's 400 ms offset
    max_arrival_age_ = std::max(max_arrival_age_, (now - img->header.stamp).toSec());
    min_arrival_age_ = std::min(min_arrival_age_, (now - img->header.stamp).toSec());
  }

  std::string value(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return values_[key];
  }
  int images()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return images_;
  }
  void resetAges()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    max_arrival_age_ = -1e9;
    min_arrival_age_ = 1e9;
  }

  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{2};
  ros::Subscriber diag_sub_, image_sub_;
  std::mutex mutex_;
  int level_ = -1;
  std::string message_;
  std::map<std::string, std::string> values_;
  int diag_count_ = 0;
  int images_ = 0;
  uint32_t width_ = 0;
  double max_arrival_age_ = -1e9, min_arrival_age_ = 1e9;
};

TEST_F(CaptureFakeUvcTest, StreamsSurvivesUnplugAndReplugAndSwitchesResolution)
{
  // streaming, stamps corrected for the offset driver clock
  ASSERT_TRUE(waitFor([this] { return images() >= 12; }, 30.0)) << "no images from the fake camera";
  ASSERT_TRUE(waitFor([this] { return value("time stamps") == "driver, offset corrected"; }, 10.0))
      << value("time stamps");
  resetAges();
  const int before = images();
  ASSERT_TRUE(waitFor([&] { return images() >= before + 6; }, 10.0));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_GE(min_arrival_age_, 0.0) << "a stamp in the future";
    EXPECT_LT(max_arrival_age_, 0.2) << "stamps carry the driver's clock offset";
    EXPECT_EQ(width_, 176u);
  }
  EXPECT_NEAR(std::stod(value("driver clock offset (s)")), -0.38, 0.02);

  // unplug mid-stream: reported, the layer keeps running and retrying
  g_fake->unplug();
  ASSERT_TRUE(waitFor([this] { return value("connected") == "false"; }, 10.0));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(level_, diagnostic_msgs::DiagnosticStatus::ERROR);
    EXPECT_NE(message_.find("/dev/video_fake_uvc"), std::string::npos) << message_;
  }
  EXPECT_EQ(value("device errors"), "1");
  const int during = images();
  ros::WallDuration(1.0).sleep();
  EXPECT_LE(images(), during + 1) << "images while the camera is unplugged";

  // replug: streaming again, one reconnect counted
  g_fake->replug();
  ASSERT_TRUE(waitFor([this] { return value("connected") == "true"; }, 10.0));
  ASSERT_TRUE(waitFor([&] { return images() >= during + 6; }, 10.0)) << "no images after the replug";
  EXPECT_EQ(value("reconnects"), "1");

  // resolution switch on the fake
  ASSERT_TRUE(ros::service::waitForService("camera/set_resolution", ros::Duration(10.0)));
  SetResolution srv;
  srv.request.mode = "high";
  ASSERT_TRUE(ros::service::call("camera/set_resolution", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.width, 352u);
  EXPECT_DOUBLE_EQ(srv.response.frame_rate, 3.0);
  ASSERT_TRUE(waitFor(
      [this] {
        std::lock_guard<std::mutex> lock(mutex_);
        return width_ == 352u;
      },
      10.0));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "capture_nodelet_fake_uvc_test");
  ros::NodeHandle nh, pnh("~");
  FakeUvcConfig fc;
  fc.real_time = true;
  fc.path = pnh.param<std::string>("device", fc.path);
  fc.clock_offset = pnh.param("clock_offset", 0.0);
  g_fake = std::make_shared<FakeUvcDevice>(fc);
  auto io = g_fake;
  int rc;
  {
    CaptureRos capture(nh, pnh, "capture", [io](const std::string& d) { return openV4l2CameraWithIo(d, io); });
    rc = RUN_ALL_TESTS();
  }  // stops and joins the capture thread
  EXPECT_EQ(g_fake->mappedBuffers(), 0);
  EXPECT_EQ(g_fake->openDescriptors(), 0);
  if (g_fake->mappedBuffers() != 0 || g_fake->openDescriptors() != 0)
    rc = 1;
  return rc;
}
