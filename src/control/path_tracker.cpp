#include "ceiling_lamp_nav/control/unicycle_control.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ceiling_lamp_nav
{
namespace
{
constexpr double kCoincident = 1e-3;  // (m) closer points are the same place
constexpr double kSameYaw = 1e-3;     // (rad) coincident points differing more are a turn on the spot

double segmentLength(const PathPoint& a, const PathPoint& b) { return std::hypot(b.x - a.x, b.y - a.y); }

//! Braking from speed `v` to `cap` takes (v^2 - cap^2) / (2 decel): the speed allowed `ahead` m
//! before a place where the speed must be at most `cap`.
double brakingSpeed(double cap, double ahead, double decel)
{
  return std::sqrt(std::max(0.0, cap * cap + 2.0 * decel * std::max(0.0, ahead)));
}
}  // namespace

void PathTracker::setPath(const std::vector<PathPoint>& points)
{
  points_ = points;
  arc_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i)
    arc_[i] = arc_[i - 1] + segmentLength(points_[i - 1], points_[i]);
  progress_ = 0.0;
  leg_begin_ = 0;
  leg_end_ = findTurn(0);
}

double PathTracker::length() const { return arc_.empty() ? 0.0 : arc_.back(); }

//! The first turn on the spot from segment `from` on (as the index of the point before it), or
//! the last point when there is none.
std::size_t PathTracker::findTurn(std::size_t from) const
{
  for (std::size_t i = from; i + 1 < points_.size(); ++i)
    if (segmentLength(points_[i], points_[i + 1]) < kCoincident &&
        std::abs(wrapAngle(points_[i + 1].yaw - points_[i].yaw)) > kSameYaw)
      return i;
  return points_.empty() ? 0 : points_.size() - 1;
}

//! The pose at arc length s on the current leg (clamped to it); `segment` receives the segment.
Pose2d PathTracker::poseAt(double s, std::size_t* segment) const
{
  std::size_t seg = leg_begin_;
  for (std::size_t i = leg_begin_; i < leg_end_; ++i)
  {
    if (arc_[i + 1] - arc_[i] < kCoincident)
      continue;
    seg = i;
    if (arc_[i + 1] >= s)
      break;
  }
  if (segment)
    *segment = seg;
  const PathPoint& a = points_[seg];
  const PathPoint& b = points_[std::min(seg + 1, points_.size() - 1)];
  const double len = arc_[std::min(seg + 1, points_.size() - 1)] - arc_[seg];
  const double t = len > 0.0 ? std::clamp((s - arc_[seg]) / len, 0.0, 1.0) : 1.0;
  return Pose2d{ a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), wrapAngle(a.yaw + t * wrapAngle(b.yaw - a.yaw)) };
}

//! The robot's projection on the current leg, never behind the last one and at most
//! search_window_ ahead of it: sets progress_ and the cross-track distance.
void PathTracker::project(const Pose2d& robot, PathReference& ref)
{
  double best_d = std::numeric_limits<double>::infinity(), best_s = progress_;
  for (std::size_t i = leg_begin_; i < leg_end_; ++i)
  {
    const double len = arc_[i + 1] - arc_[i];
    if (arc_[i + 1] < progress_ || len < kCoincident)
      continue;
    if (arc_[i] > progress_ + search_window_)
      break;
    const PathPoint& a = points_[i];
    const PathPoint& b = points_[i + 1];
    const double t_min = std::max(0.0, (progress_ - arc_[i]) / len);
    const double t_raw = ((robot.x - a.x) * (b.x - a.x) + (robot.y - a.y) * (b.y - a.y)) / (len * len);
    const double t = std::clamp(t_raw, t_min, 1.0);
    const double d = std::hypot(robot.x - (a.x + t * (b.x - a.x)), robot.y - (a.y + t * (b.y - a.y)));
    if (d < best_d)
    {
      best_d = d;
      best_s = arc_[i] + t * len;
    }
  }
  progress_ = std::max(progress_, best_s);
  ref.cross_track = std::isfinite(best_d) ? best_d : 0.0;
}

