// Faults at the localization nodelet's inputs, one after the other, with the robot driven by this
// node (it publishes /clock, odom, camera_info and vision/lamps itself, one frame per 0.1 s of sim
// time). Each fault must be counted on /diagnostics, every image must still get its
// localization/status (no hang), and the nodelet must recover:
//  1. the camera mount (tf base_link -> camera) missing for the first frames, then appearing on
//     /tf_static: "images without camera tf" stops growing;
//  2. a lamps message with a NaN field, and one with more than ~max_lamps entries: dropped whole;
//  3. an odom with a NaN position: ignored;
//  4. an odom jump of 5 m between two samples: removed, the pose does not jump;
//  5. an odom stall of 1.5 s (wall) while images come: counted, then odom comes back;
//  6. time going backwards by 10 s (/clock and every stamp, as a bag played again): the nodelet
//     restarts at the start pose (the pose drops back from +1 m to home), its outputs carry the new
//     stamps, the pose follows the odometry again (not frozen), and the camera mount is found again
//     after the tf buffer was cleared.
// With ~global true (localization_faults_global.test: the nodelet started with
// global_localization, no start pose) the robot is first placed at home through initialpose, and
// after time went backwards the nodelet must restart globally (LOST, searching the whole map, as
// amcl does when it has no start pose), not at the pose it was given.
// Every wait is bounded; nothing passes or fails on timing.
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/param.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <string>

namespace
{
const double kNan = std::numeric_limits<double>::quiet_NaN();

class LocalizationFaults : public ::testing::Test
{
protected:
  void SetUp() override
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 100);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 20);
    lamps_pub_ = nh_.advertise<ceiling_lamp_nav::LampArray>("vision/lamps", 20);
    status_sub_ = nh_.subscribe("localization/status", 100, &LocalizationFaults::statusCb, this);
    pose_sub_ = nh_.subscribe("localization/pose", 100, &LocalizationFaults::poseCb, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &LocalizationFaults::diagCb, this);
    initialpose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 2, true);
    global_ = ros::param::param("~global", false);
    t_ = ros::Time(200.0);
    clock(t_);
    ASSERT_TRUE(waitWall([&] {
      return odom_pub_.getNumSubscribers() > 0 && lamps_pub_.getNumSubscribers() > 0 &&
             info_pub_.getNumSubscribers() > 0 && status_sub_.getNumPublishers() > 0;
    }, 60.0)) << "the localization nodelet did not connect";
  }

  static bool waitWall(const std::function<bool()>& pred, double timeout)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end)
    {
      if (pred())
        return true;
      ros::WallDuration(0.01).sleep();
    }
    return pred();
  }

  void clock(const ros::Time& t)
  {
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock_pub_.publish(c);
  }

  void statusCb(const ceiling_lamp_nav::LocalizationStatusConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex_);
    statuses_[m->header.stamp] = *m;
  }

  void poseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex_);
    poses_[m->header.stamp] = m->pose.pose.position.x;
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex_);
    for (const auto& s : m->status)
      if (s.name.find("localization") != std::string::npos)
        for (const auto& kv : s.values)
          diag_[kv.key] = kv.value;
  }

  std::string diag(const std::string& key)
  {
    std::lock_guard<std::mutex> l(mutex_);
    return diag_.count(key) ? diag_[key] : "";
  }

  long diagNumber(const std::string& key)
  {
    const std::string v = diag(key);
    return v.empty() ? -1 : std::stol(v);
  }

  void publishOdom(const ros::Time& t, double x)
  {
    nav_msgs::Odometry o;
    o.header.stamp = t;
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.pose.pose.position.x = x;
    o.pose.pose.orientation.w = 1.0;
    odom_pub_.publish(o);
  }

  //! One frame 0.1 s after the last: clock, odom at x (unless `odom` false), camera_info and
  //! lamps (`lamps` entries, with `nan_lamp` a NaN u) at the frame's stamp; waits for its status.
  bool frame(bool odom = true, std::size_t lamps = 0, bool nan_lamp = false)
  {
    t_ += ros::Duration(0.1);
    x_ += 0.01;  // 0.1 m/s
    clock(t_);
    if (odom)
    {
      publishOdom(t_ - ros::Duration(0.05), x_ - 0.005);
      publishOdom(t_, x_);
    }
    sensor_msgs::CameraInfo info;
    info.header.stamp = t_;
    info.header.frame_id = "camera_optical_frame";
    info.width = 320;
    info.height = 240;
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    info.K = { 200.0, 0.0, 160.0, 0.0, 200.0, 120.0, 0.0, 0.0, 1.0 };
    info.R = { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 };
    info.P = { 200.0, 0.0, 160.0, 0.0, 0.0, 200.0, 120.0, 0.0, 0.0, 0.0, 1.0, 0.0 };
    info_pub_.publish(info);
    ceiling_lamp_nav::LampArray la;
    la.header = info.header;
    la.lamps.resize(lamps);
    for (auto& l : la.lamps)
    {
      l.u = 10.0;  // far in a corner: no map lamp there
      l.v = 10.0;
      l.length = 40.0;
      l.width = 10.0;
      l.reliability = 0.1;
      l.partial = true;
    }
    if (nan_lamp && !la.lamps.empty())
      la.lamps[0].u = kNan;
    ros::WallDuration(0.01).sleep();  // camera_info first
    lamps_pub_.publish(la);
    const ros::Time stamp = t_;
    return waitWall(
        [&] {
          std::lock_guard<std::mutex> l(mutex_);
          return statuses_.count(stamp) > 0;
        },
        10.0);
  }

  //! Frames until pred() holds (diagnostics come once per second of sim time), at most `n`.
  bool framesUntil(const std::function<bool()>& pred, int n = 40)
  {
    for (int i = 0; i < n && ros::ok(); ++i)
    {
      if (pred())
        return true;
      if (!frame())
        return false;
    }
    return pred();
  }

  double poseAt(const ros::Time& t)
  {
    std::lock_guard<std::mutex> l(mutex_);
    return poses_.count(t) ? poses_[t] : kNan;
  }

  void publishMount()
  {
    geometry_msgs::TransformStamped m;
    m.header.stamp = t_;
    m.header.frame_id = "base_link";
    m.child_frame_id = "camera_optical_frame";
    m.transform.translation.z = 0.4;
    m.transform.rotation.w = 1.0;  // looking up: the optical z axis along base z
    static_tf_.sendTransform(m);
  }

  ros::NodeHandle nh_;
  //! The status of the image stamped t (state LOST+1 when there is none).
  ceiling_lamp_nav::LocalizationStatus statusAt(const ros::Time& t)
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (statuses_.count(t))
      return statuses_[t];
    ceiling_lamp_nav::LocalizationStatus none;
    none.state = ceiling_lamp_nav::LocalizationStatus::LOST + 1;
    return none;
  }

  //! Places the robot at home (0, 0, 0) through initialpose, as an operator in rviz would.
  void placeAtHome()
  {
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.stamp = t_;
    p.header.frame_id = "map";
    p.pose.pose.orientation.w = 1.0;
    p.pose.covariance[0] = p.pose.covariance[7] = 1e-4;
    p.pose.covariance[35] = 1e-4;
    initialpose_pub_.publish(p);
  }

  ros::Publisher clock_pub_, odom_pub_, info_pub_, lamps_pub_, initialpose_pub_;
  bool global_ = false;  // started with global_localization (no start pose)
  ros::Subscriber status_sub_, pose_sub_, diag_sub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::mutex mutex_;
  std::map<ros::Time, ceiling_lamp_nav::LocalizationStatus> statuses_;
  std::map<ros::Time, double> poses_;
  std::map<std::string, std::string> diag_;
  ros::Time t_;
  double x_ = 0.0;  // odometry x (m)
};

