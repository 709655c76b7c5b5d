// Faults at the odometry nodelet's input (joint_states), one after the other, the wheels turning
// at 1 rad/s in between: non-finite angles, a missing joint, arrays whose sizes disagree with the
// names, a wheel named twice, a stamp out of order, an encoder jump, a stall of 1.5 s, and time
// going backwards by 5 s. Each must be counted on /diagnostics, and odom must keep coming from
// the next good reading with the pose it had (no crash, no hang). Stamps follow the wall clock
// (the stall is measured against it); every wait is bounded and nothing passes on timing.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace
{
bool waitFor(const std::function<bool()>& pred, double timeout)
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

class OdometryFaultsTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 200);
    odom_sub_ = nh_.subscribe("odom", 200, &OdometryFaultsTest::odomCb, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &OdometryFaultsTest::diagCb, this);
    ASSERT_TRUE(waitFor([this] { return pub_.getNumSubscribers() > 0 && odom_sub_.getNumPublishers() > 0; }, 30.0))
        << "the odometry nodelet did not connect to joint_states/odom";
    t0_ = ros::Time::now();
  }

  void odomCb(const nav_msgs::OdometryConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_odom_ = msg;
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
      if (s.name.find("wheel odometry") != std::string::npos)
        last_diag_ = s;
  }

  //! A message stamped now (or `stamp`), wheels at 1 rad/s since t0 plus `offset` (rad).
  sensor_msgs::JointStatePtr reading(ros::Time stamp = ros::Time(), double offset = 0.0)
  {
    sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
    js->header.stamp = stamp.isZero() ? ros::Time::now() : stamp;
    const double a = (js->header.stamp - t0_).toSec() + offset_ + offset;
    js->name = { "left_wheel_joint", "caster_joint", "right_wheel_joint" };  // an extra joint is normal
    js->position = { a, 0.3, a };
    return js;
  }

  void send(const sensor_msgs::JointStatePtr& js)
  {
    pub_.publish(js);
    ros::WallDuration(0.02).sleep();
  }

  //! Good readings for `seconds`; true when odom came for the last one.
  bool drive(double seconds)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    ros::Time last;
    while (ros::WallTime::now() < end)
    {
      auto js = reading();
      last = js->header.stamp;
      send(js);
    }
    return waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return last_odom_ && last_odom_->header.stamp == last;
        },
        10.0);
  }

  std::string diag(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& kv : last_diag_.values)
      if (kv.key == key)
        return kv.value;
    return "";
  }

  bool diagBecomes(const std::string& key, const std::string& value)
  {
    return waitFor([&] { return diag(key) == value; }, 15.0);
  }

  double odomX()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_odom_ ? last_odom_->pose.pose.position.x : std::numeric_limits<double>::quiet_NaN();
  }

  ros::NodeHandle nh_;
  ros::Publisher pub_;
  ros::Subscriber odom_sub_, diag_sub_;
  ros::Time t0_;
  double offset_ = 0.0;  // (rad) added to every reading after the encoder jump
  std::mutex mutex_;
  nav_msgs::OdometryConstPtr last_odom_;
  diagnostic_msgs::DiagnosticStatus last_diag_;
};

TEST_F(OdometryFaultsTest, EveryFaultCountedAndOdomRecovers)
{
  ASSERT_TRUE(drive(0.5)) << "no odom for good readings";
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // Non-finite wheel angles: dropped, counted as malformed.
  auto js = reading();
  js->position[0] = nan;
  send(js);
  js = reading();
  js->position[2] = std::numeric_limits<double>::infinity();
  send(js);
  EXPECT_TRUE(diagBecomes("malformed", "2")) << "malformed = '" << diag("malformed") << "'";
  EXPECT_TRUE(drive(0.3)) << "odom did not recover after non-finite angles";

  // A wheel joint missing.
  js = reading();
  js->name = { "left_wheel_joint", "caster_joint", "wheel_r" };
  send(js);
  EXPECT_TRUE(diagBecomes("missing joints", "1"));
  EXPECT_NE(diag("last missing joints").find("wheel_r"), std::string::npos) << diag("last missing joints");

  // Array sizes that disagree with the names; a wheel named twice.
  js = reading();
  js->position.pop_back();  // 2 positions for 3 names
  send(js);
  js = reading();
  js->velocity = { 1.0 };  // 1 velocity for 3 names
  send(js);
  js = reading();
  js->name[1] = "left_wheel_joint";
  send(js);
  EXPECT_TRUE(diagBecomes("malformed", "5")) << "malformed = '" << diag("malformed") << "'";
  EXPECT_NE(diag("last malformed").find("named more than once"), std::string::npos) << diag("last malformed");
  EXPECT_TRUE(drive(0.3)) << "odom did not recover after malformed messages";

  // A stamp out of order (0.2 s older than the last one): ignored, counted.
  const std::string ooo_before = diag("out of order (ignored)");
  send(reading(ros::Time::now() - ros::Duration(0.2)));
  EXPECT_TRUE(waitFor([&] { return diag("out of order (ignored)") != ooo_before && !diag("out of order (ignored)").empty(); }, 15.0))
      << "out of order = '" << diag("out of order (ignored)") << "'";
  EXPECT_TRUE(drive(0.3));

  // An encoder jump of 30 rad: not integrated, the pose stays.
  const double x_before_jump = odomX();
  offset_ = 30.0;
  EXPECT_TRUE(drive(0.3));
  EXPECT_TRUE(diagBecomes("jumps", "1")) << "jumps = '" << diag("jumps") << "'";
  EXPECT_LT(odomX() - x_before_jump, 0.1) << "the jump moved the robot";

  // A stall of 1.5 s (stale_timeout 0.5 s): stale on /diagnostics, counted; then back.
  ros::WallDuration(1.5).sleep();
  EXPECT_TRUE(diagBecomes("stale", "True")) << "stale = '" << diag("stale") << "'";
  EXPECT_EQ(diag("stalls"), "1");
  // After the gap the wheels turned 1.5 rad in 1.5 s: motion, not a jump.
  EXPECT_TRUE(drive(0.3)) << "odom did not come back after the stall";
  EXPECT_TRUE(diagBecomes("stale", "False")) << "stale = '" << diag("stale") << "'";

  // Time going backwards by 5 s (a bag played again): the encoder reference is reset, pose kept.
  const double x_before_back = odomX();
  const ros::Time back = ros::Time::now() - ros::Duration(5.0);
  send(reading(back));
  send(reading(back + ros::Duration(0.02)));
  EXPECT_TRUE(diagBecomes("time went backwards (reference reset)", "1"));
  EXPECT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        return last_odom_ && last_odom_->header.stamp == back + ros::Duration(0.02);
      },
      10.0))
      << "no odom after time went backwards";
  EXPECT_NEAR(odomX(), x_before_back, 0.01) << "the pose must be kept across the reset";
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "odometry_faults_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
