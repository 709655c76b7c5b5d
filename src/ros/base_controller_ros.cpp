// The base controller: navigate/reference -> cmd_vel at a fixed rate, through the safety
// supervisor and the limits. The control laws are the ROS-free core (control/).
#include "ceiling_lamp_nav/ros/base_controller_ros.h"

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/ros/param_reader.h"

#include <geometry_msgs/Twist.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{

const double kHoldPublishTime = 1.0;  // s of zero commands after a goal ends

bool finitePose(const geometry_msgs::Pose2D& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

//! Empty when the reference is usable, else what is wrong with it.
std::string checkReference(const BaseReference& r)
{
  if (r.mode > BaseReference::APPROACH)
    return "unknown mode " + std::to_string(r.mode);
  if (r.path.size() != r.speed.size())
    return "path has " + std::to_string(r.path.size()) + " poses but speed " + std::to_string(r.speed.size()) + " values";
  for (std::size_t i = 0; i < r.path.size(); ++i)
    if (!finitePose(r.path[i]) || !std::isfinite(r.speed[i]) || r.speed[i] < 0.0)
      return "path[" + std::to_string(i) + "] is not finite or has a negative speed";
  if (!finitePose(r.goal) || !std::isfinite(r.speed_limit) || r.speed_limit < 0.0)
    return "goal or speed_limit is not finite (or the limit is negative)";
  if (r.mode == BaseReference::TRACK && r.path.size() < 2)
    return "TRACK with fewer than 2 path poses";
  return "";
}

bool samePath(const BaseReference& a, const BaseReference& b)
{
  if (a.mode != b.mode || a.path.size() != b.path.size() || a.goal.x != b.goal.x || a.goal.y != b.goal.y ||
      a.goal.theta != b.goal.theta)
    return false;
  for (std::size_t i = 0; i < a.path.size(); ++i)
    if (a.path[i].x != b.path[i].x || a.path[i].y != b.path[i].y || a.path[i].theta != b.path[i].theta ||
        a.speed[i] != b.speed[i])
      return false;
  return true;
}

VelocityLimits scaled(VelocityLimits l, double factor, double speed_limit)
{
  l.max_v = std::min(l.max_v, speed_limit) * factor;
  l.max_reverse_v = std::min(l.max_reverse_v, speed_limit) * factor;
  l.max_w *= factor > 0.0 ? std::max(factor, 0.25) : 0.0;
  return l;
}

}  // namespace

BaseControllerRos::BaseControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), updater_(nh, pnh, name)
{
  std::vector<std::string> warnings;
  errors_ = readParams(pnh_, navigationParamTable(), params_, &warnings);
  for (const auto& w : warnings)
    ROS_WARN_STREAM("[" << name_ << "] " << w);
  updater_.setHardwareID("ceiling_lamp_nav base controller");
  updater_.add("base controller", this, &BaseControllerRos::diagnose);
  if (!errors_.empty())
  {
    for (const auto& e : errors_)
      ROS_ERROR_STREAM("[" << name_ << "] " << e);
    ROS_ERROR_STREAM("[" << name_ << "] invalid parameters: the base controller publishes no cmd_vel");
    return;
  }
  limiter_.setLimits(params_.limits);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 5);
  status_pub_ = nh_.advertise<BaseControllerStatus>("base_controller/status", 5);
  ref_sub_ = nh_.subscribe("navigate/reference", 5, &BaseControllerRos::referenceCb, this);
  odom_sub_ = nh_.subscribe("odom", 20, &BaseControllerRos::odomCb, this);
  status_sub_ = nh_.subscribe("localization/status", 5, &BaseControllerRos::statusCb, this);
  estop_sub_ = nh_.subscribe("emergency_stop", 5, &BaseControllerRos::emergencyStopCb, this);
  timer_ = nh_.createTimer(ros::Duration(1.0 / params_.controller_rate), &BaseControllerRos::timerCb, this);
  ROS_INFO_STREAM("[" << name_ << "] cmd_vel at " << params_.controller_rate << " Hz, limits " << params_.limits.max_v
                      << " m/s, " << params_.limits.max_w << " rad/s, " << params_.limits.max_accel << " m/s^2");
}

