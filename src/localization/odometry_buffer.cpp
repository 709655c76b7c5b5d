#include "ceiling_lamp_nav/localization/odometry_buffer.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

bool OdometryBuffer::add(double t, const Pose2d& pose)
{
  if (!std::isfinite(t) || !std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw))
    return false;
  if (!buf_.empty())
  {
    if (t < buf_.back().t)
      return false;
    if (t == buf_.back().t)
    {
      buf_.back().pose = pose;
      return true;
    }
  }
  buf_.push_back({ t, pose });
  while (buf_.size() > 2 && buf_.front().t < t - history_)
    buf_.pop_front();
  return true;
}

std::optional<Pose2d> OdometryBuffer::at(double t, double max_extrapolation) const
{
  if (buf_.empty() || !std::isfinite(t))
    return std::nullopt;
  if (t >= buf_.back().t)
  {
    const double ahead = t - buf_.back().t;
    if (ahead > max_extrapolation + 1e-9)  // tolerance: t may be newest + max_extrapolation itself
      return std::nullopt;
    if (ahead == 0.0 || buf_.size() < 2)
      return buf_.back().pose;
    // Constant body-frame velocity of the last step (first order; the horizon is short).
    const StampedPose& a = buf_[buf_.size() - 2];
    const StampedPose& b = buf_.back();
    const Pose2d step = relativePose(a.pose, b.pose);
    const double f = ahead / (b.t - a.t);
    return composePose(b.pose, Pose2d{ f * step.x, f * step.y, f * step.yaw });
  }
  if (t <= buf_.front().t)
  {
    if (buf_.front().t - t <= max_extrapolation)
      return buf_.front().pose;
    return std::nullopt;
  }
  auto it = std::lower_bound(buf_.begin(), buf_.end(), t,
                             [](const StampedPose& p, double tt) { return p.t < tt; });
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double f = (t - a.t) / (b.t - a.t);
  return Pose2d{ a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
                 wrapAngle(a.pose.yaw + f * wrapAngle(b.pose.yaw - a.pose.yaw)) };
}

std::vector<StampedPose> OdometryBuffer::stepsBetween(double t0, double t1, double max_extrapolation, bool hold) const
{
  std::vector<StampedPose> out;
  auto end = at(t1, max_extrapolation);
  if (!end && hold && !buf_.empty() && t1 > buf_.back().t)
    end = at(buf_.back().t + max_extrapolation, max_extrapolation);
  if (!end)
    return out;
  for (const auto& p : buf_)
    if (p.t > t0 && p.t < t1)
      out.push_back(p);
  out.push_back({ t1, *end });
  return out;
}

}  // namespace ceiling_lamp_nav