TEST_F(LocalizationFaults, EveryInputFaultCountedNoHangAndRecovery)
{
  if (global_)
  {
    // Started without a start pose: LOST, searching globally, until placed at home.
    ASSERT_TRUE(frame());
    EXPECT_EQ(statusAt(t_).state, ceiling_lamp_nav::LocalizationStatus::LOST) << statusAt(t_).reason;
    EXPECT_NE(statusAt(t_).reason.find("global localization"), std::string::npos) << statusAt(t_).reason;
    ASSERT_TRUE(waitWall([&] { return initialpose_pub_.getNumSubscribers() > 0; }, 20.0));
    placeAtHome();
    ros::WallDuration(0.3).sleep();
    ASSERT_TRUE(framesUntil([&] {
      return statusAt(t_).state != ceiling_lamp_nav::LocalizationStatus::LOST && std::fabs(poseAt(t_) - x_) < 0.05;
    }, 20)) << "initialpose not taken: " << statusAt(t_).reason;
  }
  // 1. No camera mount yet: images are used for prediction only, counted.
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(frame()) << "no status for frame " << i << " without the camera mount";
  ASSERT_TRUE(framesUntil([&] { return diagNumber("images without camera tf") > 0; }))
      << "missing camera tf not counted: '" << diag("images without camera tf") << "'";
  publishMount();
  ros::WallDuration(0.5).sleep();
  ASSERT_TRUE(frame());
  ASSERT_TRUE(framesUntil([&] { return diagNumber("images processed") > 20; }));
  const long no_tf = diagNumber("images without camera tf");
  for (int i = 0; i < 12; ++i)
    ASSERT_TRUE(frame());
  EXPECT_TRUE(framesUntil([&] { return diagNumber("images processed") > 35; }));
  EXPECT_EQ(diagNumber("images without camera tf"), no_tf) << "the camera mount, once there, was not used";

  // 2. Lamps with a NaN field, then more than max_lamps (64): dropped whole, the image still answered.
  ASSERT_TRUE(frame(true, 3, true)) << "no status for the image with a NaN lamp";
  EXPECT_TRUE(framesUntil([&] { return diagNumber("lamps messages dropped (non-finite field)") == 1; }));
  ASSERT_TRUE(frame(true, 65)) << "no status for the image with 65 lamps";
  EXPECT_TRUE(framesUntil([&] { return diagNumber("lamps messages dropped (more than max_lamps)") == 1; }));
  ASSERT_TRUE(frame(true, 2)) << "an ordinary lamps message after the bad ones";

  // 3. Non-finite odometry: ignored, counted.
  t_ += ros::Duration(0.01);
  nav_msgs::Odometry bad;
  bad.header.stamp = t_;
  bad.pose.pose.position.x = kNan;
  bad.pose.pose.orientation.w = 1.0;
  odom_pub_.publish(bad);
  EXPECT_TRUE(framesUntil([&] { return diagNumber("odometry ignored (non-finite)") == 1; }));

  // 4. An odometry jump of 5 m: removed, the pose goes on smoothly.
  ASSERT_TRUE(frame());
  const double before_jump = poseAt(t_);
  x_ += 5.0;
  ASSERT_TRUE(frame());
  EXPECT_LT(std::fabs(poseAt(t_) - before_jump), 0.1) << "the odometry jump reached the pose";
  EXPECT_TRUE(framesUntil([&] { return diagNumber("odometry jumps (removed)") == 1; }));

  // 5. Odometry stall: 1.5 s (wall) of images without odom, then odom again.
  const ros::WallTime stall_end = ros::WallTime::now() + ros::WallDuration(1.5);
  while (ros::WallTime::now() < stall_end)
    ASSERT_TRUE(frame(false)) << "an image during the odometry stall got no status";
  ASSERT_TRUE(frame());
  EXPECT_TRUE(framesUntil([&] { return diagNumber("odometry stalls") == 1 && diag("odometry stalled") == "False"; }))
      << "stalls '" << diag("odometry stalls") << "', stalled '" << diag("odometry stalled") << "'";

  // Drive on to about +1 m from home (odometry after the jump filter: x_ - 5 m).
  while (x_ - 5.0 < 1.0)
    ASSERT_TRUE(frame());
  const double far = poseAt(t_);
  ASSERT_GT(far, 0.6) << "the pose did not follow the odometry";
  const long no_tf_before_loop = diagNumber("images without camera tf");

  // 6. Time going backwards by 10 s: /clock, odom and images as a bag played again from x = 0.
  t_ -= ros::Duration(10.0);
  x_ = 0.0;
  clock(t_);
  ros::WallDuration(0.3).sleep();
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(frame()) << "no status after time went backwards (frozen filter?)";
  if (global_)
  {
    // No start pose to go back to: the search over the whole map starts again.
    EXPECT_EQ(statusAt(t_).state, ceiling_lamp_nav::LocalizationStatus::LOST) << statusAt(t_).reason;
    EXPECT_NE(statusAt(t_).reason.find("global localization"), std::string::npos)
        << "not restarted globally: " << statusAt(t_).reason;
  }
  else
  {
    EXPECT_LT(std::fabs(poseAt(t_) - 0.03), 0.1) << "not re-initialised at the start pose: x = " << poseAt(t_);
    EXPECT_EQ(statusAt(t_).reason.find("global localization"), std::string::npos) << statusAt(t_).reason;
  }
  EXPECT_TRUE(framesUntil([&] { return diagNumber("time went backwards (restarts)") >= 1; }))
      << "restarts '" << diag("time went backwards (restarts)") << "'";
  EXPECT_NE(diag("last time jump").find("went back"), std::string::npos) << diag("last time jump");
  for (int i = 0; i < 10; ++i)
    ASSERT_TRUE(frame());
  if (!global_)
    EXPECT_NEAR(poseAt(t_), x_, 0.1) << "the pose does not follow the odometry after the restart";
  else
    EXPECT_EQ(statusAt(t_).state, ceiling_lamp_nav::LocalizationStatus::LOST) << "committed without any lamp";
  // The camera mount (on /tf_static, latched) was found again after the tf buffer was cleared.
  const long no_tf_after = diagNumber("images without camera tf");
  for (int i = 0; i < 12; ++i)
    ASSERT_TRUE(frame());
  EXPECT_TRUE(framesUntil([&] { return diagNumber("images processed") > 12; }));
  EXPECT_EQ(diagNumber("images without camera tf"), no_tf_after)
      << "the camera mount was lost with the tf buffer (before the loop: " << no_tf_before_loop << ")";
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "localization_faults_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