void BaseControllerRos::referenceCb(const BaseReferenceConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string bad = checkReference(*msg);
  if (!bad.empty())
  {
    ++stats_.bad_references;
    stats_.last_bad_reference = bad;
    ROS_ERROR_STREAM_THROTTLE(2.0, "[" << name_ << "] navigate/reference refused: " << bad);
    return;
  }
  const bool changed = !have_reference_ || !samePath(reference_, *msg);
  const bool new_goal = !have_reference_ || reference_.goal.x != msg->goal.x || reference_.goal.y != msg->goal.y ||
                        reference_.goal.theta != msg->goal.theta || reference_.mode == BaseReference::HOLD;
  reference_ = *msg;
  have_reference_ = true;
  reference_time_ = ros::Time::now().toSec();
  if (msg->mode == BaseReference::HOLD || new_goal)
    arrived_ = false;
  if (changed && msg->mode == BaseReference::TRACK)
  {
    std::vector<PathPoint> points(msg->path.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      points[i] = PathPoint{ msg->path[i].x, msg->path[i].y, msg->path[i].theta, msg->speed[i] };
    tracker_.setPath(points);
  }
}

void BaseControllerRos::odomCb(const nav_msgs::OdometryConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  odom_time_ = msg->header.stamp.isZero() ? ros::Time::now().toSec() : msg->header.stamp.toSec();
  odom_v_ = msg->twist.twist.linear.x;
  odom_w_ = msg->twist.twist.angular.z;
}

void BaseControllerRos::statusCb(const LocalizationStatusConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  status_time_ = ros::Time::now().toSec();
  status_stamp_ = msg->header.stamp.toSec();
  loc_state_ = msg->state <= LocalizationStatus::LOST ? static_cast<LocState>(msg->state) : LocState::Unknown;
}

void BaseControllerRos::emergencyStopCb(const std_msgs::BoolConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg->data != estop_)
    ROS_WARN_STREAM("[" << name_ << "] emergency stop " << (msg->data ? "ENGAGED: stopping" : "released"));
  estop_ = msg->data;
}

std::optional<Pose2d> BaseControllerRos::robotPose()
{
  try
  {
    const geometry_msgs::TransformStamped t =
        tf_buffer_.lookupTransform(params_.map_frame, params_.base_frame, ros::Time(0));
    return Pose2d{ t.transform.translation.x, t.transform.translation.y, tf2::getYaw(t.transform.rotation) };
  }
  catch (const tf2::TransformException& e)
  {
    ++stats_.tf_failures;
    stats_.last_tf_error = e.what();
    return std::nullopt;
  }
}

bool BaseControllerRos::confirmArrival(const std::optional<Pose2d>& robot, double now)
{
  // Arrived only on an estimate from an image taken after the robot stopped: the last turn or
  // metres may have been dead-reckoned, and the first image after them may move the estimate.
  if (stopped_since_ < 0.0)
    stopped_since_ = now;
  if (!(status_stamp_ > stopped_since_))
    return false;
  const std::optional<Pose2d> pose = robot ? robot : robotPose();
  if (pose && atGoal(*pose))
    return true;
  if (pose)
    ROS_INFO_STREAM("[" << name_ << "] the estimate from an image after stopping is "
                        << std::hypot(reference_.goal.x - pose->x, reference_.goal.y - pose->y) * 1000.0 << " mm, "
                        << std::fabs(wrapAngle(reference_.goal.theta - pose->yaw)) * 180.0 / M_PI
                        << " deg from the goal: approaching again");
  arrived_ = false;
  stopped_since_ = -1.0;
  return false;
}

bool BaseControllerRos::atGoal(const Pose2d& robot) const
{
  const double d = std::hypot(reference_.goal.x - robot.x, reference_.goal.y - robot.y);
  const double dyaw = std::fabs(wrapAngle(reference_.goal.theta - robot.yaw));
  return d <= reference_.position_tolerance && dyaw <= reference_.yaw_tolerance;
}

UnicycleCommand BaseControllerRos::lawCommand(const Pose2d& robot, BaseControllerStatus& status)
{
  const Pose2d goal{ reference_.goal.x, reference_.goal.y, reference_.goal.theta };
  if (reference_.mode == BaseReference::APPROACH)
  {
    status.state = BaseControllerStatus::APPROACHING;
    status.distance_to_go = std::hypot(goal.x - robot.x, goal.y - robot.y);
    if (arrived_ || atGoal(robot))
    {
      arrived_ = true;
      return UnicycleCommand();
    }
    return postureControl(robot, goal, params_.posture);
  }
  status.state = BaseControllerStatus::TRACKING;
  if (tracker_.empty())
    return UnicycleCommand();
  // no lookahead: Kanayama's v_r + kx e_x would exceed the point speeds (the lamp speed limit)
  const PathReference ref = tracker_.reference(robot, limiter_.limits(), 0.0);
  status.distance_to_go = ref.remaining;
  if (ref.turn_in_place)
  {
    const double e = wrapAngle(ref.pose.yaw - robot.yaw);
    return UnicycleCommand{ 0.0, params_.posture.yaw_gain * e };
  }
  return trackingControl(robot, ref.pose, ref.v, ref.w, params_.tracking);
}

void BaseControllerRos::timerCb(const ros::TimerEvent&)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tick();
  }
  updater_.update();
}

