#include "ceiling_lamp_nav/bag/run_collector.h"

#include "ceiling_lamp_nav/bag/bag_trajectories.h"

#include <cmath>
#include <utility>

namespace ceiling_lamp_nav
{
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
    vision_.push_back(fromLampArray(*msg));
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
    data_.lamps.push_back(fromLampArray(*msg));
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
    data_.estimate.push_back(fromPoseWithCovarianceStamped(*msg));
    ++counts_.poses;
    hook = pose_hook_;
  }
  if (hook)
    hook(*msg);
}

void RunCollector::truthPoseCb(const geometry_msgs::PoseStamped::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  data_.truth.push_back(fromPoseStamped(*msg));
  ++counts_.truth_poses;
}

void RunCollector::truthLampsCb(const LampArray::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  data_.truth_lamps.push_back(fromLampArray(*msg));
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
    const char* names[] = { "OK", "DEGRADED", "LOST" };
    data_.states.push_back(StampedState{ msg->header.stamp.toSec(), msg->state < 3 ? names[msg->state] : "?" });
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
