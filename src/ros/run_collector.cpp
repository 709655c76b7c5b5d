#include "ceiling_lamp_nav/ros/run_collector.h"

#include <cmath>
#include <utility>

namespace ceiling_lamp_nav
{
double yawFromQuaternion(double x, double y, double z, double w)
{
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

StampedPose2d toStampedPose2d(const geometry_msgs::PoseWithCovarianceStamped& msg)
{
  StampedPose2d p;
  p.t = msg.header.stamp.toSec();
  const auto& pose = msg.pose.pose;
  p.x = pose.position.x;
  p.y = pose.position.y;
  p.yaw = yawFromQuaternion(pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w);
  const int idx[3] = {0, 1, 5};  // x, y, rotation about z in the 6x6 row-major covariance
  bool any = false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
    {
      p.covariance(r, c) = msg.pose.covariance[static_cast<std::size_t>(idx[r] * 6 + idx[c])];
      any = any || p.covariance(r, c) != 0.0;
    }
  p.has_covariance = any;
  return p;
}

StampedPose2d toStampedPose2d(const geometry_msgs::PoseStamped& msg)
{
  StampedPose2d p;
  p.t = msg.header.stamp.toSec();
  p.x = msg.pose.position.x;
  p.y = msg.pose.position.y;
  p.yaw = yawFromQuaternion(msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
                            msg.pose.orientation.w);
  return p;
}

ImageLamps toImageLamps(const LampArray& msg)
{
  ImageLamps out;
  out.t = msg.header.stamp.toSec();
  out.lamps.reserve(msg.lamps.size());
  for (const auto& l : msg.lamps)
  {
    ImageLamp lamp;
    lamp.id = l.id;
    lamp.u = l.u;
    lamp.v = l.v;
    out.lamps.push_back(lamp);
  }
  return out;
}

RunCollector::RunCollector(ros::NodeHandle nh) : nh_(std::move(nh))
{
  const auto hints = ros::TransportHints().tcpNoDelay();
  subs_.push_back(nh_.subscribe("vision/lamps", 100, &RunCollector::visionCb, this, hints));
  subs_.push_back(nh_.subscribe("lamps", 100, &RunCollector::lampsCb, this, hints));
  subs_.push_back(nh_.subscribe("localization/pose", 100, &RunCollector::poseCb, this, hints));
  subs_.push_back(nh_.subscribe("localization/status", 100, &RunCollector::statusCb, this, hints));
  subs_.push_back(nh_.subscribe("ground_truth/pose", 1000, &RunCollector::truthPoseCb, this, hints));
  subs_.push_back(nh_.subscribe("ground_truth/lamps", 100, &RunCollector::truthLampsCb, this, hints));
}

void RunCollector::setVisionHook(VisionHook hook)
{
  std::lock_guard<std::mutex> lock(mutex_);
  vision_hook_ = std::move(hook);
}

void RunCollector::setLampsHook(VisionHook hook)
{
  std::lock_guard<std::mutex> lock(mutex_);
  lamps_hook_ = std::move(hook);
}

void RunCollector::setPoseHook(PoseHook hook)
{
  std::lock_guard<std::mutex> lock(mutex_);
  pose_hook_ = std::move(hook);
}

void RunCollector::setStatusHook(StatusHook hook)
{
  std::lock_guard<std::mutex> lock(mutex_);
  status_hook_ = std::move(hook);
}

void RunCollector::visionCb(const LampArray::ConstPtr& msg)
{
  VisionHook hook;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    vision_.push_back(toImageLamps(*msg));
    ++counts_.vision_lamps;
    counts_.detections += msg->lamps.size();
    hook = vision_hook_;
  }
  if (hook)
    hook(*msg);
}

void RunCollector::lampsCb(const LampArray::ConstPtr& msg)
{
  VisionHook hook;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    data_.lamps.push_back(toImageLamps(*msg));
    ++counts_.lamps_msgs;
    for (const auto& l : msg->lamps)
      counts_.identified += l.id.empty() ? 0 : 1;
    hook = lamps_hook_;
  }
  if (hook)
    hook(*msg);
}

void RunCollector::poseCb(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg)
{
  PoseHook hook;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    data_.estimate.push_back(toStampedPose2d(*msg));
    ++counts_.poses;
    hook = pose_hook_;
  }
  if (hook)
    hook(*msg);
}

void RunCollector::truthPoseCb(const geometry_msgs::PoseStamped::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  data_.truth.push_back(toStampedPose2d(*msg));
  ++counts_.truth_poses;
}

void RunCollector::truthLampsCb(const LampArray::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  data_.truth_lamps.push_back(toImageLamps(*msg));
  ++counts_.truth_lamps_msgs;
}

void RunCollector::statusCb(const LocalizationStatus::ConstPtr& msg)
{
  StatusHook hook;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.status_msgs;
    counts_.last_state = msg->state;
    counts_.last_reason = msg->reason;
    hook = status_hook_;
  }
  if (hook)
    hook(*msg);
}

RunData RunCollector::runData() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return data_;
}

std::vector<ImageLamps> RunCollector::visionLamps() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return vision_;
}

RunCollector::Counts RunCollector::counts() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

bool RunCollector::truthAt(double t, StampedPose2d& out) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  // truth arrives in time order; interpolatePose needs it sorted, which it is
  return interpolatePose(data_.truth, t, 0.5, out);
}

}  // namespace ceiling_lamp_nav