void BaseControllerRos::tick()
{
  const ros::Time stamp = ros::Time::now();
  const double now = stamp.toSec();
  const double dt = last_tick_ < 0.0 ? 1.0 / params_.controller_rate : now - last_tick_;
  last_tick_ = now;

  SupervisorInputs in;
  in.now = now;
  in.last_reference = reference_time_;
  in.last_odom = odom_time_;
  in.last_localization = status_time_;
  in.localization = loc_state_;
  in.emergency_stop = estop_;
  in.goal_active = have_reference_ && reference_.mode != BaseReference::HOLD && !arrived_;
  SupervisorDecision d = supervise(in, params_.supervisor);

  BaseControllerStatus status;
  status.state = BaseControllerStatus::HOLDING;
  std::optional<Pose2d> robot;
  if (!d.stop)
  {
    robot = robotPose();
    if (!robot)
    {
      d.stop = true;
      d.reason = StopReason::LocalizationStale;
      d.speed_factor = 0.0;
      d.message = "no transform " + params_.map_frame + " -> " + params_.base_frame + ": " + stats_.last_tf_error;
    }
  }
  UnicycleCommand desired;
  if (!d.stop)
  {
    limiter_.setLimits(scaled(params_.limits, d.speed_factor, reference_.speed_limit));
    desired = lawCommand(*robot, status);
  }
  else
  {
    limiter_.setLimits(params_.limits);  // the smooth stop uses the full deceleration
    if (in.goal_active)
      status.state = BaseControllerStatus::STOPPING;
  }
  status.reason = d.reason == StopReason::None ? "" : toString(d.reason);
  status.message = d.message;
  status.speed_factor = d.speed_factor;
  const std::string stop_reason = d.stop && d.reason != StopReason::Idle ? toString(d.reason) : "";
  if (!stop_reason.empty() && stop_reason != last_stop_logged_)
  {
    ++stats_.stops;
    ROS_WARN_STREAM("[" << name_ << "] stopping: " << d.message);
  }
  else if (stop_reason.empty() && !last_stop_logged_.empty())
    ROS_INFO_STREAM("[" << name_ << "] " << last_stop_logged_ << " over: driving again");
  last_stop_logged_ = stop_reason;
  last_decision_ = d;
  const UnicycleCommand cmd = limiter_.apply(desired, dt);
  if (in.goal_active)
    holding_since_ = -1.0;
  else if (holding_since_ < 0.0)
    holding_since_ = now;
  const bool stopped = std::fabs(odom_v_) < params_.stopped_speed && std::fabs(odom_w_) < 0.01 &&
                       std::fabs(cmd.v) < 1e-9 && std::fabs(cmd.w) < 1e-9;
  status.at_goal = arrived_ && stopped && confirmArrival(robot, now);
  if (!arrived_ || !stopped)
    stopped_since_ = -1.0;
  if (arrived_)
    status.state = status.at_goal ? BaseControllerStatus::HOLDING : BaseControllerStatus::APPROACHING;
  const bool publish_cmd = in.goal_active || arrived_ || std::fabs(cmd.v) > 0.0 || std::fabs(cmd.w) > 0.0 ||
                           (holding_since_ >= 0.0 && now - holding_since_ < kHoldPublishTime);
  if (publish_cmd)
    publish(cmd);
  status.header.stamp = stamp;
  status.linear = cmd.v;
  status.angular = cmd.w;
  status_pub_.publish(status);
}

void BaseControllerRos::publish(const UnicycleCommand& cmd)
{
  geometry_msgs::Twist t;
  t.linear.x = cmd.v;
  t.angular.z = cmd.w;
  cmd_pub_.publish(t);
  ++stats_.commands;
  stats_.max_v = std::max(stats_.max_v, std::fabs(cmd.v));
  stats_.max_w = std::max(stats_.max_w, std::fabs(cmd.w));
}

void BaseControllerRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!errors_.empty())
  {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: " + errors_.front());
    return;
  }
  const SupervisorDecision& d = last_decision_;
  if (d.stop && d.reason != StopReason::Idle)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::string("stopped: ") + toString(d.reason) + ": " + d.message);
  else if (d.speed_factor < 1.0 && !d.stop)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "slowed: localization DEGRADED");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, d.stop ? "holding" : "driving");
  stat.add("stop reason", toString(d.reason));
  stat.add("commands sent", stats_.commands);
  stat.add("stops", stats_.stops);
  stat.add("max |v| sent (m/s)", stats_.max_v);
  stat.add("max |w| sent (rad/s)", stats_.max_w);
  stat.add("tf failures", stats_.tf_failures);
  stat.add("references refused", stats_.bad_references);
  if (!stats_.last_bad_reference.empty())
    stat.add("last refused reference", stats_.last_bad_reference);
}

}  // namespace ceiling_lamp_nav
