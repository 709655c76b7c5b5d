#include "ceiling_lamp_nav/localization/localization_health.h"

#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{
std::string fmt(double v, int prec = 2)
{
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}
}  // namespace

const char* toString(LocalizationState s)
{
  switch (s)
  {
    case LocalizationState::Ok:
      return "OK";
    case LocalizationState::Degraded:
      return "DEGRADED";
    case LocalizationState::Lost:
      return "LOST";
  }
  return "?";
}

void LocalizationHealth::reset(double t)
{
  state_ = LocalizationState::Ok;
  reason_.clear();
  last_match_t_ = t;
  dist_unmatched_expected_ = 0.0;
  time_unmatched_expected_ = 0.0;
  gate_failure_streak_ = 0;
}

std::string LocalizationHealth::lostReason(double sigma) const
{
  if (gate_failure_streak_ >= params_.lost_gate_failures)
    return "innovations too large: lamps in view failed the gate or were ambiguous in " +
           std::to_string(gate_failure_streak_) + " consecutive images";
  if (dist_unmatched_expected_ >= params_.lost_distance)
    return "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  if (sigma >= params_.lost_sigma)
    return "position uncertainty " + fmt(sigma) + " m (1 sigma) exceeds lost_sigma";
  return "";
}

std::string LocalizationHealth::degradedReason(const HealthEvidence& e) const
{
  if (gate_failure_streak_ >= params_.degraded_gate_failures)
    return "lamps in view failed the gate or were ambiguous in " + std::to_string(gate_failure_streak_) +
           " consecutive images";
  if (dist_unmatched_expected_ >= params_.degraded_distance)
    return "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  if (time_unmatched_expected_ >= params_.degraded_time)
    return "no lamp matched for " + fmt(time_unmatched_expected_, 1) + " s while lamps were expected in view";
  if (e.position_sigma >= params_.degraded_sigma)
    return "position uncertainty " + fmt(e.position_sigma) + " m (1 sigma) exceeds degraded_sigma";
  if (e.used_full == 0 && e.used_partial > 0)
    return "only partial lamps matched";
  return "";
}

bool LocalizationHealth::update(const HealthEvidence& e)
{
  const bool matched = e.used_full + e.used_partial > 0;
  if (matched)
  {
    last_match_t_ = e.t;
    dist_unmatched_expected_ = 0.0;
    time_unmatched_expected_ = 0.0;
    gate_failure_streak_ = 0;
  }
  else
  {
    if (e.expected > 0)
    {
      dist_unmatched_expected_ += e.distance;
      time_unmatched_expected_ += e.dt;
    }
    if (e.gate_failures > 0)
      ++gate_failure_streak_;
  }
  const std::string lost_reason = lostReason(e.position_sigma);
  if (!lost_reason.empty() || (state_ == LocalizationState::Lost && !matched))
  {
    const bool entered = state_ != LocalizationState::Lost;
    if (entered || !lost_reason.empty())
      reason_ = lost_reason;
    state_ = LocalizationState::Lost;
    return entered;
  }
  reason_ = degradedReason(e);
  state_ = reason_.empty() ? LocalizationState::Ok : LocalizationState::Degraded;
  return false;
}

}  // namespace ceiling_lamp_nav
