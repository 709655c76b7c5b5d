#include "ceiling_lamp_nav/sim/path_follower.h"

#include "ceiling_lamp_nav/sim/base_model.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{

//! Turn in place toward a heading error `err` (rad): at most `max_rate` (rad/s), slowing down so as
//! to stop on the target, never below the creep rate.
BaseCommand turnInPlace(double err, double max_rate, const FollowerParams& params)
{
  double rate = std::min(
      { max_rate, params.heading_gain * std::abs(err), std::sqrt(2.0 * params.angular_decel * std::abs(err)) });
  rate = std::max(rate, params.min_rate);
  return { 0.0, std::copysign(rate, err) };
}

}  // namespace

PathFollower::PathFollower(std::vector<PathSegment> path, const FollowerParams& params)
  : path_(std::move(path)), params_(params)
{
}

void PathFollower::begin(double t, const Pose2d& pose)
{
  started_ = true;
  start_t_ = t;
  turning_first_ = false;
  const PathSegment& seg = path_[index_];
  if (seg.kind == PathSegment::Kind::Turn)
    turn_target_ = wrapAngle(seg.relative ? pose.yaw + seg.yaw : seg.yaw);
  if (seg.kind == PathSegment::Kind::Waypoint)
  {
    // Follow the line from the previous waypoint (the intended corridor line), not from wherever
    // the base happens to be, so that small errors do not accumulate from hop to hop.
    start_x_ = pose.x;
    start_y_ = pose.y;
    for (size_t i = index_; i-- > 0;)
    {
      if (path_[i].kind == PathSegment::Kind::Waypoint)
      {
        start_x_ = path_[i].x;
        start_y_ = path_[i].y;
        break;
      }
    }
    if (std::hypot(seg.x - start_x_, seg.y - start_y_) < 1e-6)
    {
      start_x_ = pose.x;
      start_y_ = pose.y;
    }
    const double alpha = wrapAngle(std::atan2(seg.y - pose.y, seg.x - pose.x) - pose.yaw);
    turning_first_ = std::abs(alpha) > params_.turn_in_place_threshold;
  }
}

bool PathFollower::stopsAtEnd(size_t i) const
{
  const size_t next = i + 1;
  if (next >= path_.size() || path_[next].kind != PathSegment::Kind::Waypoint)
    return true;
  const PathSegment& a = path_[i];
  const PathSegment& b = path_[next];
  if (std::hypot(b.x - a.x, b.y - a.y) < 1e-6)
    return true;
  const double heading_in = std::atan2(a.y - start_y_, a.x - start_x_);
  const double heading_out = std::atan2(b.y - a.y, b.x - a.x);
  return std::abs(wrapAngle(heading_out - heading_in)) > params_.pass_through_angle;
}

BaseCommand PathFollower::update(double t, const Pose2d& pose)
{
  // A finished segment hands over within the same call, so no control tick is lost; the bound
  // only guards against a degenerate path of zero-length segments.
  for (size_t guard = 0; guard <= path_.size(); ++guard)
  {
    if (done())
      return {};
    if (!started_)
      begin(t, pose);
    const PathSegment& seg = path_[index_];
    auto next = [this]() {
      ++index_;
      started_ = false;
    };

    if (seg.kind == PathSegment::Kind::Pause)
    {
      if (t - start_t_ >= seg.duration)
      {
        next();
        continue;
      }
      return {};
    }

    if (seg.kind == PathSegment::Kind::Turn)
    {
      const double err = wrapAngle(turn_target_ - pose.yaw);
      if (std::abs(err) < params_.yaw_tolerance)
      {
        next();
        continue;
      }
      return turnInPlace(err, seg.rate, params_);
    }

    // Waypoint.
    const double dx = seg.x - start_x_, dy = seg.y - start_y_;
    const double len = std::hypot(dx, dy);
    const double dist = std::hypot(seg.x - pose.x, seg.y - pose.y);
    if (len < 1e-6 || dist < params_.position_tolerance)
    {
      next();
      continue;
    }
    const double ux = dx / len, uy = dy / len;
    const double along = (pose.x - start_x_) * ux + (pose.y - start_y_) * uy;
    const double remaining = len - along;
    const bool stop = stopsAtEnd(index_);
    if (remaining <= 0.0 && (!stop || dist < 5.0 * params_.position_tolerance))
    {
      // Passed the waypoint's perpendicular: a pass-through waypoint hands over; a stop that
      // overshot slightly is accepted rather than turning back for millimetres.
      next();
      continue;
    }
    const double carrot = along + params_.lookahead;
    const double cx = start_x_ + ux * carrot, cy = start_y_ + uy * carrot;
    // Close to a stop the carrot is the waypoint itself (no line beyond it to aim at).
    const bool aim_at_point = stop && remaining < params_.lookahead;
    const double tx = aim_at_point ? seg.x : cx, ty = aim_at_point ? seg.y : cy;
    const double alpha = wrapAngle(std::atan2(ty - pose.y, tx - pose.x) - pose.yaw);

    if (std::abs(alpha) > 2.0 * params_.turn_in_place_threshold && dist > 5.0 * params_.position_tolerance)
      turning_first_ = true;
    if (turning_first_)
    {
      if (std::abs(alpha) < 0.02)
        turning_first_ = false;
      else
        return turnInPlace(alpha, params_.max_angular_speed, params_);
    }
    double v = seg.speed;
    if (stop)
      v = std::min(v, std::max(params_.min_speed, std::sqrt(2.0 * params_.linear_decel * std::max(remaining, 0.0))));
    v *= std::max(0.0, std::cos(alpha));
    const double w = std::clamp(params_.heading_gain * alpha, -params_.max_angular_speed, params_.max_angular_speed);
    return { v, w };
  }
  return {};
}

}  // namespace ceiling_lamp_nav
