#include "ceiling_lamp_nav/ros/odometry_ros.h"

#include "ceiling_lamp_nav/control/joint_state_check.h"

#include <geometry_msgs/TransformStamped.h>

#include <cmath>
#include <sstream>
#include <utility>

namespace ceiling_lamp_nav
{

void fillOdometryMsg(const WheelOdometry& odometry, const ros::Time& stamp, const OdometryMsgConfig& config,
                     nav_msgs::Odometry& msg)
{
  msg.header.stamp = stamp;
  msg.header.frame_id = config.odom_frame;
  msg.child_frame_id = config.base_frame;
  const Pose2d& p = odometry.pose();
  msg.pose.pose.position.x = p.x;
  msg.pose.pose.position.y = p.y;
  msg.pose.pose.position.z = 0.0;
  msg.pose.pose.orientation.x = 0.0;
  msg.pose.pose.orientation.y = 0.0;
  msg.pose.pose.orientation.z = std::sin(0.5 * p.yaw);
  msg.pose.pose.orientation.w = std::cos(0.5 * p.yaw);

  // 6x6 row-major over (x, y, z, roll, pitch, yaw): the planar block goes to rows/cols 0, 1, 5.
  const int idx[3] = {0, 1, 5};
  msg.pose.covariance.fill(0.0);
  msg.twist.covariance.fill(0.0);
  const Eigen::Matrix3d& c = odometry.covariance();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      msg.pose.covariance[static_cast<std::size_t>(idx[r] * 6 + idx[k])] = c(r, k);
  for (int d : {2, 3, 4})
  {
    msg.pose.covariance[static_cast<std::size_t>(d * 7)] = config.unobserved_variance;
    msg.twist.covariance[static_cast<std::size_t>(d * 7)] = config.unobserved_variance;
  }

  msg.twist.twist.linear.x = odometry.linearVelocity();
  msg.twist.twist.linear.y = 0.0;  // a differential drive does not move sideways
  msg.twist.twist.linear.z = 0.0;
  msg.twist.twist.angular.x = 0.0;
  msg.twist.twist.angular.y = 0.0;
  msg.twist.twist.angular.z = odometry.angularVelocity();
  const Eigen::Matrix2d& vc = odometry.velocityCovariance();
  msg.twist.covariance[0] = vc(0, 0);
  msg.twist.covariance[7] = vc(0, 0);  // lateral slip, as uncertain as the forward speed
  msg.twist.covariance[35] = vc(1, 1);
}

OdometryRos::OdometryRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(std::move(nh)), pnh_(std::move(pnh)), name_(name), updater_(nh_, pnh_, name)
{
  pnh_.param<std::string>("left_joint", left_joint_, "left_wheel_joint");
  pnh_.param<std::string>("right_joint", right_joint_, "right_wheel_joint");
  pnh_.param<std::string>("odom_frame", msg_config_.odom_frame, "odom");
  pnh_.param<std::string>("base_frame", msg_config_.base_frame, "base_link");
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("unobserved_variance", msg_config_.unobserved_variance, 1e6);
  pnh_.param("backwards_reset", backwards_reset_, 1.0);
  pnh_.param("min_rate", min_rate_, 0.0);

  WheelOdometryParams p;
  // ~wheel_radius sets both wheels; the per-wheel parameters override it (calibrated radii).
  double radius = 0.0;
  if (pnh_.getParam("wheel_radius", radius))
    p.wheel_radius_left = p.wheel_radius_right = radius;
  pnh_.param("wheel_radius_left", p.wheel_radius_left, p.wheel_radius_left);
  pnh_.param("wheel_radius_right", p.wheel_radius_right, p.wheel_radius_right);
  pnh_.param("wheel_base", p.wheel_base, p.wheel_base);
  pnh_.param("encoder_wrap", p.encoder_wrap, p.encoder_wrap);
  pnh_.param("max_wheel_speed", p.max_wheel_speed, p.max_wheel_speed);
  pnh_.param("stale_timeout", p.stale_timeout, p.stale_timeout);
  pnh_.param("k_distance", p.k_distance, p.k_distance);
  pnh_.param("k_rotation", p.k_rotation, p.k_rotation);
  pnh_.param("k_rot_per_m", p.k_rot_per_m, p.k_rot_per_m);

  std::ostringstream errors;
  errors << validateWheelOdometryParams(p);
  auto addError = [&errors](const std::string& e) { errors << (errors.tellp() > 0 ? "; " : "") << e; };
  if (left_joint_.empty() || right_joint_.empty() || left_joint_ == right_joint_)
    addError("left_joint/right_joint: must be two different non-empty names, got '" + left_joint_ + "' and '" +
             right_joint_ + "'");
  if (msg_config_.odom_frame.empty() || msg_config_.base_frame.empty() ||
      msg_config_.odom_frame == msg_config_.base_frame)
    addError("odom_frame/base_frame: must be two different non-empty frames, got '" + msg_config_.odom_frame +
             "' and '" + msg_config_.base_frame + "'");
  if (!(msg_config_.unobserved_variance > 0.0) || !std::isfinite(msg_config_.unobserved_variance))
    addError("unobserved_variance: must be > 0, got " + std::to_string(msg_config_.unobserved_variance));
  if (!(backwards_reset_ > 0.0))
    addError("backwards_reset: must be > 0 s, got " + std::to_string(backwards_reset_));
  if (!(min_rate_ >= 0.0))
    addError("min_rate: must be >= 0 Hz, got " + std::to_string(min_rate_));
  param_error_ = errors.str();

  updater_.setHardwareID("wheel_odometry");
  updater_.add("wheel odometry", this, &OdometryRos::diagnose);
  timer_ = nh_.createTimer(ros::Duration(0.25), &OdometryRos::timerCb, this);

  if (!param_error_.empty())
  {
    ROS_ERROR_NAMED(name_, "%s: invalid parameters (under %s), not starting: %s", name_.c_str(),
                    pnh_.getNamespace().c_str(), param_error_.c_str());
    return;
  }
  odometry_ = std::make_unique<WheelOdometry>(p);
  if (publish_tf_)
    tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 50);
  sub_ = nh_.subscribe("joint_states", 50, &OdometryRos::jointStatesCb, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO_NAMED(name_,
                 "%s: joints '%s'/'%s' on %s, radii %.4f/%.4f m, wheel base %.4f m, publishing %s (%s -> %s)%s",
                 name_.c_str(), left_joint_.c_str(), right_joint_.c_str(), sub_.getTopic().c_str(),
                 p.wheel_radius_left, p.wheel_radius_right, p.wheel_base, pub_.getTopic().c_str(),
                 msg_config_.odom_frame.c_str(), msg_config_.base_frame.c_str(), publish_tf_ ? " and tf" : "");
}

bool OdometryRos::acceptLayout(const sensor_msgs::JointState& msg, std::size_t* li, std::size_t* ri)
{
  const JointStateCheck check = checkJointState(msg.name, msg.position.size(), msg.velocity.size(),
                                                msg.effort.size(), left_joint_, right_joint_);
  if (check.problem == JointStateCheck::Problem::MissingJoints)
  {
    ++stats_.missing_joints;
    stats_.last_missing = check.reason;
    ROS_ERROR_THROTTLE_NAMED(5.0, name_, "%s: %s on %s (set ~left_joint/~right_joint)", name_.c_str(),
                             stats_.last_missing.c_str(), sub_.getTopic().c_str());
    return false;
  }
  if (check.problem == JointStateCheck::Problem::Malformed)
  {
    ++stats_.malformed;
    stats_.last_malformed = check.reason;
    ROS_ERROR_THROTTLE_NAMED(5.0, name_, "%s: malformed message on %s: %s (expected one wheel angle (rad) per name); "
                                         "dropped",
                             name_.c_str(), sub_.getTopic().c_str(), stats_.last_malformed.c_str());
    return false;
  }
  *li = check.left;
  *ri = check.right;
  return true;
}

void OdometryRos::jointStatesCb(const sensor_msgs::JointStateConstPtr& msg)
{
  if (!odometry_)
    return;
  nav_msgs::OdometryPtr out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.received;
    std::size_t li = 0, ri = 0;
    if (!acceptLayout(*msg, &li, &ri))
      return;
    if (msg->header.stamp.isZero())
    {
      ++stats_.zero_stamp;
      ROS_ERROR_THROTTLE_NAMED(5.0, name_,
                               "%s: %s message with a zero header.stamp dropped: the odometry is stamped with the "
                               "encoder time, set it in the publisher",
                               name_.c_str(), sub_.getTopic().c_str());
      return;
    }
    const double t = msg->header.stamp.toSec();
    if (odometry_->initialized() && t < odometry_->lastStamp() - backwards_reset_)
    {
      // Time went back by more than a reordering could explain: a bag restarted or the clock was
      // reset. Start integrating from the next reading instead of ignoring everything from now on.
      ++stats_.restarts;
      ROS_WARN_NAMED(name_, "%s: %s stamp %.3f s is %.3f s older than the last one: time went backwards, encoder "
                            "reference reset (pose kept)",
                     name_.c_str(), sub_.getTopic().c_str(), t, odometry_->lastStamp() - t);
      odometry_->clearReference();
      force_diagnostics_ = true;  // the updater's schedule lies in the future of the new clock
    }
    const OdometryUpdate r = odometry_->update(t, msg->position[li],
                                               msg->position[ri]);
    switch (r)
    {
      case OdometryUpdate::Integrated:
        ++stats_.integrated;
        ++stats_.window_integrated;
        break;
      case OdometryUpdate::Initialized:
        break;
      case OdometryUpdate::Jump:
        ROS_ERROR_THROTTLE_NAMED(1.0, name_, "%s: encoder jump on %s (%d so far): %s; taken as the new reference",
                                name_.c_str(), sub_.getTopic().c_str(), odometry_->jumps(), odometry_->lastJump().c_str());
        break;
      case OdometryUpdate::OutOfOrder:
        ROS_ERROR_THROTTLE_NAMED(5.0, name_, "%s: %s stamp out of order: %.6f s not newer than the last one (%.6f s): ignored",
                                name_.c_str(), sub_.getTopic().c_str(), t, odometry_->lastStamp());
        return;
      case OdometryUpdate::Invalid:
        ++stats_.malformed;
        stats_.last_malformed = "non-finite wheel angle or stamp";
        ROS_ERROR_THROTTLE_NAMED(5.0, name_, "%s: %s: non-finite wheel angle (%s=%f, %s=%f): ignored", name_.c_str(),
                                 sub_.getTopic().c_str(), left_joint_.c_str(), msg->position[li],
                                 right_joint_.c_str(), msg->position[ri]);
        return;
    }
    out = boost::make_shared<nav_msgs::Odometry>();
    fillOdometryMsg(*odometry_, msg->header.stamp, msg_config_, *out);
  }
  if (tf_)
  {
    geometry_msgs::TransformStamped tf;
    tf.header = out->header;
    tf.child_frame_id = out->child_frame_id;
    tf.transform.translation.x = out->pose.pose.position.x;
    tf.transform.translation.y = out->pose.pose.position.y;
    tf.transform.translation.z = 0.0;
    tf.transform.rotation = out->pose.pose.orientation;
    tf_->sendTransform(tf);
  }
  pub_.publish(out);
}

