#include "ceiling_lamp_nav/control/unicycle_control.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{
namespace
{
//! sin(a) / a, 1 at a = 0.
double sinc(double a) { return std::abs(a) < 1e-9 ? 1.0 : std::sin(a) / a; }

//! Moves `last` toward `desired` by at most `up` * dt when the magnitude grows (same sign) and
//! `down` * dt when it shrinks; a sign change first stops at 0 (the next call speeds up again).
double rateLimit(double last, double desired, double up, double down, double dt)
{
  const bool speeding_up = (last >= 0.0 && desired >= last) || (last <= 0.0 && desired <= last);
  if (speeding_up)
    return last + std::clamp(desired - last, -up * dt, up * dt);
  const double stepped = last + std::clamp(desired - last, -down * dt, down * dt);
  return (last > 0.0 && stepped < 0.0) || (last < 0.0 && stepped > 0.0) ? 0.0 : stepped;
}

}  // namespace

UnicycleCommand trackingControl(const Pose2d& robot, const Pose2d& reference, double v_ref, double w_ref,
                                const TrackingGains& gains)
{
  // Kanayama et al. 1990: the reference posture in the robot frame.
  const Pose2d e = relativePose(robot, reference);
  UnicycleCommand cmd;
  cmd.v = v_ref * std::cos(e.yaw) + gains.kx * e.x;
  cmd.w = w_ref + v_ref * (gains.ky * e.y + gains.kth * std::sin(e.yaw));
  return cmd;
}

UnicycleCommand postureControl(const Pose2d& robot, const Pose2d& goal, const PostureGains& gains)
{
  // Aicardi et al. 1995: the robot in the goal frame, in polar coordinates of the vector from
  // the robot to the goal: rho its length, theta its direction, alpha that direction seen from
  // the robot's heading.
  const Pose2d r = relativePose(goal, robot);
  const double rho = std::hypot(r.x, r.y);
  UnicycleCommand cmd;
  if (rho < gains.rho_done)
  {
    cmd.w = gains.yaw_gain * wrapAngle(-r.yaw);  // position reached: turn to the goal's heading
    return cmd;
  }
  const double theta = std::atan2(-r.y, -r.x);
  const double alpha = wrapAngle(theta - r.yaw);
  const double ca = std::cos(alpha);
  cmd.v = gains.gamma * ca * rho;
  cmd.w = gains.k * alpha + gains.gamma * ca * sinc(alpha) * (alpha + gains.h * theta);
  return cmd;
}

UnicycleCommand CommandLimiter::apply(const UnicycleCommand& desired, double dt)
{
  const VelocityLimits& l = limits_;
  if (!(dt > 0.0))
    return last_;
  // A non-finite request (a broken pose) is a request to stop, smoothly like any other.
  const double want_v = std::isfinite(desired.v) ? std::clamp(desired.v, -l.max_reverse_v, l.max_v) : 0.0;
  const double want_w = std::isfinite(desired.w) ? std::clamp(desired.w, -l.max_w, l.max_w) : 0.0;
  // The result lies between the last command and the wanted one, so it is within the limits
  // whenever the last one was; after the limits were lowered it comes down at the deceleration.
  UnicycleCommand out;
  out.v = rateLimit(last_.v, want_v, l.max_accel, l.max_decel, dt);
  out.w = rateLimit(last_.w, want_w, l.max_w_accel, l.max_w_accel, dt);
  last_ = out;
  return out;
}

}  // namespace ceiling_lamp_nav
