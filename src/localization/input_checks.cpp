#include "ceiling_lamp_nav/localization/input_checks.h"

#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{
//! The first non-finite field of `d`, or nullptr.
const char* nonFiniteField(const LampDetection& d)
{
  const std::pair<const char*, double> fields[] = {
    { "u", d.u },         { "v", d.v },           { "theta", d.theta },     { "cog_u", d.cog_u },
    { "cog_v", d.cog_v }, { "length", d.length }, { "width", d.width },     { "reliability", d.reliability },
    { "sigma_u", d.sigma_u }, { "sigma_v", d.sigma_v }, { "sigma_theta", d.sigma_theta },
  };
  for (const auto& f : fields)
    if (!std::isfinite(f.second))
      return f.first;
  return nullptr;
}
}  // namespace

std::string checkLampCount(std::size_t count, std::size_t max_lamps)
{
  if (count > max_lamps)
    return std::to_string(count) + " lamps, more than max_lamps " + std::to_string(max_lamps);
  return {};
}

std::string checkLampDetections(const std::vector<LampDetection>& lamps, std::size_t max_lamps)
{
  const std::string too_many = checkLampCount(lamps.size(), max_lamps);
  if (!too_many.empty())
    return too_many;
  for (std::size_t i = 0; i < lamps.size(); ++i)
    if (const char* field = nonFiniteField(lamps[i]))
    {
      std::ostringstream s;
      s << "lamp " << i << " has a non-finite " << field;
      return s.str();
    }
  return {};
}

std::string checkOdometrySample(double t, double x, double y, double qx, double qy, double qz, double qw)
{
  if (!std::isfinite(t))
    return "non-finite stamp";
  if (!std::isfinite(x) || !std::isfinite(y))
    return "non-finite position (" + std::to_string(x) + ", " + std::to_string(y) + ")";
  if (!std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) || !std::isfinite(qw))
    return "non-finite orientation";
  if (qx * qx + qy * qy + qz * qz + qw * qw < 1e-6)
    return "orientation quaternion of zero norm";
  return {};
}

bool TimeJumpDetector::observe(double t)
{
  if (!std::isfinite(t))
    return false;
  if (newest_ && t < *newest_ - threshold_)
  {
    newest_ = t;
    ++jumps_;
    return true;
  }
  if (!newest_ || t > *newest_)
    newest_ = t;
  return false;
}

Pose2d OdometryJumpFilter::apply(double t, const Pose2d& raw, bool* jumped)
{
  bool jump = false;
  if (last_t_ && t <= *last_t_)
  {
    // not newer: the caller refuses it; the state stays that of the newest sample
    if (jumped)
      *jumped = false;
    return composePose(offset_, raw);
  }
  if (last_t_)
  {
    const Pose2d step = relativePose(last_raw_, raw);
    const double dist = std::hypot(step.x, step.y);
    const double turn = std::fabs(step.yaw);
    const double dt = std::max(t - *last_t_, 1e-6);
    jump = (dist > min_step_ && dist / dt > max_speed_) || (turn > min_step_ && turn / dt > max_turn_rate_);
    if (jump)
    {
      // Continue from the last output: out = offset o raw with offset = last_out o raw^-1.
      offset_ = composePose(last_out_, invertPose(raw));
      ++jumps_;
      std::ostringstream s;
      s.precision(3);
      s << std::fixed << dist << " m, " << turn << " rad in " << dt << " s";
      last_jump_ = s.str();
    }
  }
  if (jumped)
    *jumped = jump;
  last_t_ = t;
  last_raw_ = raw;
  last_out_ = composePose(offset_, raw);
  return last_out_;
}

void OdometryJumpFilter::reset()
{
  last_t_.reset();
  offset_ = Pose2d{ 0.0, 0.0, 0.0 };
}

}  // namespace ceiling_lamp_nav