void OdometryRos::timerCb(const ros::TimerEvent&)
{
  if (odometry_)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = ros::Time::now().toSec();
    const bool stale = odometry_->initialized() && odometry_->isStale(now);
    if (stale && !stats_.stalled)
      ++stats_.stalls;
    else if (!stale && stats_.stalled)
      ROS_INFO_NAMED(name_, "%s: %s is back after a stall", name_.c_str(), sub_.getTopic().c_str());
    stats_.stalled = stale;
    if (stale)
      ROS_ERROR_THROTTLE_NAMED(5.0, name_, "%s: odometry stall: no usable %s for %.2f s (stale_timeout %.2f s): "
                                           "odometry is stale (%llu stalls so far)",
                               name_.c_str(), sub_.getTopic().c_str(), now - odometry_->lastStamp(),
                               odometry_->params().stale_timeout, static_cast<unsigned long long>(stats_.stalls));
  }
  if (force_diagnostics_.exchange(false))
    updater_.force_update();
  else
    updater_.update();
}

void OdometryRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  if (!param_error_.empty())
  {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters, not running: " + param_error_);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = ros::Time::now().toSec();
  const double window = stats_.window_start >= 0.0 ? now - stats_.window_start : 0.0;
  const double rate = window > 0.0 ? static_cast<double>(stats_.window_integrated) / window : 0.0;
  const int window_jumps = odometry_->jumps() - stats_.window_jumps_start;
  const bool stale = odometry_->isStale(now);

  if (stats_.received == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no message on " + sub_.getTopic() + " yet");
  else if (stats_.integrated == 0 && stats_.missing_joints > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "missing joints: " + stats_.last_missing);
  else if (stale)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "stale: no usable " + sub_.getTopic() + " for " +
                                                              std::to_string(now - odometry_->lastStamp()) + " s");
  else if (window_jumps > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::to_string(window_jumps) + " encoder jump(s): " +
                                                              odometry_->lastJump());
  else if (min_rate_ > 0.0 && window > 0.0 && rate < min_rate_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "rate " + std::to_string(rate) + " Hz below min_rate " +
                                                              std::to_string(min_rate_) + " Hz");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "integrating");

  stat.add("topic", sub_.getTopic());
  stat.add("joints", left_joint_ + ", " + right_joint_);
  stat.add("rate (Hz)", rate);
  stat.add("messages received", stats_.received);
  stat.add("readings integrated", stats_.integrated);
  stat.add("jumps", odometry_->jumps());
  stat.add("last jump", odometry_->lastJump());
  stat.add("out of order (ignored)", odometry_->outOfOrder());
  stat.add("time went backwards (reference reset)", stats_.restarts);
  stat.add("missing joints", stats_.missing_joints);
  stat.add("last missing joints", stats_.last_missing);
  stat.add("malformed", stats_.malformed + stats_.zero_stamp);
  stat.add("last malformed", stats_.last_malformed);
  stat.add("stale", stale);
  stat.add("stalls", stats_.stalls);
  stat.add("distance (m)", odometry_->distance());
  stat.add("rotation (rad)", odometry_->rotation());
  stat.add("x (m)", odometry_->pose().x);
  stat.add("y (m)", odometry_->pose().y);
  stat.add("yaw (rad)", odometry_->pose().yaw);

  stats_.window_start = now;
  stats_.window_integrated = 0;
  stats_.window_jumps_start = odometry_->jumps();
}

}  // namespace ceiling_lamp_nav
