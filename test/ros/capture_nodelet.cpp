// The capture nodelet with no usable device: it must not crash, must report the error on
// /diagnostics (naming the device and the cause), keep retrying, and answer camera/set_resolution.
// Every wait is bounded; nothing passes or fails on timing.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "ceiling_lamp_nav/SetResolution.h"

#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace
{
std::string g_missing = "/dev/video_cln_test_missing";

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

struct Status
{
  int level = -1;
  std::string message;
  std::map<std::string, std::string> values;
  int count = 0;
};

class CaptureNodeletTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    sub_ = nh_.subscribe("/diagnostics", 50, &CaptureNodeletTest::diagCb, this);
    spinner_.start();
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
    {
      if (s.name.find("camera capture") == std::string::npos)
        continue;
      // "capture: camera capture" and "null/capture: camera capture" (diagnostic_updater prefixes
      // the nodelet's name)
      const std::string key = s.name.find("null/capture") != std::string::npos ? "null" : "missing";
      Status& st = status_[key];
      st.level = s.level;
      st.message = s.message;
      st.values.clear();
      for (const auto& kv : s.values)
        st.values[kv.key] = kv.value;
      ++st.count;
    }
  }

  Status get(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_[key];
  }

  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{1};
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::map<std::string, Status> status_;
};

TEST_F(CaptureNodeletTest, MissingDeviceIsReportedAndRetried)
{
  ASSERT_TRUE(waitFor([this] { return get("missing").count >= 2; }, 30.0))
      << "no 'camera capture' status on /diagnostics from the nodelet on a missing device";
  Status s = get("missing");
  EXPECT_EQ(s.level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_NE(s.message.find(g_missing), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("No such file or directory"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("ls /dev/video*"), std::string::npos) << s.message;
  EXPECT_EQ(s.values["connected"], "false");
  EXPECT_EQ(s.values["device"], g_missing);
  EXPECT_EQ(s.values["frames captured"], "0");
  const int before = s.count;
  // it keeps running (and reporting) after many reconnect attempts
  EXPECT_TRUE(waitFor([&] { return get("missing").count >= before + 3; }, 30.0));
}

TEST_F(CaptureNodeletTest, NonVideoDeviceIsReported)
{
  ASSERT_TRUE(waitFor([this] { return get("null").count >= 1; }, 30.0))
      << "no 'camera capture' status from the nodelet on /dev/null";
  const Status s = get("null");
  EXPECT_EQ(s.level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_NE(s.message.find("/dev/null"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("VIDIOC_QUERYCAP"), std::string::npos) << s.message;
}

TEST_F(CaptureNodeletTest, SetResolutionAnswersWithoutDevice)
{
  ASSERT_TRUE(ros::service::waitForService("camera/set_resolution", ros::Duration(30.0)));
  ceiling_lamp_nav::SetResolution srv;
  srv.request.mode = "high";
  ASSERT_TRUE(ros::service::call("camera/set_resolution", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("no camera"), std::string::npos) << srv.response.message;
  EXPECT_NE(srv.response.message.find(g_missing), std::string::npos) << srv.response.message;
  // the configured size of the requested mode, used once the device appears
  EXPECT_EQ(srv.response.width, 352u);
  EXPECT_EQ(srv.response.height, 288u);
  EXPECT_DOUBLE_EQ(srv.response.frame_rate, 3.0);
  // the diagnostics now show the requested mode
  EXPECT_TRUE(waitFor([this] { return get("missing").values["mode"] == "high"; }, 30.0));

  srv.request.mode = "medium";
  ASSERT_TRUE(ros::service::call("camera/set_resolution", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("unknown mode 'medium'"), std::string::npos) << srv.response.message;
  EXPECT_NE(srv.response.message.find("valid: low, high"), std::string::npos) << srv.response.message;
  EXPECT_EQ(srv.response.width, 352u);  // still the active (high) mode

  srv.request.mode = "low";
  ASSERT_TRUE(ros::service::call("camera/set_resolution", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_EQ(srv.response.width, 176u);
  EXPECT_EQ(srv.response.height, 144u);
  // the nodelet survived the calls
  const int before = get("missing").count;
  EXPECT_TRUE(waitFor([&] { return get("missing").count > before; }, 30.0));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "capture_nodelet_test");
  ros::NodeHandle pnh("~");
  pnh.param<std::string>("missing_device", g_missing, g_missing);
  return RUN_ALL_TESTS();
}
