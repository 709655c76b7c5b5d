#include "ceiling_lamp_nav/control/wheel_odometry.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{
namespace
{
void checkParam(std::ostringstream& out, const char* name, double value, bool ok, const char* rule)
{
  if (std::isfinite(value) && ok)
    return;
  if (out.tellp() > 0)
    out << "; ";
  out << name << ": must be " << rule << ", got " << value;
}
}  // namespace

std::string validateWheelOdometryParams(const WheelOdometryParams& p)
{
  std::ostringstream out;
  checkParam(out, "wheel_radius_left", p.wheel_radius_left, p.wheel_radius_left > 0.0, "> 0 (m)");
  checkParam(out, "wheel_radius_right", p.wheel_radius_right, p.wheel_radius_right > 0.0, "> 0 (m)");
  checkParam(out, "wheel_base", p.wheel_base, p.wheel_base > 0.0, "> 0 (m)");
  checkParam(out, "encoder_wrap", p.encoder_wrap, p.encoder_wrap >= 0.0, ">= 0 (rad, 0 = no wrap)");
  checkParam(out, "max_wheel_speed", p.max_wheel_speed, p.max_wheel_speed > 0.0, "> 0 (rad/s)");
  checkParam(out, "stale_timeout", p.stale_timeout, p.stale_timeout > 0.0, "> 0 (s)");
  checkParam(out, "k_distance", p.k_distance, p.k_distance >= 0.0, ">= 0");
  checkParam(out, "k_rotation", p.k_rotation, p.k_rotation >= 0.0, ">= 0");
  checkParam(out, "k_rot_per_m", p.k_rot_per_m, p.k_rot_per_m >= 0.0, ">= 0");
  return out.str();
}

const char* toString(OdometryUpdate update)
{
  switch (update)
  {
    case OdometryUpdate::Initialized:
      return "Initialized";
    case OdometryUpdate::Integrated:
      return "Integrated";
    case OdometryUpdate::Jump:
      return "Jump";
    case OdometryUpdate::OutOfOrder:
      return "OutOfOrder";
    case OdometryUpdate::Invalid:
      return "Invalid";
  }
  return "unknown";
}

WheelOdometry::WheelOdometry(const WheelOdometryParams& params) : params_(params)
{
  const std::string problems = validateWheelOdometryParams(params);
  if (!problems.empty())
    throw std::invalid_argument("WheelOdometry: invalid parameters: " + problems);
}

void WheelOdometry::reset(const Pose2d& pose)
{
  pose_ = pose;
  pose_.yaw = wrapAngle(pose.yaw);
  cov_.setZero();
  vel_cov_.setZero();
  v_ = w_ = 0.0;
}

bool WheelOdometry::isStale(double now) const
{
  return !initialized_ || now - last_t_ > params_.stale_timeout;
}

double WheelOdometry::unwrap(double delta) const
{
  if (params_.encoder_wrap <= 0.0)
    return delta;
  // An encoder that counts modulo `wrap` makes a forward step across the wrap point look like a
  // step of almost -wrap; the shortest step is the physical one as long as the wheel turns less
  // than half a wrap between readings (the jump check below relies on the same assumption).
  return std::remainder(delta, params_.encoder_wrap);
}

OdometryUpdate WheelOdometry::update(double t, double left_angle, double right_angle)
{
  if (!std::isfinite(t) || !std::isfinite(left_angle) || !std::isfinite(right_angle))
  {
    ++invalid_;
    return OdometryUpdate::Invalid;
  }
  if (!initialized_)
  {
    initialized_ = true;
    last_t_ = t;
    last_left_ = left_angle;
    last_right_ = right_angle;
    return OdometryUpdate::Initialized;
  }
  if (t <= last_t_)
  {
    ++out_of_order_;
    return OdometryUpdate::OutOfOrder;
  }

  const double dt = t - last_t_;
  const double dl = unwrap(left_angle - last_left_);
  const double dr = unwrap(right_angle - last_right_);
  const double max_step = params_.max_wheel_speed * dt;
  if (std::abs(dl) > max_step || std::abs(dr) > max_step)
  {
    // A driver restart, a counter reset or a corrupted reading: integrating it would teleport the
    // robot. Take the reading as the new reference and lose (at most) this one step of motion.
    ++jumps_;
    std::ostringstream msg;
    msg.precision(6);
    msg << "at t=" << std::fixed << t << " s wheel steps left " << dl << " rad, right " << dr
        << " rad in " << dt << " s exceed max_wheel_speed*dt = " << max_step << " rad";
    last_jump_ = msg.str();
    last_t_ = t;
    last_left_ = left_angle;
    last_right_ = right_angle;
    v_ = w_ = 0.0;
    vel_cov_.setZero();
    return OdometryUpdate::Jump;
  }

  const double sl = params_.wheel_radius_left * dl;
  const double sr = params_.wheel_radius_right * dr;
  const double ds = 0.5 * (sl + sr);
  const double dyaw = (sr - sl) / params_.wheel_base;

  // Exact arc: the chord has length ds * sinc(dyaw/2) and points along the mid heading.
  const double half = 0.5 * dyaw;
  const double chord = std::abs(half) < 1e-6 ? ds * (1.0 - half * half / 6.0) : ds * std::sin(half) / half;
  const double mid = pose_.yaw + half;
  const double dx = chord * std::cos(mid);
  const double dy = chord * std::sin(mid);

  // Jacobian of (x + dx(yaw), y + dy(yaw), yaw + dyaw) with respect to (x, y, yaw).
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -dy;
  F(1, 2) = dx;
  const double ads = std::abs(ds);
  const double q_xy = params_.k_distance * params_.k_distance * ads;
  const double q_yaw = params_.k_rotation * params_.k_rotation * std::abs(dyaw) +
                       params_.k_rot_per_m * params_.k_rot_per_m * ads;
  cov_ = F * cov_ * F.transpose();
  cov_(0, 0) += q_xy;
  cov_(1, 1) += q_xy;
  cov_(2, 2) += q_yaw;
  cov_ = 0.5 * (cov_ + cov_.transpose());  // keep it exactly symmetric over long runs

  pose_.x += dx;
  pose_.y += dy;
  pose_.yaw = wrapAngle(pose_.yaw + dyaw);
  v_ = ds / dt;
  w_ = dyaw / dt;
  vel_cov_.setZero();
  vel_cov_(0, 0) = q_xy / (dt * dt);
  vel_cov_(1, 1) = q_yaw / (dt * dt);
  distance_ += ads;
  rotation_ += std::abs(dyaw);

  last_t_ = t;
  last_left_ = left_angle;
  last_right_ = right_angle;
  return OdometryUpdate::Integrated;
}

}  // namespace ceiling_lamp_nav
