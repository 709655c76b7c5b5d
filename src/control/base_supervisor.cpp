#include "ceiling_lamp_nav/control/base_supervisor.h"

#include <cstdio>
#include <string>
#include <utility>

namespace ceiling_lamp_nav
{
namespace
{
//! "odometry is 0.73 s old (timeout 0.50 s)"; a stamp at the -1e9 default ("nothing received
//! yet") gives "no odometry received yet (timeout 0.50 s)" instead of a meaningless age.
std::string staleText(const char* what, double now, double stamp, double timeout)
{
  char buf[192];
  if (stamp <= -1e8)
    std::snprintf(buf, sizeof buf, "no %s received yet (timeout %.2f s)", what, timeout);
  else
    std::snprintf(buf, sizeof buf, "%s is %.2f s old (timeout %.2f s)", what, now - stamp, timeout);
  return buf;
}

SupervisorDecision stopFor(StopReason reason, std::string message)
{
  SupervisorDecision d;
  d.stop = true;
  d.reason = reason;
  d.speed_factor = 0.0;
  d.message = std::move(message);
  return d;
}

}  // namespace

const char* toString(StopReason r)
{
  switch (r)
  {
    case StopReason::None:
      return "none";
    case StopReason::Idle:
      return "idle";
    case StopReason::EmergencyStop:
      return "emergency_stop";
    case StopReason::ReferenceStale:
      return "reference_stale";
    case StopReason::OdometryStale:
      return "odometry_stale";
    case StopReason::LocalizationStale:
      return "localization_stale";
    case StopReason::LocalizationLost:
      return "localization_lost";
  }
  return "unknown";
}

SupervisorDecision supervise(const SupervisorInputs& in, const SupervisorParams& params)
{
  if (in.emergency_stop)
    return stopFor(StopReason::EmergencyStop, "emergency stop latched (emergency_stop topic)");
  if (in.now - in.last_odom > params.odom_timeout)
    return stopFor(StopReason::OdometryStale, staleText("odometry", in.now, in.last_odom, params.odom_timeout));
  if (in.now - in.last_localization > params.localization_timeout)
    return stopFor(StopReason::LocalizationStale,
                   staleText("localization status", in.now, in.last_localization, params.localization_timeout));
  if (in.localization == LocState::Unknown)
    return stopFor(StopReason::LocalizationStale, "localization state unknown (no status with a state received)");
  if (in.localization == LocState::Lost)
    return stopFor(StopReason::LocalizationLost, "localization is LOST");
  if (in.goal_active && in.now - in.last_reference > params.reference_timeout)
    return stopFor(StopReason::ReferenceStale,
                   staleText("navigator reference", in.now, in.last_reference, params.reference_timeout));
  if (!in.goal_active)
    return stopFor(StopReason::Idle, "no active goal");
  SupervisorDecision d;
  d.stop = false;
  d.reason = StopReason::None;
  d.speed_factor = 1.0;
  d.message = "driving";
  if (in.localization == LocState::Degraded)
  {
    d.speed_factor = params.degraded_speed_factor;
    char buf[96];
    std::snprintf(buf, sizeof buf, "localization DEGRADED: speed limits x %.2f", params.degraded_speed_factor);
    d.message = buf;
  }
  return d;
}

}  // namespace ceiling_lamp_nav
