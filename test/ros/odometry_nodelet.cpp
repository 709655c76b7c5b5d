// Feeds joint_states to the odometry nodelet and checks odom, tf odom -> base and /diagnostics.
// Every wait is bounded; nothing passes or fails on timing.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace
{
std::string g_base_frame = "test_base";

// Spins until pred() holds or `timeout` (wall) s pass.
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

class OdometryNodeletTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 200);
    odom_sub_ = nh_.subscribe("odom", 200, &OdometryNodeletTest::odomCb, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &OdometryNodeletTest::diagCb, this);
    tf_ = std::make_unique<tf2_ros::Buffer>();
    listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    ASSERT_TRUE(waitFor([this] { return pub_.getNumSubscribers() > 0 && odom_sub_.getNumPublishers() > 0; }, 30.0))
        << "the odometry nodelet did not connect to joint_states/odom";
    t0_ = ros::Time::now();
  }

  void odomCb(const nav_msgs::OdometryConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_odom_ = msg;
    ++odom_count_;
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
      if (s.name.find("wheel odometry") != std::string::npos)
        last_diag_ = s;
  }

  // Publishes one reading with the wheels in an unusual order and an extra joint.
  void publish(double dt, double left, double right)
  {
    sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
    js->header.stamp = t0_ + ros::Duration(dt);
    js->name = {"right_wheel_joint", "caster_joint", "left_wheel_joint"};
    js->position = {right, 0.3, left};
    pub_.publish(js);
    ros::WallDuration(0.002).sleep();  // pacing only: keeps the subscriber queue short
  }

  nav_msgs::OdometryConstPtr waitOdomAt(const ros::Time& stamp)
  {
    nav_msgs::OdometryConstPtr got;
    waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          if (last_odom_ && last_odom_->header.stamp == stamp)
            got = last_odom_;
          return static_cast<bool>(got);
        },
        10.0);
    return got;
  }

  std::string diagValue(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& kv : last_diag_.values)
      if (kv.key == key)
        return kv.value;
    return "";
  }

  ros::NodeHandle nh_;
  ros::Publisher pub_;
  ros::Subscriber odom_sub_, diag_sub_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> listener_;
  ros::Time t0_;
  std::mutex mutex_;
  nav_msgs::OdometryConstPtr last_odom_;
  int odom_count_ = 0;
  diagnostic_msgs::DiagnosticStatus last_diag_;
};

TEST_F(OdometryNodeletTest, StraightTurnJumpAndMissingJoints)
{
  // 1 m straight: 100 steps of 0.2 rad (10 rad/s, 0.5 m/s) on both wheels of 0.05 m.
  double l = 0.0, r = 0.0, t = 0.0;
  for (int i = 0; i <= 100; ++i, t += 0.02)
  {
    l = r = 0.2 * i;
    publish(t, l, r);
  }
  const ros::Time straight_end = t0_ + ros::Duration(t - 0.02);
  nav_msgs::OdometryConstPtr odom = waitOdomAt(straight_end);
  ASSERT_TRUE(odom) << "no odom with the stamp of the last joint_states";
  EXPECT_EQ(odom->header.frame_id, "odom");
  EXPECT_EQ(odom->child_frame_id, g_base_frame);
  EXPECT_NEAR(odom->pose.pose.position.x, 1.0, 1e-6);
  EXPECT_NEAR(odom->pose.pose.position.y, 0.0, 1e-9);
  EXPECT_NEAR(odom->twist.twist.linear.x, 0.5, 1e-4);  // stamps are rounded to ns
  EXPECT_GT(odom->pose.covariance[0], 0.0);   // x
  EXPECT_GT(odom->pose.covariance[7], 0.0);   // y
  EXPECT_GT(odom->pose.covariance[35], 0.0);  // yaw
  EXPECT_DOUBLE_EQ(odom->pose.covariance[14], 1e6);  // z unobserved
  EXPECT_DOUBLE_EQ(odom->pose.covariance[21], 1e6);  // roll
  EXPECT_DOUBLE_EQ(odom->pose.covariance[28], 1e6);  // pitch

  // tf at the odometry's stamp.
  std::string error;
  ASSERT_TRUE(tf_->canTransform("odom", g_base_frame, straight_end, ros::Duration(5.0), &error)) << error;
  const auto tf = tf_->lookupTransform("odom", g_base_frame, straight_end);
  EXPECT_NEAR(tf.transform.translation.x, 1.0, 1e-6);

  // Quarter turn in place: wheel arc 0.1*pi m = 2*pi rad, in 50 steps.
  for (int i = 0; i < 50; ++i, t += 0.02)
  {
    l -= 2.0 * M_PI / 50.0;
    r += 2.0 * M_PI / 50.0;
    publish(t, l, r);
  }
  const ros::Time turn_end = t0_ + ros::Duration(t - 0.02);
  odom = waitOdomAt(turn_end);
  ASSERT_TRUE(odom);
  const double yaw = 2.0 * std::atan2(odom->pose.pose.orientation.z, odom->pose.pose.orientation.w);
  EXPECT_NEAR(yaw, M_PI / 2.0, 1e-6);
  EXPECT_NEAR(odom->pose.pose.position.x, 1.0, 1e-6);

  // A counter reset (jump of -30 rad in 20 ms) must not move the robot.
  publish(t, 0.0, 0.0);
  odom = waitOdomAt(t0_ + ros::Duration(t));
  ASSERT_TRUE(odom);
  EXPECT_NEAR(odom->pose.pose.position.x, 1.0, 1e-6);
  EXPECT_NEAR(odom->pose.pose.position.y, 0.0, 1e-6);
  t += 0.02;

  // Wrong joint names: reported on /diagnostics with what came.
  sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
  js->header.stamp = t0_ + ros::Duration(t);
  js->name = {"wheel_l", "wheel_r"};
  js->position = {0.0, 0.0};
  pub_.publish(js);
  EXPECT_TRUE(waitFor([this] { return diagValue("last missing joints").find("wheel_l") != std::string::npos; }, 15.0))
      << "diagnostics never named the joints that came: '" << diagValue("last missing joints") << "'";
  EXPECT_NE(diagValue("last missing joints").find("left_wheel_joint"), std::string::npos);
  EXPECT_TRUE(waitFor([this] { return diagValue("jumps") == "1"; }, 15.0)) << "jumps = '" << diagValue("jumps") << "'";
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "odometry_nodelet_test");
  ros::NodeHandle pnh("~");
  pnh.param<std::string>("base_frame", g_base_frame, g_base_frame);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
