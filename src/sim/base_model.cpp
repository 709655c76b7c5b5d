#include "ceiling_lamp_nav/sim/base_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

std::string BaseModelParams::validate() const
{
  std::ostringstream s;
  auto positive = [&s](const char* name, double v) {
    if (!(std::isfinite(v) && v > 0.0))
      s << name << " must be a positive number, got " << v << "; ";
  };
  auto finite = [&s](const char* name, double v) {
    if (!std::isfinite(v))
      s << name << " must be finite, got " << v << "; ";
  };
  positive("wheel_radius", wheel_radius);
  positive("wheel_base", wheel_base);
  positive("max_linear_speed", max_linear_speed);
  positive("max_angular_speed", max_angular_speed);
  positive("max_linear_accel", max_linear_accel);
  positive("max_angular_accel", max_angular_accel);
  finite("radius_error_left", radius_error_left);
  finite("radius_error_right", radius_error_right);
  finite("wheel_base_error", wheel_base_error);
  if (!(radius_error_left > -0.5 && radius_error_right > -0.5 && wheel_base_error > -0.5))
    s << "radius/wheel_base errors must be > -0.5 (relative); ";
  if (!(std::isfinite(slip_sigma) && slip_sigma >= 0.0))
    s << "slip_sigma must be >= 0, got " << slip_sigma << "; ";
  if (ticks_per_rev < 0)
    s << "ticks_per_rev must be >= 0, got " << ticks_per_rev << "; ";
  if (!(std::isfinite(time_constant) && time_constant >= 0.0))
    s << "time_constant must be >= 0, got " << time_constant << "; ";
  std::string r = s.str();
  if (r.size() >= 2)
    r.resize(r.size() - 2);
  return r;
}

void BaseModelParams::addYawDrift(double rad_per_m)
{
  // Odometry yaw per metre straight = (r_nom/rL_true - r_nom/rR_true) ... ~= (eL - eR) / B.
  radius_error_left += 0.5 * rad_per_m * wheel_base;
  radius_error_right -= 0.5 * rad_per_m * wheel_base;
}

BaseModel::BaseModel(const BaseModelParams& params) : params_(params)
{
}

void BaseModel::reset(const Pose2d& pose)
{
  pose_ = pose;
  pose_.yaw = wrapAngle(pose_.yaw);
  v_ = w_ = 0.0;
}

double BaseModel::approach(double current, double target, double dt, double tau, double max_rate)
{
  // First-order lag toward the target, its rate clamped by the acceleration limit.
  const double desired = tau > 0.0 ? (target - current) * (1.0 - std::exp(-dt / tau)) : target - current;
  const double limit = max_rate * dt;
  return current + std::clamp(desired, -limit, limit);
}

void BaseModel::step(double dt, double v_cmd, double w_cmd, std::mt19937& rng)
{
  if (!(dt > 0.0))
    return;
  v_cmd = std::isfinite(v_cmd) ? std::clamp(v_cmd, -params_.max_linear_speed, params_.max_linear_speed) : 0.0;
  w_cmd = std::isfinite(w_cmd) ? std::clamp(w_cmd, -params_.max_angular_speed, params_.max_angular_speed) : 0.0;
  const double v0 = v_, w0 = w_;
  v_ = approach(v_, v_cmd, dt, params_.time_constant, params_.max_linear_accel);
  w_ = approach(w_, w_cmd, dt, params_.time_constant, params_.max_angular_accel);
  // Trapezoidal velocities over the step, integrated exactly along the arc.
  const double ds = 0.5 * (v0 + v_) * dt;
  const double dth = 0.5 * (w0 + w_) * dt;
  const double mid = pose_.yaw + 0.5 * dth;
  const double chord = std::abs(dth) > 1e-9 ? ds * std::sin(0.5 * dth) / (0.5 * dth) : ds;
  pose_.x += chord * std::cos(mid);
  pose_.y += chord * std::sin(mid);
  pose_.yaw = wrapAngle(pose_.yaw + dth);
  distance_ += std::abs(ds);

  // The true wheels roll the true contact-point distances.
  const double base_true = params_.wheel_base * (1.0 + params_.wheel_base_error);
  const double ds_left = ds - 0.5 * dth * base_true;
  const double ds_right = ds + 0.5 * dth * base_true;
  const double r_left = params_.wheel_radius * (1.0 + params_.radius_error_left);
  const double r_right = params_.wheel_radius * (1.0 + params_.radius_error_right);
  double slip_left = 0.0, slip_right = 0.0;
  if (params_.slip_sigma > 0.0)
  {
    // Random walk in wheel-surface distance: variance proportional to the distance rolled, so
    // the result does not depend on the step size.
    slip_left = params_.slip_sigma * std::sqrt(std::abs(ds_left)) * normal_(rng);
    slip_right = params_.slip_sigma * std::sqrt(std::abs(ds_right)) * normal_(rng);
  }
  phi_left_ += (ds_left + slip_left) / r_left;
  phi_right_ += (ds_right + slip_right) / r_right;
}

double BaseModel::quantise(double phi) const
{
  if (params_.ticks_per_rev <= 0)
    return phi;
  const double per_tick = 2.0 * M_PI / params_.ticks_per_rev;
  return std::floor(phi / per_tick + 1e-9) * per_tick;
}

}  // namespace ceiling_lamp_nav
