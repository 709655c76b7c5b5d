#include "ceiling_lamp_nav/localization/localization_health.h"

#include <algorithm>
#include <cmath>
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
  since_ = t;
  dist_unmatched_expected_ = 0.0;
  gate_failure_streak_ = 0;
  unconfirmed_streak_ = 0;
  streak_offset_ = 0.0;
  match_streak_ = 0;
}

std::string LocalizationHealth::contradiction(int images) const
{
  std::string by;
  if (std::isfinite(streak_offset_))
    by = " by at least " + fmt(streak_offset_) + " m";
  return "lamps in view failed the gate" + by + " in " + std::to_string(images) + " consecutive images";
}

std::string LocalizationHealth::lostReason(double sigma) const
{
  if (gate_failure_streak_ >= params_.lost_gate_failures)
    return "innovations too large: " + contradiction(gate_failure_streak_);
  if (dist_unmatched_expected_ >= params_.lost_distance)
    return "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  if (sigma >= params_.lost_sigma)
    return "position uncertainty " + fmt(sigma) + " m (1 sigma) exceeds lost_sigma";
  return "";
}

std::string LocalizationHealth::degradedReason(double sigma) const
{
  if (gate_failure_streak_ >= params_.degraded_gate_failures)
    return contradiction(gate_failure_streak_);
  if (unconfirmed_streak_ >= params_.lost_gate_failures)
    return "lamps in view failed the gate by less than " + fmt(params_.gate_min_offset) + " m or were ambiguous in " +
           std::to_string(unconfirmed_streak_) + " consecutive images: the pose is not confirmed";
  if (dist_unmatched_expected_ >= params_.degraded_distance)
    return "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  if (sigma >= params_.degraded_sigma)
    return "position uncertainty " + fmt(sigma) + " m (1 sigma) exceeds degraded_sigma";
  return "";
}

void LocalizationHealth::accumulate(const HealthEvidence& e)
{
  if (e.used_full + e.used_partial > 0)
  {
    last_match_t_ = e.t;
    dist_unmatched_expected_ = 0.0;
    gate_failure_streak_ = 0;
    unconfirmed_streak_ = 0;
    ++match_streak_;
    return;
  }
  match_streak_ = 0;
  if (e.expected > 0)
    dist_unmatched_expected_ += e.distance;
  if (e.gate_failures + e.ambiguous == 0)
    return;  // no lamp that could correct the pose: no evidence either way
  // A lamp that agrees with the pose within gate_min_offset, or that two map lamps explain, says
  // the pose is right and its covariance too small: it ends a contradiction, it is none.
  const bool contradicts = e.gate_failures > 0 && e.ambiguous == 0 && !(e.gate_offset < params_.gate_min_offset);
  if (contradicts)
  {
    streak_offset_ = gate_failure_streak_ == 0 ? e.gate_offset : std::min(streak_offset_, e.gate_offset);
    ++gate_failure_streak_;
  }
  else
    gate_failure_streak_ = 0;
  ++unconfirmed_streak_;
}

void LocalizationHealth::change(double t, LocalizationState to, const std::string& reason)
{
  last_change_ = { t, state_, to, reason };
  ++changes_;
  state_ = to;
  since_ = t;
}

bool LocalizationHealth::update(const HealthEvidence& e)
{
  accumulate(e);
  const bool matched = match_streak_ > 0;
  const std::string lost = lostReason(e.position_sigma);
  if (!lost.empty())
  {
    // Worsening is immediate; staying LOST keeps (and refreshes) the reason.
    const bool entered = state_ != LocalizationState::Lost;
    if (entered)
      change(e.t, LocalizationState::Lost, lost);
    reason_ = lost;
    return entered;
  }
  const std::string degraded = degradedReason(e.position_sigma);
  const bool dwelt = e.t - since_ >= params_.min_dwell;
  switch (state_)
  {
    case LocalizationState::Lost:
      // Re-acquired in the wider gate: the pose is corrected again but not yet confirmed.
      if (matched)
      {
        reason_ = "re-acquired: a lamp matched after LOST (" + reason_ + "), confirming";
        change(e.t, LocalizationState::Degraded, reason_);
      }
      break;
    case LocalizationState::Degraded:
      if (!degraded.empty())
        reason_ = degraded;
      else if (matched && match_streak_ >= params_.recover_images && dwelt && e.position_sigma < params_.recover_sigma)
      {
        change(e.t, LocalizationState::Ok,
               "recovered: lamps matched in " + std::to_string(match_streak_) + " consecutive images, uncertainty " +
                   fmt(e.position_sigma, 3) + " m");
        reason_.clear();
      }
      break;
    case LocalizationState::Ok:
      if (!degraded.empty())
      {
        reason_ = degraded;
        change(e.t, LocalizationState::Degraded, degraded);
      }
      break;
  }
  return false;
}

void LocalizationHealth::forceLost(double t, const std::string& reason)
{
  if (state_ != LocalizationState::Lost)
    change(t, LocalizationState::Lost, reason);
  reason_ = reason;
  match_streak_ = 0;
}

void LocalizationHealth::relocalized(double t, const std::string& reason)
{
  if (state_ != LocalizationState::Degraded)
    change(t, LocalizationState::Degraded, reason);
  reason_ = reason + ", confirming";
  last_match_t_ = t;
  dist_unmatched_expected_ = 0.0;
  gate_failure_streak_ = 0;
  unconfirmed_streak_ = 0;
  match_streak_ = 1;
}

}  // namespace ceiling_lamp_nav