//! At a turn on the spot: true (and `ref` the turn) while the robot still has to turn; false
//! when there is no turn here or it is done (the next leg is then the current one).
bool PathTracker::turnPending(const Pose2d& robot, PathReference& ref)
{
  while (leg_end_ + 1 < points_.size() && progress_ >= arc_[leg_end_] - turn_position_tolerance_)
  {
    const PathPoint& after = points_[leg_end_ + 1];
    if (std::abs(wrapAngle(after.yaw - robot.yaw)) > turn_yaw_tolerance_)
    {
      ref.pose = Pose2d{ after.x, after.y, after.yaw };
      ref.v = ref.w = 0.0;
      ref.remaining = length() - arc_[leg_end_];
      ref.cross_track = std::hypot(robot.x - after.x, robot.y - after.y);
      ref.turn_in_place = true;
      return true;
    }
    leg_begin_ = leg_end_ + 1;
    leg_end_ = findTurn(leg_begin_);
    progress_ = std::max(progress_, arc_[leg_begin_]);
  }
  return false;
}

//! The reference speed at s (on `segment`): the points' speeds and the curvature limit there
//! and braked for ahead, the stop at the leg's end, the speed limit.
double PathTracker::shapedSpeed(double s, std::size_t segment, const VelocityLimits& limits) const
{
  const double decel = std::max(limits.max_decel, 0.0);
  const double stop_at = arc_[leg_end_];
  double v = std::min(limits.max_v, brakingSpeed(0.0, stop_at - s, decel));
  const double reach = v * v / (2.0 * std::max(decel, 1e-9));  // beyond this nothing can lower v
  for (std::size_t i = segment; i < leg_end_ && arc_[i] - s <= reach; ++i)
  {
    const double len = arc_[i + 1] - arc_[i];
    if (len < kCoincident)
      continue;
    const double kappa = std::abs(wrapAngle(points_[i + 1].yaw - points_[i].yaw)) / len;
    double cap = std::min(points_[i].speed, points_[i + 1].speed);
    if (kappa > 0.0)
      cap = std::min(cap, limits.max_w / kappa);
    if (i == segment)  // on the reference's segment: its speeds interpolated, not their minimum
    {
      const double t = std::clamp((s - arc_[i]) / len, 0.0, 1.0);
      const double here = points_[i].speed + t * (points_[i + 1].speed - points_[i].speed);
      v = std::min(v, kappa > 0.0 ? std::min(here, limits.max_w / kappa) : here);
      v = std::min(v, brakingSpeed(points_[i + 1].speed, arc_[i + 1] - s, decel));
    }
    else
      v = std::min(v, brakingSpeed(cap, arc_[i] - s, decel));
  }
  return std::max(v, 0.0);
}

PathReference PathTracker::reference(const Pose2d& robot, const VelocityLimits& limits, double lookahead)
{
  PathReference ref;
  ref.pose = points_.empty() ? robot : Pose2d{ points_.back().x, points_.back().y, points_.back().yaw };
  if (empty())
    return ref;
  project(robot, ref);
  if (turnPending(robot, ref))
    return ref;
  project(robot, ref);  // a turn just done: onto the new leg
  const double s_ref = std::min(progress_ + std::max(lookahead, 0.0), arc_[leg_end_]);
  std::size_t segment = leg_begin_;
  ref.pose = poseAt(s_ref, &segment);
  ref.v = shapedSpeed(s_ref, segment, limits);
  const std::size_t next = std::min(segment + 1, points_.size() - 1);
  const double len = arc_[next] - arc_[segment];
  const double kappa = len >= kCoincident ? wrapAngle(points_[next].yaw - points_[segment].yaw) / len : 0.0;
  ref.w = ref.v * kappa;
  ref.remaining = length() - s_ref;
  return ref;
}

}  // namespace ceiling_lamp_nav
